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
//! - [`generate`]: new references.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::system::ParamValue;
pub use crate::table::{Table, TableError};

pub mod case;
pub mod compare;
pub mod generate;
pub mod report;

pub use case::{available_fmus, case_fmus, load_cases, simulate_case, Case};
pub use compare::{compare, interpolate};
pub use generate::generate;
pub use report::{junit, report};

/// Errors of `aem verify` that stop it (a case that fails to run fails its checks instead).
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
    #[error("the simulation has no variable '{0}'")]
    NoVariable(String),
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
    /// Largest |y − y_ref|.
    pub max_error: f64,
    /// |y − y_ref| at the point of the largest error ratio (error / tolerance).
    pub worst_error: f64,
    /// atol + rtol·|y_ref| at that point.
    pub tolerance: f64,
    /// Where the worst point is (x value).
    pub at: f64,
    pub passed: bool,
    /// Set when the case could not be run or compared.
    pub failure: Option<String>,
}

/// Verifies every applicable case; the checks in case order.
pub fn verify(
    cases: &[Case],
    fmu_dir: &Path,
    available: &[String],
) -> Result<Vec<Check>, VerifyError> {
    let mut checks = Vec::new();
    for case in cases {
        let needed = case_fmus(case)?;
        if !needed.iter().all(|id| available.contains(id)) {
            continue;
        }
        let fail_all = |msg: String| {
            case.options
                .compare
                .iter()
                .map(|c| Check {
                    case: case.name.clone(),
                    variable: c.variable.clone(),
                    max_error: f64::INFINITY,
                    worst_error: f64::INFINITY,
                    tolerance: c.atol,
                    at: f64::NAN,
                    passed: false,
                    failure: Some(msg.clone()),
                })
                .collect::<Vec<_>>()
        };
        let ref_path = case.dir.join("reference.csv");
        let reference = match Table::read(&ref_path) {
            Ok(t) => t,
            Err(e) => {
                checks.extend(fail_all(e.to_string()));
                continue;
            }
        };
        match simulate_case(&case.dir, &case.options, fmu_dir, case.options.tolerance) {
            Ok(result) => checks.extend(compare(&case.name, &case.options, &result, &reference)),
            Err(e) => checks.extend(fail_all(format!("simulation failed: {e}"))),
        }
    }
    Ok(checks)
}
