//! A campaign's values against the FMU variables' declared ranges (`min`/`max` of the model
//! description), and how its numbers are written: 12 significant digits for generated values,
//! units from the model description or from a metric's key suffix.

use crate::master::ranges::DeclaredRange;

use super::ParamRef;

/// Relative distance within which a `lin:`/`log:` end point beyond a declared bound is taken
/// to be the bound (a bound typed with fewer digits, e.g. π/2 as 1.5707963268).
pub const CLAMP_TOLERANCE: f64 = 1e-9;

/// `x` rounded to `digits` significant digits (the nearest double to the decimal).
pub fn round_significant(x: f64, digits: usize) -> f64 {
    if x == 0.0 || !x.is_finite() || digits == 0 {
        return x;
    }
    format!("{:.*e}", digits - 1, x).parse().unwrap_or(x)
}

/// `x` with at most 12 significant digits, in Rust's shortest notation: 1.57079632679, 90.
pub fn short_number(x: f64) -> String {
    round_significant(x, 12).to_string()
}

/// A statistic in a table cell: 4 significant digits in plain notation (`572.2`, `0.1729`,
/// `243017`), but a magnitude below 10⁻³ in scientific notation (`2.209e-19`: a capacitor's
/// energy that Model Exchange integrates to a rounding error above 0 J would otherwise fill
/// 25 columns with zeros). 0 and non-finite values as Rust prints them.
pub fn table_number(x: f64) -> String {
    if x != 0.0 && x.is_finite() && x.abs() < 1e-3 {
        format!("{x:.3e}")
    } else {
        crate::progress::significant(x, 4)
    }
}

/// The unit of a metric from its key's suffix (`_s` → s, `_K` → K, `_W_m2` → W/m2, ...);
/// "-" for none (a count, a flag or a ratio).
pub fn metric_unit(key: &str) -> &'static str {
    const SUFFIXES: [(&str, &str); 12] = [
        ("_W_m2", "W/m2"),
        ("_J_m2", "J/m2"),
        ("_m_s2", "m/s2"),
        ("_m_s", "m/s"),
        ("_kg_m3", "kg/m3"),
        ("_Pa", "Pa"),
        ("_s", "s"),
        ("_h", "h"),
        ("_K", "K"),
        ("_J", "J"),
        ("_W", "W"),
        ("_m", "m"),
    ];
    SUFFIXES
        .iter()
        .find(|(s, _)| key.ends_with(s))
        .map_or("-", |(_, u)| u)
}

/// " rad" for a unit, nothing for none or the dimensionless "1".
fn unit_suffix(r: &DeclaredRange) -> String {
    match r.unit.as_deref() {
        None | Some("1") | Some("") => String::new(),
        Some(u) => format!(" {u}"),
    }
}

/// "1.5707963268 rad (90 deg)": a value, its unit, and its display unit if it has one.
fn with_units(r: &DeclaredRange, x: f64) -> String {
    let mut s = format!("{}{}", short_number(x), unit_suffix(r));
    if let Some(d) = &r.display {
        s += &format!(" ({} {})", short_number(d.show(x)), d.name);
    }
    s
}

impl ParamRef {
    /// The name of target `k` in messages: the column, or `instance.variable` when the
    /// parameter sets several variables.
    fn target_name(&self, k: usize) -> String {
        if self.targets.len() == 1 {
            self.column.clone()
        } else {
            let (i, v) = &self.targets[k];
            format!("{i}.{v}")
        }
    }

    /// `v` with the unit of the (first) target: "0.8 rad".
    pub fn with_unit(&self, v: f64) -> String {
        match self.ranges.first() {
            Some(r) => format!("{}{}", short_number(v), unit_suffix(r)),
            None => short_number(v).to_string(),
        }
    }

    /// Whether `v` lies within every target's declared range; else the message
    /// "angle_of_attack = 1.5708 rad is above its max 1.57079632679 rad (90 deg)".
    pub fn check(&self, v: f64) -> Result<(), String> {
        for (k, r) in self.ranges.iter().enumerate() {
            let name = self.target_name(k);
            let value = format!("{name} = {}{}", short_number(v), unit_suffix(r));
            if let Some(max) = r.max.filter(|m| v > *m) {
                return Err(format!("{value} is above its max {}", with_units(r, max)));
            }
            if let Some(min) = r.min.filter(|m| v < *m) {
                return Err(format!("{value} is below its min {}", with_units(r, min)));
            }
            if !v.is_finite() {
                return Err(format!("{value} is not a finite number"));
            }
        }
        Ok(())
    }

    /// A `lin:`/`log:` end point: the bound itself if `v` lies beyond a declared bound by at
    /// most [`CLAMP_TOLERANCE`] relative, with a note saying so; else `v` unchanged.
    pub fn clamp_end(&self, v: f64) -> (f64, Option<String>) {
        for (k, r) in self.ranges.iter().enumerate() {
            let near = |b: f64| (v - b).abs() <= CLAMP_TOLERANCE * b.abs();
            let bound = match (r.max, r.min) {
                (Some(max), _) if v > max && near(max) => Some(("max", max)),
                (_, Some(min)) if v < min && near(min) => Some(("min", min)),
                _ => None,
            };
            if let Some((which, b)) = bound {
                let mut bound_text = format!("{b}{}", unit_suffix(r));
                if let Some(d) = &r.display {
                    bound_text += &format!(" ({} {})", short_number(d.show(b)), d.name);
                }
                let note = format!(
                    "{} = {v}{} is within {CLAMP_TOLERANCE:e} (relative) of its declared {which}: \
                     using {bound_text}",
                    self.target_name(k),
                    unit_suffix(r)
                );
                return (b, Some(note));
            }
        }
        (v, None)
    }
}

#[cfg(test)]
// The tests use π/2 typed with fewer digits on purpose: those are the inputs under test.
#[allow(clippy::approx_constant)]
mod tests {
    use super::*;
    use crate::master::ranges::DisplayUnit;
    use std::f64::consts::FRAC_PI_2;

    #[test]
    fn table_numbers_are_plain_unless_tiny() {
        assert_eq!(table_number(572.2488), "572.2");
        assert_eq!(table_number(0.1729), "0.1729");
        assert_eq!(table_number(243017.4), "243017");
        assert_eq!(table_number(0.001), "0.001000");
        assert_eq!(table_number(0.0), "0");
        assert_eq!(table_number(2.2093e-19), "2.209e-19");
        assert_eq!(table_number(-4.4186e-4), "-4.419e-4");
    }

    fn angle() -> ParamRef {
        ParamRef {
            targets: vec![("entry".into(), "angle_of_attack".into())],
            column: "angle_of_attack".into(),
            ranges: vec![DeclaredRange {
                min: Some(0.0),
                max: Some(FRAC_PI_2),
                unit: Some("rad".into()),
                display: Some(DisplayUnit {
                    name: "deg".into(),
                    factor: 180.0 / std::f64::consts::PI,
                    offset: 0.0,
                }),
            }],
            integer: false,
        }
    }

    #[test]
    fn values_beyond_a_bound_are_refused_naming_value_bound_and_unit() {
        let p = angle();
        assert_eq!(p.check(FRAC_PI_2), Ok(()));
        assert_eq!(p.check(0.0), Ok(()));
        assert_eq!(
            p.check(1.5708).unwrap_err(),
            "angle_of_attack = 1.5708 rad is above its max 1.57079632679 rad (90 deg)"
        );
        assert_eq!(
            p.check(-0.1).unwrap_err(),
            "angle_of_attack = -0.1 rad is below its min 0 rad (0 deg)"
        );
    }

    #[test]
    fn an_end_point_within_1e_9_of_a_bound_is_clamped_to_it() {
        let p = angle();
        let (v, note) = p.clamp_end(1.5707963268);
        assert_eq!(v, FRAC_PI_2);
        assert_eq!(
            note.unwrap(),
            "angle_of_attack = 1.5707963268 rad is within 1e-9 (relative) of its declared max: \
             using 1.5707963267948966 rad (90 deg)"
        );
        assert_eq!(
            p.clamp_end(1.5708),
            (1.5708, None),
            "2.3e-6 beyond: not clamped"
        );
        assert_eq!(p.clamp_end(1.2), (1.2, None));
    }

    #[test]
    fn numbers_and_units() {
        assert_eq!(round_significant(0.000025000000000000018, 12), 25e-6);
        assert_eq!(round_significant(FRAC_PI_2, 12), 1.57079632679);
        assert_eq!(short_number(90.00000000000001), "90");
        assert_eq!(metric_unit("peak_heat_flux_W_m2"), "W/m2");
        assert_eq!(metric_unit("heat_load_J_m2"), "J/m2");
        assert_eq!(metric_unit("useful_time_s"), "s");
        assert_eq!(metric_unit("stored_energy_at_47km_J"), "J");
        assert_eq!(metric_unit("peak_acceleration_altitude_m"), "m");
        assert_eq!(metric_unit("peak_entry_chip_temperature_K"), "K");
        assert_eq!(metric_unit("brownout"), "-");
        assert_eq!(metric_unit("bits_transmitted"), "-");
    }
}
