//! The co-simulation master: loads FMI 2.0 Co-Simulation FMUs with the `fmi` crate, connects
//! outputs to inputs as a [`SystemFile`] declares, and steps them on a fixed communication grid
//! t = start + n·h (never accumulated), Jacobi style: every FMU steps from the values all FMUs
//! had at the start of the step.
//!
//! A system file is checked against the FMUs' model descriptions before anything runs
//! ([`check`]): unknown FMUs or variables, a parameter of the wrong type, a connection that
//! does not join an output to an input of the same type, or an input fed twice is refused with
//! a message naming it.
//!
//! Every parameter and start value the system file (or an override) sets must lie in the
//! variable's declared `[min, max]`; `NAME_deg` sets an angle `NAME` declared in rad from
//! degrees ([`crate::system`]). All of it is checked before any FMU is instantiated.
//!
//! FMU log messages are captured per thread ([`log_capture`]) and attached to the error of a
//! failing call. A Discard with `fmi2Terminated` ends the run at that step; any other Discard,
//! Error or Fatal ends it with an error that names the FMU and the call ([`run`]). Rows
//! written until then are kept ([`output`]).
//!
//! Every run has an [`Outcome`]:
//! - `error`: an error ended the run (or kept it from starting);
//! - `escaped`: an FMU ended the run and its Boolean output `escaped` is true;
//! - `impact`: an FMU ended the run otherwise (its own reason, e.g. its Boolean `impact`, and
//!   its last log line are kept in [`RunOutcome::terminated_by`]);
//! - `time_limit`: the experiment's stop time was reached.
//!
//! - [`types`]: variable types and descriptions, [`MasterError`];
//! - [`load`]: one FMU's model description;
//! - [`ranges`]: the declared `min`/`max`/units of its Real variables (read from the XML);
//! - [`check`]: the system check ([`prepare`]);
//! - `links`, `metrics`: connections and metrics resolved to value references;
//! - [`run`]: the stepping loop;
//! - [`me`]: Model Exchange (`experiment.mode = "model-exchange"`): the algebraic-loop check
//!   and the integration of every FMU's states with one CVODE;
//! - [`output`]: the CSV of every variable;
//! - [`text`]: numbers in messages and tables.

use std::collections::BTreeMap;
use std::path::Path;

use crate::system::{ParamValue, SystemFile};

pub mod check;
mod links;
pub mod load;
pub mod log_capture;
pub mod me;
mod metrics;
pub mod output;
pub mod ranges;
pub mod run;
pub mod text;
pub mod types;

pub use check::{check_parameter, prepare, resolve_parameter, resolve_parameters};
pub use load::Unit;
pub use log_capture::install_log_capture;
pub use run::{Outcome, RunOutcome, Termination};
pub use text::plain;
pub use types::{DisplayUnit, MasterError, VarInfo, VarType};

use links::LinkGroup;
use metrics::MetricSet;
use output::OutputColumns;

/// Parameter values that replace or add to the system file's, per FMU instance.
pub type Overrides = BTreeMap<String, BTreeMap<String, ParamValue>>;

/// A system checked against its FMUs, ready to run.
pub struct Prepared {
    pub system: SystemFile,
    pub units: Vec<Unit>,
    links: Vec<LinkGroup>,
    /// The link groups in the order they are propagated in Initialization Mode: by the
    /// topological order of their source FMU (sources first), so that a chain
    /// A -> B -> C reaches C with B's initial outputs computed from A's.
    init_order: Vec<usize>,
    /// The Real connections carried with their first derivative as well
    /// (`experiment.input_interpolation`, a source with `maxOutputDerivativeOrder` >= 1, a
    /// target with `canInterpolateInputs`, both continuous).
    derivative_links: Vec<LinkGroup>,
    metrics: MetricSet,
    /// The columns of the CSV.
    columns: OutputColumns,
    /// Model Exchange (`experiment.mode = "model-exchange"`): the connections in dependency
    /// order ([`me`]).
    me_plan: Option<me::Plan>,
}

impl Prepared {
    /// The metric names with their units (see the system file's `[metrics]`), in name order.
    pub fn metric_units(&self) -> Vec<(String, Option<String>)> {
        self.metrics
            .names()
            .iter()
            .cloned()
            .zip(self.metrics.units())
            .collect()
    }
}

/// Loads and checks a system file; an error begins with the file's path.
pub fn prepare_file(path: &Path) -> Result<Prepared, MasterError> {
    let system = SystemFile::load(path).map_err(|e| MasterError {
        call: e.path.display().to_string(),
        message: e.reason,
        log: vec![],
    })?;
    let dir = path.parent().unwrap_or(Path::new("."));
    prepare(system, dir).map_err(|e| e.in_file(path))
}

/// Loads, checks and runs a system file.
pub fn run_file(
    path: &Path,
    csv: Option<&mut dyn std::io::Write>,
    progress: impl FnMut(f64),
) -> Result<RunOutcome, MasterError> {
    Ok(prepare_file(path)?.run(csv, progress))
}
