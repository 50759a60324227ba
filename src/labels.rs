//! Human names and display units of the quantities `aem` reports: the metric keys
//! (`summary.json`, a system file's `[metrics]`), the FMU parameters campaigns sweep, and the
//! CSV columns the plots draw.
//!
//! ```
//! use aem::labels;
//! let l = labels::quantity("peak_entry_chip_temperature_K").unwrap();
//! assert_eq!(l.name, "peak chip temperature during entry");
//! assert_eq!(l.unit, "K");
//! assert_eq!(labels::axis_label("thickness"), "chip thickness [µm]");
//! assert_eq!(labels::format_value("angle_of_attack", 1.0569), "α = 60.6°");
//! assert_eq!(labels::format_value("entry.thickness+thermal.chip_thickness", 25e-6), "t = 25 µm");
//! // Unknown keys fall back to the key itself.
//! assert_eq!(labels::name("my_metric"), "my_metric");
//! ```
//!
//! Values are SI inside; a [`Label`] gives the display unit and the factor between them:
//! `display = si / scale`.

/// The human name, display unit and scale of one quantity.
#[derive(Debug, Clone, PartialEq)]
pub struct Label {
    /// Lower-case human name, e.g. "chip thickness".
    pub name: &'static str,
    /// Symbol for short legend labels (`t = 25 µm`), if the quantity has a usual one.
    pub symbol: Option<&'static str>,
    /// Display unit, e.g. "µm"; empty for a unitless quantity (Mach number, a count, a flag).
    pub unit: &'static str,
    /// SI value of one display unit: `display = si / scale` (1e-6 for m shown in µm).
    pub scale: f64,
}

impl Label {
    /// The SI value in display units.
    pub fn display(&self, si: f64) -> f64 {
        si / self.scale
    }
    /// "name [unit]", or the bare name for a unitless quantity.
    pub fn axis(&self) -> String {
        if self.unit.is_empty() {
            self.name.to_string()
        } else {
            format!("{} [{}]", self.name, self.unit)
        }
    }
}

const fn l(name: &'static str, unit: &'static str, scale: f64) -> Label {
    Label {
        name,
        symbol: None,
        unit,
        scale,
    }
}

const fn s(name: &'static str, symbol: &'static str, unit: &'static str, scale: f64) -> Label {
    Label {
        name,
        symbol: Some(symbol),
        unit,
        scale,
    }
}

const DEG: f64 = std::f64::consts::PI / 180.0;

/// Every known key (its aliases first) and its label. Instance prefixes (`entry.`) are
/// stripped before the lookup, so one entry serves `entry.altitude` and `altitude`.
static TABLE: &[(&[&str], Label)] = &[
    // Metrics (summary.json, [metrics] of the example systems, aem simulate's metrics).
    (&["time_to_ground_s"], l("time to the surface", "h", 3600.0)),
    (
        &["useful_time_s"],
        l("useful time in the 47–51 km band", "h", 3600.0),
    ),
    (
        &["peak_acceleration_load"],
        l("peak acceleration load", "g₀", 1.0),
    ),
    (
        &["peak_acceleration_altitude_m", "peak_acceleration_altitude"],
        l("altitude of the peak load", "km", 1e3),
    ),
    (
        &["peak_acceleration_time_s", "peak_acceleration_time"],
        l("time of the peak load", "s", 1.0),
    ),
    (&["peak_heat_flux_W_m2"], l("peak heat flux", "W/cm²", 1e4)),
    (
        &["peak_chip_temperature_K", "peak_chip_temperature"],
        l("peak chip temperature", "K", 1.0),
    ),
    (
        &["peak_entry_chip_temperature_K"],
        l("peak chip temperature during entry", "K", 1.0),
    ),
    (
        &["brownout_time_s", "brownout_time"],
        l("brown-out time", "s", 1.0),
    ),
    (&["brownout"], l("browned out (1 = yes)", "", 1.0)),
    (
        &["bits_transmitted"],
        l("data returned before brown-out", "kbit", 1e3),
    ),
    (
        &["heat_load_J_m2", "heat_load"],
        l("heat load", "kJ/m²", 1e3),
    ),
    (
        &["first_over_limit_s"],
        l("time the chip first exceeds its limit", "s", 1.0),
    ),
    (&["melted"], l("melted (1 = yes)", "", 1.0)),
    (
        &["brownout_at_47km"],
        l(
            "browned out on leaving the band at 47 km (1 = yes)",
            "",
            1.0,
        ),
    ),
    (
        &["stored_energy_at_47km_J"],
        l("stored energy on leaving the band at 47 km", "mJ", 1e-3),
    ),
    (&["mach1_altitude_m"], l("Mach 1 altitude", "km", 1e3)),
    (&["kn10_altitude_m"], l("altitude of Kn = 10", "km", 1e3)),
    (&["kn01_altitude_m"], l("altitude of Kn = 0.1", "km", 1e3)),
    // FMU parameters and inputs (ChipSatEntry, ChipSatThermal, ChipSatPower).
    (
        &[
            "thickness",
            "thickness_m",
            "chip_thickness",
            "chip_thickness_m",
        ],
        s("chip thickness", "t", "µm", 1e-6),
    ),
    (
        &["side_length", "side_length_m"],
        s("side length", "L", "cm", 1e-2),
    ),
    (
        &["material_density", "chip_density"],
        s("material density", "ρₘ", "kg/m³", 1.0),
    ),
    (
        &["angle_of_attack", "angle_of_attack_rad"],
        s("angle of attack α", "α", "°", DEG),
    ),
    (
        &["eta_n"],
        s("normal accommodation coefficient", "ηₙ", "", 1.0),
    ),
    (
        &["eta_t"],
        s("tangential accommodation coefficient", "ηₜ", "", 1.0),
    ),
    (&["cd_continuum"], l("continuum drag coefficient", "", 1.0)),
    (
        &["shield_thickness", "aerogel_thickness"],
        l("aerogel shield thickness", "mm", 1e-3),
    ),
    (
        &["shield_density", "aerogel_density"],
        l("aerogel density", "kg/m³", 1.0),
    ),
    (&["mass"], s("mass", "m", "g", 1e-3)),
    (&["reference_area"], s("reference area", "A", "cm²", 1e-4)),
    (&["cd"], l("drag coefficient", "", 1.0)),
    (&["cl"], l("lift coefficient", "", 1.0)),
    (&["h0"], s("initial altitude", "h₀", "km", 1e3)),
    (&["v0"], s("initial speed", "v₀", "m/s", 1.0)),
    (&["gamma0"], s("initial flight-path angle", "γ₀", "°", DEG)),
    (&["band_low"], l("lower edge of the band", "km", 1e3)),
    (&["band_high"], l("upper edge of the band", "km", 1e3)),
    (&["density_scale"], l("density scale factor", "", 1.0)),
    (&["emissivity"], s("emissivity ε", "ε", "", 1.0)),
    (
        &["energy_accommodation"],
        l("energy accommodation coefficient", "", 1.0),
    ),
    (&["nose_radius"], l("nose radius", "cm", 1e-2)),
    (
        &["initial_temperature"],
        s("initial temperature", "T₀", "K", 1.0),
    ),
    (
        &["temperature_limit"],
        l("electronics temperature limit", "K", 1.0),
    ),
    (
        &["areal_capacitance"],
        l("areal capacitance", "µF/cm²", 1e-2),
    ),
    (&["area"], s("electrode area", "A", "cm²", 1e-4)),
    (&["initial_voltage"], s("initial voltage", "V₀", "V", 1.0)),
    (&["min_voltage"], l("brown-out voltage", "V", 1.0)),
    (&["max_voltage"], l("charging limit", "V", 1.0)),
    (&["esr"], l("equivalent series resistance", "Ω", 1.0)),
    (&["mcu_sleep_power"], l("MCU sleep power", "µW", 1e-6)),
    (&["mcu_active_power"], l("MCU active power", "mW", 1e-3)),
    (&["radio_power"], l("radio power", "mW", 1e-3)),
    (&["radio_duty_cycle"], l("radio duty cycle", "", 1.0)),
    (&["payload_power"], l("payload power", "mW", 1e-3)),
    (&["harvest_power"], l("harvested power", "µW", 1e-6)),
    (&["data_rate"], l("data rate", "kbit/s", 1e3)),
    // CSV columns (trajectory.csv of aem simulate, mission.csv of aem mission).
    (&["time", "time_s"], s("time", "t", "s", 1.0)),
    (&["altitude", "altitude_m"], s("altitude", "h", "km", 1e3)),
    (&["velocity", "velocity_m_s"], s("speed", "v", "m/s", 1.0)),
    (
        &["flight_path_angle", "flight_path_angle_rad"],
        s("flight-path angle γ", "γ", "°", DEG),
    ),
    (
        &["downrange", "downrange_m"],
        l("downrange distance", "km", 1e3),
    ),
    (&["mach"], s("Mach number", "M", "", 1.0)),
    (&["knudsen"], s("Knudsen number", "Kn", "", 1.0)),
    (
        &["regime"],
        l(
            "flow regime (0 free molecular, 1 transitional, 2 continuum)",
            "",
            1.0,
        ),
    ),
    (&["drag_coefficient"], l("drag coefficient", "", 1.0)),
    (&["lift_coefficient"], l("lift coefficient", "", 1.0)),
    (
        &["ballistic_coefficient", "ballistic_coefficient_kg_m2"],
        s("ballistic coefficient", "β", "kg/m²", 1.0),
    ),
    (
        &["acceleration_load"],
        s("acceleration load", "n", "g₀", 1.0),
    ),
    (
        &["dynamic_pressure", "dynamic_pressure_Pa"],
        s("dynamic pressure", "q", "Pa", 1.0),
    ),
    (
        &["density", "density_kg_m3"],
        s("density", "ρ", "kg/m³", 1.0),
    ),
    (
        &["temperature", "temperature_K"],
        s("ambient gas temperature", "T", "K", 1.0),
    ),
    (&["pressure", "pressure_Pa"], s("pressure", "p", "Pa", 1.0)),
    (
        &["time_in_band", "time_in_band_s"],
        l("time in the band so far", "h", 3600.0),
    ),
    (&["in_band"], l("in the band (1 = yes)", "", 1.0)),
    (&["impact"], l("reached the surface (1 = yes)", "", 1.0)),
    (
        &["heat_flux", "heat_flux_W_m2"],
        s("absorbed heat flux", "q̇", "W/cm²", 1e4),
    ),
    (
        &["chip_temperature", "chip_temperature_K"],
        l("chip temperature", "K", 1.0),
    ),
    (
        &["surface_temperature", "surface_temperature_K"],
        s("surface temperature", "Tₛ", "K", 1.0),
    ),
    (
        &["voltage", "voltage_V"],
        s("supercapacitor voltage", "V", "V", 1.0),
    ),
    (
        &["stored_energy", "stored_energy_J"],
        s("stored energy", "E", "mJ", 1e-3),
    ),
    (&["state_of_charge"], l("state of charge", "", 1.0)),
    // Counts.
    (&["members"], l("number of members", "", 1.0)),
];

/// The label of a key: exact, else the first of `a+b`, else without its `instance.` prefix.
pub fn quantity(key: &str) -> Option<&'static Label> {
    let find = |k: &str| {
        TABLE
            .iter()
            .find(|(keys, _)| keys.contains(&k))
            .map(|(_, l)| l)
    };
    let first = key.split('+').next().unwrap_or(key).trim();
    find(key)
        .or_else(|| find(first))
        .or_else(|| first.split_once('.').and_then(|(_, var)| find(var)))
}

/// Every known label (e.g. for a test that an axis label is a documented unitless quantity).
pub fn all() -> impl Iterator<Item = &'static Label> {
    TABLE.iter().map(|(_, l)| l)
}

/// The human name of a key, or the key itself when it is unknown.
pub fn name(key: &str) -> String {
    quantity(key).map_or_else(|| key.to_string(), |l| l.name.to_string())
}

/// The display unit of a key ("" when unitless or unknown).
pub fn unit(key: &str) -> &'static str {
    quantity(key).map_or("", |l| l.unit)
}

/// An SI value of a key in its display unit (unchanged for an unknown key).
pub fn display(key: &str, si: f64) -> f64 {
    quantity(key).map_or(si, |l| l.display(si))
}

/// "name [unit]" (the bare name for a unitless quantity), or the key itself when unknown.
pub fn axis_label(key: &str) -> String {
    quantity(key).map_or_else(|| key.to_string(), Label::axis)
}

/// A number rounded to `digits` significant digits in plain notation, without trailing zeros
/// ("60.6", "25", "0.0012"); scientific (`1.2e-9`) outside [1e-4, 1e7).
pub fn round(x: f64, digits: usize) -> String {
    if x == 0.0 || !x.is_finite() {
        return if x == 0.0 { "0".into() } else { format!("{x}") };
    }
    let mag = x.abs().log10().floor() as i32;
    if !(-4..7).contains(&mag) {
        let s = format!("{:.*e}", digits.saturating_sub(1), x);
        let (m, e) = s.split_once('e').unwrap_or((&s, "0"));
        return format!("{}e{e}", trim_zeros(m));
    }
    let decimals = (digits as i32 - 1 - mag).max(0) as usize;
    trim_zeros(&format!("{x:.decimals$}"))
}

fn trim_zeros(s: &str) -> String {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s.to_string()
    }
}

/// A value for a legend or a message: "α = 60.6°", "t = 25 µm", "emissivity ε = 0.8";
/// 3 significant digits in the display unit. Unknown keys: "key = value".
pub fn format_value(key: &str, si: f64) -> String {
    match quantity(key) {
        None => format!("{key} = {}", round(si, 3)),
        Some(l) => {
            let v = round(l.display(si), 3);
            let who = l.symbol.unwrap_or(l.name);
            match l.unit {
                "" => format!("{who} = {v}"),
                "°" => format!("{who} = {v}°"),
                u => format!("{who} = {v} {u}"),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn metric_parameter_and_column_keys_have_names_and_units() {
        let l = quantity("peak_entry_chip_temperature_K").unwrap();
        assert_eq!(
            (l.name, l.unit),
            ("peak chip temperature during entry", "K")
        );
        assert_eq!(
            axis_label("useful_time_s"),
            "useful time in the 47–51 km band [h]"
        );
        assert_eq!(display("useful_time_s", 5982.0), 5982.0 / 3600.0);
        assert_eq!(
            axis_label("entry.thickness+thermal.chip_thickness"),
            "chip thickness [µm]"
        );
        assert_eq!(axis_label("entry.altitude"), "altitude [km]");
        assert_eq!(axis_label("mach"), "Mach number");
        assert_eq!(axis_label("no_such_key"), "no_such_key");
        assert_eq!(unit("no_such_key"), "");
    }

    #[test]
    fn legend_values_are_rounded_with_units() {
        assert_eq!(
            format_value("angle_of_attack", 1.0569333333333333),
            "α = 60.6°"
        );
        assert_eq!(format_value("thickness", 25e-6), "t = 25 µm");
        assert_eq!(format_value("thickness", 2.5e-3), "t = 2500 µm");
        assert_eq!(
            format_value("shield_thickness", 1e-3),
            "aerogel shield thickness = 1 mm"
        );
        assert_eq!(format_value("emissivity", 0.8), "ε = 0.8");
        assert_eq!(format_value("x_y", 0.123456), "x_y = 0.123");
        assert_eq!(round(1.0e-9, 3), "1e-9");
        assert_eq!(round(-0.000123456, 2), "-0.00012");
    }
}
