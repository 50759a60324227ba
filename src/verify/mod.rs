//! `aem verify`: checks FMU outputs against benchmark trajectories, for CI.
//!
//! A benchmark folder (default `tests/benchmarks/`) holds one sub-folder per case, laid out in
//! the spirit of the FMI Cross-Check rules:
//!
//! - `options.toml`: what to simulate and what to compare (see [`Options`]);
//! - `reference.csv`: the reference result, made by `aem verify --generate` in the project's
//!   high-accuracy mode (the case's `reference_tolerance`, 1e-12 by default), or, for a case
//!   with an exact solution, by the case's own script (`reference_script`), without the FMUs;
//! - `reference.md`: the tool version, date and command that made it.
//!
//! A case applies to an FMU when it names its model identifier (`fmu = "ChipSatEntry"`), or,
//! for a coupled case (`system = "..."`), when every FMU the system names is in the folder being
//! verified. Each compared variable passes when at every reference point
//! |y − y_ref| ≤ atol + rtol·|y_ref|, with the result interpolated linearly to the reference's
//! time (or altitude, or swept parameter value).

//!
//! - [`case`]: the cases on disk and how one is simulated;
//! - [`compare`]: the comparison with the reference;
//! - [`report`]: the text report and the JUnit XML;
//! - [`units`]: the variables' units, from the FMUs' model descriptions;
//! - [`generate`]: new references.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::Deserialize;

use crate::system::ParamValue;
pub use crate::table::{Table, TableError};

pub mod case;
pub mod compare;
pub mod generate;
pub mod report;
pub mod units;

pub use case::{available_fmus, case_fmus, load_cases, simulate_case, BrokenCase, Case, Simulated};
pub use compare::{compare, interpolate};
pub use generate::generate;
pub use report::{junit, junit_error, report};
pub use units::Unit;

/// Errors of `aem verify` that stop it (a case that fails to load or run is reported instead,
/// see [`Outcome::Error`]).
#[derive(Debug, Clone, thiserror::Error)]
pub enum VerifyError {
    /// A file or folder could not be read or parsed.
    #[error("{file}: {reason}")]
    File { file: String, reason: String },
    #[error(transparent)]
    Table(#[from] TableError),
    #[error(transparent)]
    System(#[from] crate::system::SystemError),
    #[error(transparent)]
    Master(#[from] crate::master::MasterError),
    /// A case's options do not fit its system or its FMU.
    #[error("{0}")]
    Options(String),
}

impl VerifyError {
    pub(crate) fn file(path: &Path, e: impl std::fmt::Display) -> VerifyError {
        VerifyError::File {
            file: path.display().to_string(),
            reason: e.to_string(),
        }
    }
}

/// A case's `options.toml`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Options {
    #[serde(default)]
    pub description: String,
    /// Model identifier of the FMU this case verifies (single-FMU case).
    pub fmu: Option<String>,
    /// A system file for a coupled case, relative to the case folder and inside the benchmark
    /// set (e.g. beside `options.toml`).
    pub system: Option<PathBuf>,
    #[serde(default)]
    pub start_time: f64,
    pub stop_time: f64,
    pub step_size: f64,
    /// Tolerance passed to the FMUs when verifying.
    pub tolerance: Option<f64>,
    /// Tolerance used to generate the reference.
    #[serde(default = "default_ref_tol")]
    pub reference_tolerance: f64,
    /// A script (relative to the case folder) that computes `reference.csv` from the exact
    /// solution, without the FMUs (`python3 <script>`); `aem verify --generate` leaves such a
    /// case's reference alone.
    pub reference_script: Option<PathBuf>,
    /// FMU parameters that also receive the tolerance (for FMUs that take their relative
    /// tolerance from a parameter instead of fmi2SetupExperiment), e.g. ["rtol"] or
    /// ["thermal.rtol"].
    #[serde(default)]
    pub tolerance_parameters: Vec<String>,
    /// Parameters (and input start values): `name` for a single FMU, `instance.name` for a
    /// system.
    #[serde(default)]
    pub parameters: BTreeMap<String, ParamValue>,
    /// Abscissa of the comparison: "time" (default), or a variable such as "altitude" (the
    /// result is interpolated at the reference's values of it; it must be monotonic).
    #[serde(default = "default_x")]
    pub x: String,
    /// A sweep: one run per value; the final values of the compared variables are compared,
    /// against the swept parameter.
    pub sweep: Option<Sweep>,
    pub compare: Vec<Compare>,
}

fn default_ref_tol() -> f64 {
    1e-12
}
fn default_x() -> String {
    "time".into()
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sweep {
    pub parameter: String,
    pub values: Vec<f64>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Compare {
    pub variable: String,
    pub rtol: f64,
    pub atol: f64,
}

/// The result of one compared variable of one case.
#[derive(Debug, Clone)]
pub struct Check {
    pub case: String,
    pub variable: String,
    /// The variable's unit (that of its values, errors and tolerances).
    pub unit: Unit,
    /// The abscissa: "time", a variable such as "altitude", or the swept parameter.
    pub x: String,
    pub x_unit: Unit,
    /// Largest |y − y_ref| (infinite for a NaN).
    pub max_error: f64,
    /// The point of the largest error ratio (error / tolerance); None when nothing was
    /// compared.
    pub worst: Option<Worst>,
    pub passed: bool,
    /// A column is missing from the reference or the result.
    pub missing: bool,
    /// Why it failed when that is not a tolerance exceeded: the missing columns, or the
    /// abscissa the result does not reach.
    pub failure: Option<String>,
}

/// The worst point of a check.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Worst {
    /// The abscissa value (in the abscissa's unit).
    pub at: f64,
    /// The result, interpolated to `at`.
    pub got: f64,
    pub reference: f64,
    /// |got − reference|.
    pub error: f64,
    /// atol + rtol·|reference|.
    pub tolerance: f64,
}

/// What stopped a case before its comparison.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    /// Its `options.toml` (or the system file it names) could not be read or is wrong.
    Options,
    /// Its `reference.csv` could not be read.
    Reference,
    /// The FMUs could not run it.
    Simulation,
}

impl std::fmt::Display for Stage {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Stage::Options => "options.toml",
            Stage::Reference => "reference.csv",
            Stage::Simulation => "simulation",
        })
    }
}

/// How one case ended.
#[derive(Debug, Clone)]
pub enum Outcome {
    /// It ran and was compared: one check per compared variable.
    Checked(Vec<Check>),
    /// It could not be loaded or run; the message names the case and the culprit.
    Error { stage: Stage, message: String },
}

/// One case's outcome and the wall time it took (load, simulation and comparison).
#[derive(Debug, Clone)]
pub struct CaseReport {
    pub name: String,
    pub seconds: f64,
    pub outcome: Outcome,
}

impl CaseReport {
    /// Whether every check of the case passed.
    pub fn passed(&self) -> bool {
        matches!(&self.outcome, Outcome::Checked(c) if c.iter().all(|c| c.passed))
    }

    /// Its checks (none for a case that could not run).
    pub fn checks(&self) -> &[Check] {
        match &self.outcome {
            Outcome::Checked(c) => c,
            Outcome::Error { .. } => &[],
        }
    }
}

/// Whether a case applies to the FMUs available: its own FMU, or every FMU of its system,
/// is there. A case that cannot tell (its system file is wrong) applies, so that it fails.
fn applies(case: &Result<Case, BrokenCase>, available: &[String]) -> bool {
    match case {
        Ok(c) => case_fmus(c).map_or(true, |ids| ids.iter().all(|id| available.contains(id))),
        Err(_) => true,
    }
}

/// The cases that apply to the FMUs available (see [`verify`]).
pub fn applicable<'a>(
    cases: &'a [Result<Case, BrokenCase>],
    available: &[String],
) -> Vec<&'a Result<Case, BrokenCase>> {
    cases.iter().filter(|c| applies(c, available)).collect()
}

/// Verifies every case that applies to the FMUs available, in case order; a case whose
/// `options.toml` is wrong (a [`BrokenCase`]) is reported as an error, and the others still
/// run. `done` is called after each case.
pub fn verify(
    cases: &[Result<Case, BrokenCase>],
    fmu_dir: &Path,
    available: &[String],
    mut done: impl FnMut(&CaseReport),
) -> Vec<CaseReport> {
    let mut reports = Vec::new();
    for case in applicable(cases, available) {
        let started = Instant::now();
        let (name, outcome) = match case {
            Err(b) => (
                b.name.clone(),
                Outcome::Error {
                    stage: Stage::Options,
                    message: format!("{}: {}", b.name, b.error),
                },
            ),
            Ok(c) => (c.name.clone(), run_case(c, fmu_dir)),
        };
        let report = CaseReport {
            name,
            seconds: started.elapsed().as_secs_f64(),
            outcome,
        };
        done(&report);
        reports.push(report);
    }
    reports
}

/// Reads a case's reference, runs it and compares.
fn run_case(case: &Case, fmu_dir: &Path) -> Outcome {
    let error = |stage, e: &dyn std::fmt::Display| Outcome::Error {
        stage,
        message: format!("{}: {e}", case.name),
    };
    if let Err(e) = case_fmus(case) {
        return error(Stage::Options, &e);
    }
    let reference = match Table::read(&case.dir.join("reference.csv")) {
        Ok(t) => t,
        Err(e) => return error(Stage::Reference, &e),
    };
    match simulate_case(&case.dir, &case.options, fmu_dir, case.options.tolerance) {
        Ok(sim) => Outcome::Checked(compare(
            &case.name,
            &case.options,
            &sim.table,
            &reference,
            &sim.units,
        )),
        Err(e @ VerifyError::Options(_)) => error(Stage::Options, &e),
        Err(e) => error(Stage::Simulation, &format!("the simulation failed: {e}")),
    }
}
