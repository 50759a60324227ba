//! Trajectory CSV and metrics output.

use std::io::Write;

use aem_model::{EntryOutputs, Metrics};

/// Column names of the trajectory CSV (SI units in the suffixes).
pub const TRAJECTORY_COLUMNS: &[&str] = &[
    "time_s",
    "altitude_m",
    "velocity_m_s",
    "flight_path_angle_rad",
    "downrange_m",
    "mach",
    "knudsen",
    "regime",
    "drag_coefficient",
    "lift_coefficient",
    "ballistic_coefficient_kg_m2",
    "acceleration_load",
    "dynamic_pressure_Pa",
    "density_kg_m3",
    "temperature_K",
    "pressure_Pa",
    "time_in_band_s",
    "in_band",
    "impact",
];

/// The fields of one trajectory row, formatted (17 significant digits for the state and
/// time, 11 for the derived quantities).
pub fn row(o: &EntryOutputs) -> [String; 19] {
    let state = |x: f64| format!("{x:.17e}");
    let derived = |x: f64| format!("{x:.10e}");
    [
        state(o.time_s),
        state(o.altitude_m),
        state(o.velocity_m_s),
        state(o.flight_path_angle_rad),
        state(o.downrange_m),
        derived(o.mach),
        derived(o.knudsen),
        (o.regime as i32).to_string(),
        derived(o.drag_coefficient),
        derived(o.lift_coefficient),
        derived(o.ballistic_coefficient_kg_m2),
        derived(o.acceleration_load),
        derived(o.dynamic_pressure_Pa),
        derived(o.density_kg_m3),
        derived(o.temperature_K),
        derived(o.pressure_Pa),
        state(o.time_in_band_s),
        (o.in_band as i32).to_string(),
        (o.impact as i32).to_string(),
    ]
}

/// Writes one trajectory row.
pub fn write_row<W: Write>(w: &mut csv::Writer<W>, o: &EntryOutputs) -> csv::Result<()> {
    w.write_record(row(o))
}

/// Human-readable metrics.
pub fn format_metrics(m: &Metrics) -> String {
    let mut s = String::new();
    let opt = |v: Option<f64>, scale: f64, unit: &str| match v {
        Some(x) => format!("{:.4} {unit}", x / scale),
        None => "not reached".to_string(),
    };
    s += &format!(
        "time to ground            {}\n",
        opt(m.time_to_ground_s.map(|t| t / 3600.0), 1.0, "h")
    );
    s += &format!(
        "useful time in band       {:.4} h ({:.1} s)\n",
        m.useful_time_s / 3600.0,
        m.useful_time_s
    );
    s += &format!(
        "peak acceleration load    {:.3} g0 at {:.2} km, t = {:.1} s\n",
        m.peak_acceleration_load,
        m.peak_acceleration_altitude_m / 1e3,
        m.peak_acceleration_time_s
    );
    s += &format!(
        "Mach 1 altitude           {}\n",
        opt(m.mach1_altitude_m, 1e3, "km")
    );
    s += &format!(
        "Kn = 10 altitude          {}\n",
        opt(m.kn10_altitude_m, 1e3, "km")
    );
    s += &format!(
        "Kn = 0.1 altitude         {}\n",
        opt(m.kn01_altitude_m, 1e3, "km")
    );
    for c in m.altitude_crossings.iter().flatten() {
        s += &format!(
            "at {:>8.2} km            t = {:.1} s, v = {:.3} m/s\n",
            c.altitude_m / 1e3,
            c.time_s,
            c.speed_m_s
        );
    }
    for c in m.speed_crossings.iter().flatten() {
        s += &format!(
            "v = {:<8} m/s          t = {:.1} s, h = {:.3} km\n",
            c.speed_m_s,
            c.time_s,
            c.altitude_m / 1e3
        );
    }
    s
}
