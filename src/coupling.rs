//! The coupling error of ChipSatEntry -> ChipSatThermal over the Venus entry pulse, with the
//! inputs held over each communication step (zero-order hold) and extrapolated with the
//! entry FMU's output derivatives (first order, `experiment.input_interpolation`).
//!
//! The measure (BENCHMARKS.md, `tests/coupling.rs`,
//! `cargo bench -p aem-benches --bench coupling`): against
//! a 0.05 s zero-order-hold run at the same times, the largest error of `chip_temperature`
//! at the communication points, and the error of `heat_load` at the communication point
//! nearest to 425 s (near the Kn = 10 crossing; 420 s for 10 and 30 s steps). Peaks sampled at the communication
//! points would measure the grid's sampling, not the coupling, so they are not used.

use std::path::Path;

use crate::master::prepare;
use crate::system::SystemFile;
use crate::table::Table;

/// The reference run's communication step, s.
pub const REFERENCE_STEP_S: f64 = 0.05;
/// The time near which `heat_load` is compared, s.
pub const HEAT_LOAD_TIME_S: f64 = 425.0;
/// The entry pulse: 0 to 1500 s.
pub const STOP_S: f64 = 1500.0;

/// Entry -> Thermal (the default mission's parameters and connections) on a `step_s` grid.
pub fn entry_thermal_system(fmu_dir: &Path, step_s: f64, interpolate: bool) -> SystemFile {
    let fmu = |id: &str| fmu_dir.join(format!("{id}.fmu")).display().to_string();
    let text = format!(
        r#"
[experiment]
start_time = 0.0
stop_time = {STOP_S:?}
step_size = {step_s:?}
output_interval = {step_s:?}
tolerance = 1e-8
input_interpolation = {interpolate}

[fmus.entry]
path = {entry:?}
[fmus.entry.parameters]
thickness = 25e-6
h0 = 150e3
v0 = 7237.0

[fmus.thermal]
path = {thermal:?}
[fmus.thermal.parameters]
chip_thickness = 25e-6
emissivity = 0.8
rtol = 1e-8

[[connections]]
from = "entry.density"
to = "thermal.density"
[[connections]]
from = "entry.airspeed"
to = "thermal.velocity"
[[connections]]
from = "entry.temperature"
to = "thermal.temperature"
[[connections]]
from = "entry.pressure"
to = "thermal.pressure"
[[connections]]
from = "entry.knudsen"
to = "thermal.knudsen"
"#,
        entry = fmu("ChipSatEntry"),
        thermal = fmu("ChipSatThermal"),
    );
    toml::from_str(&text).expect("the generated system file parses")
}

/// Errors of the coupling study.
#[derive(Debug, Clone, thiserror::Error)]
pub enum CouplingStudyError {
    #[error(transparent)]
    Master(#[from] crate::master::MasterError),
    #[error(transparent)]
    Table(#[from] crate::table::TableError),
    #[error("input interpolation is {got} for the system, asked {asked}")]
    Interpolation { got: bool, asked: bool },
    #[error("the reference has no row at t = {0}")]
    NoReferenceRow(f64),
    #[error("the run is empty")]
    EmptyRun,
}

/// (time, chip_temperature, heat_load) at every communication point.
pub fn trajectory(
    fmu_dir: &Path,
    step_s: f64,
    interpolate: bool,
) -> Result<Vec<(f64, f64, f64)>, CouplingStudyError> {
    let sys = entry_thermal_system(fmu_dir, step_s, interpolate);
    let prepared = prepare(sys, fmu_dir)?;
    if prepared.interpolates_inputs() != interpolate {
        return Err(CouplingStudyError::Interpolation {
            got: prepared.interpolates_inputs(),
            asked: interpolate,
        });
    }
    let mut csv = Vec::new();
    let out = prepared.run(Some(&mut csv), |_| {});
    if let Some(e) = out.error {
        return Err(e.into());
    }
    let table = Table::parse(&String::from_utf8_lossy(&csv), "the coupled run's CSV")?;
    let (t, chip, load) = (
        table.column("time")?,
        table.column("thermal.chip_temperature")?,
        table.column("thermal.heat_load")?,
    );
    Ok((0..t.len()).map(|i| (t[i], chip[i], load[i])).collect())
}

/// Coupling errors of one run against the reference.
#[derive(Debug, Clone, Copy, PartialEq)]
#[allow(non_snake_case)]
pub struct CouplingError {
    pub step_s: f64,
    pub interpolate: bool,
    /// Largest |chip_temperature - reference| at the communication points, K.
    pub chip_temperature_K: f64,
    /// |heat_load - reference| at `heat_load_time_s`, J/m2.
    pub heat_load_J_m2: f64,
    pub heat_load_time_s: f64,
}

/// The errors of a `step_s` run (zero-order hold or first order) against `reference` (a
/// [`REFERENCE_STEP_S`] zero-order-hold trajectory).
pub fn coupling_error(
    fmu_dir: &Path,
    reference: &[(f64, f64, f64)],
    step_s: f64,
    interpolate: bool,
) -> Result<CouplingError, CouplingStudyError> {
    let run = trajectory(fmu_dir, step_s, interpolate)?;
    let at = |t: f64| {
        let k = (t / REFERENCE_STEP_S).round() as usize;
        reference
            .get(k)
            .filter(|r| (r.0 - t).abs() < 1e-6)
            .ok_or(CouplingStudyError::NoReferenceRow(t))
    };
    let mut chip = 0.0f64;
    for &(t, c, _) in &run {
        chip = chip.max((c - at(t)?.1).abs());
    }
    // The communication point nearest to HEAT_LOAD_TIME_S (the earlier one of a tie).
    let &(t_load, _, load) = run
        .iter()
        .min_by(|a, b| {
            let (da, db) = (
                (a.0 - HEAT_LOAD_TIME_S).abs(),
                (b.0 - HEAT_LOAD_TIME_S).abs(),
            );
            da.total_cmp(&db).then(a.0.total_cmp(&b.0))
        })
        .ok_or(CouplingStudyError::EmptyRun)?;
    Ok(CouplingError {
        step_s,
        interpolate,
        chip_temperature_K: chip,
        heat_load_J_m2: (load - at(t_load)?.2).abs(),
        heat_load_time_s: t_load,
    })
}

/// The observed order of convergence between two step sizes: log(e2/e1) / log(h2/h1).
pub fn observed_order(h1: f64, e1: f64, h2: f64, e2: f64) -> f64 {
    (e2 / e1).ln() / (h2 / h1).ln()
}
