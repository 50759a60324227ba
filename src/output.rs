//! Trajectory CSV and metrics output.

use std::io::Write;

use aem_model::{EntryOutputs, Metrics, Outcome};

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
    "airspeed_m_s",
    "wind_horizontal_total_m_s",
    "wind_vertical_total_m_s",
    "reynolds",
];

/// The fields of one trajectory row, formatted (17 significant digits for the state and
/// time, 11 for the derived quantities).
pub fn row(o: &EntryOutputs) -> [String; 23] {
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
        derived(o.airspeed_m_s),
        derived(o.wind_horizontal_total_m_s),
        derived(o.wind_vertical_total_m_s),
        derived(o.reynolds),
    ]
}

/// Writes one trajectory row.
pub fn write_row<W: Write>(w: &mut csv::Writer<W>, o: &EntryOutputs) -> csv::Result<()> {
    w.write_record(row(o))
}

/// `x` with 4 significant digits in plain notation.
fn num(x: f64) -> String {
    crate::progress::significant(x, 4)
}

/// `x` with 4 significant digits in plain notation, without trailing zeros (100, 1, 56.25).
fn short(x: f64) -> String {
    let s = num(x);
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// Rows (label, value) as an aligned table: the label column padded to the longest label.
pub fn aligned(rows: &[(String, String)]) -> String {
    let width = rows
        .iter()
        .map(|(l, _)| l.chars().count())
        .max()
        .unwrap_or(0);
    rows.iter()
        .map(|(l, v)| format!("{l:<width$}  {v}\n"))
        .collect()
}

/// The outcome in one line: "impact", "escaped: <why>", "time_limit: ...".
pub fn outcome_line(m: &Metrics) -> String {
    let end = format!(
        "t = {} s, h = {} km",
        num(m.final_time_s),
        num(m.final_altitude_m / 1e3)
    );
    match m.outcome {
        Some(Outcome::Impact) => format!("impact at t = {} s", num(m.final_time_s)),
        Some(Outcome::Escaped) => match &m.escape {
            Some(e) => format!("escaped: {}", e.reason()),
            None => format!("escaped at {end}"),
        },
        Some(Outcome::TimeLimit) => {
            format!("time_limit: the time limit (solver.t_max_s) ended the run at {end}, above the ground")
        }
        None => format!("running at {end}"),
    }
}

/// Human-readable metrics: the outcome first, then an aligned table of plain-notation
/// numbers with their units.
pub fn format_metrics(m: &Metrics) -> String {
    let mut rows: Vec<(String, String)> = Vec::new();
    let mut row = |l: &str, v: String| rows.push((l.to_string(), v));
    let km = |v: Option<f64>| match v {
        Some(x) => format!("{} km", num(x / 1e3)),
        None => "not reached".to_string(),
    };
    row("outcome", outcome_line(m));
    row(
        "time to ground",
        match m.time_to_ground_s {
            Some(t) => format!("{} h ({} s)", num(t / 3600.0), num(t)),
            None => "not reached".to_string(),
        },
    );
    row(
        "useful time in band",
        match m.band_entry_time_s {
            Some(_) => format!(
                "{} h ({} s)",
                num(m.useful_time_s / 3600.0),
                num(m.useful_time_s)
            ),
            None => "0 s: the band was never reached".to_string(),
        },
    );
    row(
        "peak acceleration load",
        format!(
            "{} g0 at {} km, t = {} s",
            num(m.peak_acceleration_load),
            num(m.peak_acceleration_altitude_m / 1e3),
            num(m.peak_acceleration_time_s)
        ),
    );
    row("Mach 1 altitude", km(m.mach1_altitude_m));
    row("Kn = 10 altitude", km(m.kn10_altitude_m));
    row("Kn = 0.1 altitude", km(m.kn01_altitude_m));
    for c in m.altitude_crossings.iter().flatten() {
        row(
            &format!("at h = {} km", short(c.altitude_m / 1e3)),
            format!("t = {} s, v = {} m/s", num(c.time_s), num(c.speed_m_s)),
        );
    }
    for c in m.speed_crossings.iter().flatten() {
        row(
            &format!("at v = {} m/s", short(c.speed_m_s)),
            format!(
                "t = {} s, h = {} km",
                num(c.time_s),
                num(c.altitude_m / 1e3)
            ),
        );
    }
    aligned(&rows)
}
