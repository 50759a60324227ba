//! The outputs of ChipSatEntry as one row of numbers, and the library's row to compare it
//! with (aem_model::EntrySim). Shared by this crate's in-process tests and the workspace's
//! tests/entry_fmu.rs (the packaged FMU), which includes this file by path.
#![allow(dead_code)]

use aem_chipsat_entry::vr;
use aem_model::EntrySim;

/// The Real outputs compared with the library, in [`lib_row`] order.
pub const REAL_OUTS: [(u32, &str); 22] = [
    (vr::ALTITUDE, "altitude"),
    (vr::VELOCITY, "velocity"),
    (vr::FLIGHT_PATH_ANGLE, "flight_path_angle"),
    (vr::DOWNRANGE, "downrange"),
    (vr::MACH, "mach"),
    (vr::KNUDSEN, "knudsen"),
    (vr::DRAG_COEFFICIENT, "drag_coefficient"),
    (vr::LIFT_COEFFICIENT, "lift_coefficient"),
    (vr::BALLISTIC_COEFFICIENT, "ballistic_coefficient"),
    (vr::ACCELERATION_LOAD, "acceleration_load"),
    (vr::DYNAMIC_PRESSURE, "dynamic_pressure"),
    (vr::DENSITY, "density"),
    (vr::TEMPERATURE, "temperature"),
    (vr::PRESSURE, "pressure"),
    (vr::TIME_IN_BAND, "time_in_band"),
    (vr::PEAK_ACCELERATION_LOAD, "peak_acceleration_load"),
    (vr::PEAK_ACCELERATION_ALTITUDE, "peak_acceleration_altitude"),
    (vr::PEAK_ACCELERATION_TIME, "peak_acceleration_time"),
    (vr::TIME_TO_GROUND, "time_to_ground"),
    (vr::MACH1_ALTITUDE, "mach1_altitude"),
    (vr::KN10_ALTITUDE, "kn10_altitude"),
    (vr::KN01_ALTITUDE, "kn01_altitude"),
];

/// Index of `time_to_ground` in a row.
pub const TIME_TO_GROUND: usize = 18;
/// Index of the `impact` flag in a row.
pub const IMPACT: usize = 24;

/// The names of a row: the Reals of [`REAL_OUTS`], then regime, in_band, impact.
pub fn names() -> Vec<&'static str> {
    REAL_OUTS
        .iter()
        .map(|(_, n)| *n)
        .chain(["regime", "in_band", "impact"])
        .collect()
}

/// The value references of [`REAL_OUTS`].
pub fn real_vrs() -> Vec<u32> {
    REAL_OUTS.iter().map(|(v, _)| *v).collect()
}

/// A row of the FMU's outputs: the Reals of [`REAL_OUTS`], then regime, in_band, impact.
pub fn fmu_row(mut reals: Vec<f64>, regime: i32, in_band: bool, impact: bool) -> Vec<f64> {
    reals.extend([regime as f64, in_band as i32 as f64, impact as i32 as f64]);
    reals
}

/// The library's row at the simulation's current point (-1 for what has not happened).
pub fn lib_row(sim: &EntrySim) -> Vec<f64> {
    let o = sim.outputs();
    let m = sim.metrics();
    let opt = |x: Option<f64>| x.unwrap_or(-1.0);
    vec![
        o.altitude_m,
        o.velocity_m_s,
        o.flight_path_angle_rad,
        o.downrange_m,
        o.mach,
        o.knudsen,
        o.drag_coefficient,
        o.lift_coefficient,
        o.ballistic_coefficient_kg_m2,
        o.acceleration_load,
        o.dynamic_pressure_Pa,
        o.density_kg_m3,
        o.temperature_K,
        o.pressure_Pa,
        o.time_in_band_s,
        m.peak_acceleration_load,
        m.peak_acceleration_altitude_m,
        m.peak_acceleration_time_s,
        opt(m.time_to_ground_s),
        opt(m.mach1_altitude_m),
        opt(m.kn10_altitude_m),
        opt(m.kn01_altitude_m),
        o.regime as i32 as f64,
        o.in_band as i32 as f64,
        o.impact as i32 as f64,
    ]
}

pub fn close(a: f64, b: f64, rel: f64) -> bool {
    a == b || (a - b).abs() <= rel * a.abs().max(b.abs()) + 1e-9 * rel
}

#[track_caller]
pub fn assert_rows_close(what: &str, t: f64, a: &[f64], b: &[f64], rel: f64) {
    assert_eq!(a.len(), b.len());
    for ((x, y), n) in a.iter().zip(b).zip(names()) {
        assert!(
            close(*x, *y, rel),
            "{what}: t = {t} s: {n} = {x:e} vs {y:e} (rel {:e})",
            (x - y).abs() / x.abs().max(y.abs())
        );
    }
}

/// One recorded run: (t, outputs) at every communication point kept and at impact.
pub type Run = Vec<(f64, Vec<f64>)>;

/// A run as exact bits.
pub fn bits(r: &Run) -> Vec<(u64, Vec<u64>)> {
    r.iter()
        .map(|(t, v)| (t.to_bits(), v.iter().map(|x| x.to_bits()).collect()))
        .collect()
}
