//! System files for the co-simulation master: which FMUs, their parameters, the connections
//! between them, the experiment, and the metrics of the summary. TOML (or JSON with a `.json`
//! extension):
//!
//! ```toml
//! [experiment]
//! start_time = 0.0
//! stop_time = 300000.0
//! step_size = 1.0           # communication step h: t = start + n h, never accumulated
//! output_interval = 10.0    # CSV rows every 10 s (a multiple of step_size); default: every step
//! tolerance = 1e-8          # optional, passed to fmi2SetupExperiment (and CVODE's rtol in
//!                           # model-exchange mode)
//! mode = "co-simulation"    # or "model-exchange": one CVODE for every FMU (crate::master::me)
//!
//! [fmus.entry]
//! fmu = "ChipSatEntry"      # a model identifier, looked up in the FMU folder, or:
//! # path = "some/where/ChipSatEntry.fmu"   (relative to the system file)
//! [fmus.entry.parameters]
//! thickness = 25e-6
//!
//! [[connections]]
//! from = "entry.density"
//! to = "thermal.density"
//!
//! [metrics]                 # name = "kind:instance.variable"
//! useful_time_s = "final:entry.time_in_band"
//! peak_heat_flux_W_m2 = "max:thermal.heat_flux"
//! time_to_ground_s = "terminated:entry"
//! ```
//!
//! Parameters are set in the FMU's own units (SI). An angle declared in rad can be written in
//! degrees with a `_deg` suffix: `gamma0_deg = 5` sets `gamma0` to 5·π/180 rad
//! ([`deg_key`]); writing both `gamma0` and `gamma0_deg` is an error, and so is `_deg` on a
//! variable not declared in rad. The same holds for parameter overrides.
//!
//! Metric kinds: `final`, `max`, `min` (over every communication point), `first_true` (time a
//! Boolean first became true, null if never), `terminated` (the time an FMU ended the
//! simulation, null if it did not), `max_until:t:inst.variable` (maximum up to time t),
//! `at_fall:inst.boolean:inst.variable` (the variable when the
//! Boolean first goes from true to false, null if it never does), `at_rise:inst.boolean:inst.variable`
//! (the variable when the Boolean first goes from false to true, or is true at the first
//! communication point; null if never).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Deserialize;

/// A parsed system file (not yet checked against the FMUs).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SystemFile {
    #[serde(default)]
    pub description: String,
    pub experiment: Experiment,
    pub fmus: BTreeMap<String, FmuEntry>,
    #[serde(default)]
    pub connections: Vec<Connection>,
    #[serde(default, deserialize_with = "metric_specs")]
    pub metrics: BTreeMap<String, MetricSpec>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Experiment {
    #[serde(default)]
    pub start_time: f64,
    pub stop_time: f64,
    pub step_size: f64,
    pub output_interval: Option<f64>,
    /// Finer output early on: pairs [until_s, interval_s]; a row is written at a step end
    /// t ≤ until_s every interval_s (a multiple of step_size), the first matching pair wins.
    #[serde(default)]
    pub output_schedule: Vec<[f64; 2]>,
    pub tolerance: Option<f64>,
    /// First-order coupling: a connection whose source FMU provides output derivatives
    /// (`maxOutputDerivativeOrder` >= 1) and whose target can interpolate its inputs
    /// (`canInterpolateInputs`) carries the output's derivative at each communication point
    /// into `fmi2SetRealInputDerivatives`, so that the target extrapolates the input over the
    /// step (second-order coupling error instead of the zero-order hold's first order).
    /// Default true; false holds every input over the step. Co-simulation only: model
    /// exchange passes every connection at every right-hand side.
    #[serde(default = "yes")]
    pub input_interpolation: bool,
    /// How the FMUs are driven: `"co-simulation"` (default: each FMU steps itself on the
    /// communication grid) or `"model-exchange"` (the master integrates every FMU's continuous
    /// states with one CVODE, [`crate::master::me`]).
    #[serde(default)]
    pub mode: Mode,
}

/// The FMI interface the master drives the FMUs through (`experiment.mode`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Mode {
    /// FMI 2.0 Co-Simulation: `fmi2DoStep` on the communication grid, Jacobi style.
    #[default]
    CoSimulation,
    /// FMI 2.0 Model Exchange: the master's own CVODE integrates the coupled system.
    ModelExchange,
}

impl Mode {
    /// "co-simulation" or "model-exchange", as in the system file.
    pub fn as_str(self) -> &'static str {
        match self {
            Mode::CoSimulation => "co-simulation",
            Mode::ModelExchange => "model-exchange",
        }
    }
}

fn yes() -> bool {
    true
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FmuEntry {
    /// Model identifier, looked up in the FMU folder.
    pub fmu: Option<String>,
    /// Path to the .fmu, relative to the system file.
    pub path: Option<PathBuf>,
    #[serde(default)]
    pub parameters: BTreeMap<String, ParamValue>,
}

/// A parameter value as written in the system file.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum ParamValue {
    Bool(bool),
    Int(i64),
    Real(f64),
    Str(String),
}

impl std::fmt::Display for ParamValue {
    /// As written in TOML: `true`, `5`, `2.5e-5`, `"venus"`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ParamValue::Bool(b) => write!(f, "{b}"),
            ParamValue::Int(i) => write!(f, "{i}"),
            ParamValue::Real(x) => write!(f, "{x}"),
            ParamValue::Str(s) => write!(f, "\"{s}\""),
        }
    }
}

/// The suffix of a parameter key written in degrees.
pub const DEG_SUFFIX: &str = "_deg";

/// `NAME` of a key `NAME_deg` (a value in degrees for the variable `NAME` in rad), else None.
pub fn deg_key(key: &str) -> Option<&str> {
    key.strip_suffix(DEG_SUFFIX).filter(|n| !n.is_empty())
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Connection {
    pub from: String,
    pub to: String,
}

/// An `instance.variable` reference.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct VarRef {
    pub instance: String,
    pub variable: String,
}

/// A name that is not of the form `instance.variable`.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("'{0}' is not of the form instance.variable")]
pub struct NotInstanceVariable(pub String);

/// A metric whose text does not parse: its name and why.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("metric '{name}': {reason}")]
pub struct MetricSpecError {
    pub name: String,
    pub reason: String,
}

impl VarRef {
    /// Splits "instance.variable" at the first dot (variable names may contain dots).
    pub fn parse(s: &str) -> Result<VarRef, NotInstanceVariable> {
        let (instance, variable) = split_name(s)?;
        Ok(VarRef { instance, variable })
    }
}

impl std::fmt::Display for VarRef {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}.{}", self.instance, self.variable)
    }
}

/// A metric of the summary, parsed once from its "kind:instance.variable" text.
#[derive(Debug, Clone, PartialEq)]
pub enum MetricSpec {
    Final(VarRef),
    Max(VarRef),
    /// Maximum over the communication points up to (and including) the given time.
    MaxUntil(f64, VarRef),
    Min(VarRef),
    FirstTrue(VarRef),
    Terminated(String),
    /// Value of `value` when the Boolean `condition` first goes from true to false, e.g. a
    /// quantity when the vehicle leaves the altitude band.
    AtFall {
        condition: VarRef,
        value: VarRef,
        /// `at_rise`: when the condition first goes from false to true instead.
        rising: bool,
    },
}

impl MetricSpec {
    /// Parses "kind:instance.variable" (or "terminated:instance").
    pub fn parse(name: &str, text: &str) -> Result<MetricSpec, MetricSpecError> {
        let bad = |reason: String| MetricSpecError {
            name: name.to_string(),
            reason,
        };
        let (kind, target) = text.split_once(':').ok_or_else(|| {
            bad(format!(
                "expected \"kind:instance.variable\", got \"{text}\""
            ))
        })?;
        let var = |s: &str| VarRef::parse(s).map_err(|e| bad(e.to_string()));
        if kind == "terminated" {
            return Ok(MetricSpec::Terminated(target.to_string()));
        }
        if kind == "max_until" {
            let (t, what) = target.split_once(':').ok_or_else(|| {
                bad(format!(
                    "expected \"max_until:time:instance.variable\", got \"{text}\""
                ))
            })?;
            let t: f64 = t.parse().map_err(|_| bad(format!("'{t}' is not a time")))?;
            return Ok(MetricSpec::MaxUntil(t, var(what)?));
        }
        if kind == "at_fall" || kind == "at_rise" {
            let (cond, what) = target.split_once(':').ok_or_else(|| {
                bad(format!(
                    "expected \"{kind}:instance.boolean:instance.variable\", got \"{text}\""
                ))
            })?;
            let condition = var(cond)?;
            return Ok(MetricSpec::AtFall {
                condition,
                value: var(what)?,
                rising: kind == "at_rise",
            });
        }
        let v = var(target)?;
        match kind {
            "final" => Ok(MetricSpec::Final(v)),
            "max" => Ok(MetricSpec::Max(v)),
            "min" => Ok(MetricSpec::Min(v)),
            "first_true" => Ok(MetricSpec::FirstTrue(v)),
            other => Err(bad(format!(
                "unknown kind '{other}' (expected final, max, max_until, min, first_true, at_fall, at_rise or terminated)"
            ))),
        }
    }
}

/// The `[metrics]` table, each value parsed into a [`MetricSpec`] as it is read.
fn metric_specs<'de, D: serde::Deserializer<'de>>(
    d: D,
) -> Result<BTreeMap<String, MetricSpec>, D::Error> {
    let texts = BTreeMap::<String, String>::deserialize(d)?;
    texts
        .iter()
        .map(|(name, text)| {
            MetricSpec::parse(name, text)
                .map(|m| (name.clone(), m))
                .map_err(serde::de::Error::custom)
        })
        .collect()
}

/// Splits "instance.variable" at the first dot (variable names may contain dots).
pub fn split_name(s: &str) -> Result<(String, String), NotInstanceVariable> {
    match s.split_once('.') {
        Some((a, b)) if !a.is_empty() && !b.is_empty() => Ok((a.to_string(), b.to_string())),
        _ => Err(NotInstanceVariable(s.to_string())),
    }
}

/// A system file that cannot be read, parsed or accepted: the file and why.
#[derive(Debug, Clone, thiserror::Error)]
#[error("{}: {reason}", path.display())]
pub struct SystemError {
    pub path: PathBuf,
    pub reason: String,
}

impl SystemFile {
    /// Reads a system file (TOML, or JSON for a `.json` extension).
    pub fn load(path: &Path) -> Result<SystemFile, SystemError> {
        let failed = |reason: String| SystemError {
            path: path.to_path_buf(),
            reason,
        };
        let text = std::fs::read_to_string(path).map_err(|e| failed(e.to_string()))?;
        let sys: SystemFile = if path.extension().is_some_and(|e| e == "json") {
            serde_json::from_str(&text).map_err(|e| failed(e.to_string()))?
        } else {
            toml::from_str(&text).map_err(|e| failed(e.to_string()))?
        };
        sys.check_experiment().map_err(failed)?;
        Ok(sys)
    }

    fn check_experiment(&self) -> Result<(), String> {
        let e = &self.experiment;
        if !e.start_time.is_finite() {
            return Err(format!(
                "experiment.start_time must be finite, got {} s",
                e.start_time
            ));
        }
        if !(e.stop_time.is_finite() && e.stop_time > e.start_time) {
            return Err(format!(
                "experiment.stop_time must be after start_time = {} s, got {} s",
                e.start_time, e.stop_time
            ));
        }
        if !(e.step_size.is_finite() && e.step_size > 0.0) {
            return Err(format!(
                "experiment.step_size must be > 0 s, got {} s",
                e.step_size
            ));
        }
        let multiple = |x: f64| {
            let k = x / e.step_size;
            x.is_finite() && x > 0.0 && (k - k.round()).abs() < 1e-9 && k.round() >= 1.0
        };
        if let Some(o) = e.output_interval {
            if !multiple(o) {
                return Err(format!(
                    "experiment.output_interval must be a positive multiple of step_size = {} s, got {o} s",
                    e.step_size
                ));
            }
        }
        for (k, [until, every]) in e.output_schedule.iter().enumerate() {
            if !(until.is_finite() && multiple(*every)) {
                return Err(format!(
                    "experiment.output_schedule[{k}] = [{until}, {every}]: needs a finite time in s and an interval in s that is a positive multiple of step_size = {} s",
                    e.step_size
                ));
            }
        }
        if let Some(t) = e.tolerance {
            if !(t.is_finite() && t > 0.0) {
                return Err(format!("experiment.tolerance must be > 0, got {t}"));
            }
        }
        for (name, f) in &self.fmus {
            if f.fmu.is_some() == f.path.is_some() {
                return Err(format!(
                    "fmus.{name}: give exactly one of 'fmu' (model identifier) or 'path'"
                ));
            }
        }
        Ok(())
    }

    /// Whether the step ending at step count `n_done` (time `t`) writes a CSV row.
    pub fn writes_row(&self, n_done: u64, t: f64) -> bool {
        let h = self.experiment.step_size;
        let every = self
            .experiment
            .output_schedule
            .iter()
            .find(|[until, _]| t <= *until + 1e-9 * h)
            .map(|[_, every]| *every)
            .or(self.experiment.output_interval)
            .unwrap_or(h);
        n_done.is_multiple_of(((every / h).round() as u64).max(1))
    }
}

/// The folder holding the packaged FMUs: [`crate::locate::fmu_dir`] (`--fmu-dir`, else
/// `$AEM_FMU_DIR`, else the distribution's `share/aem/fmu`, else the source tree's
/// `target/fmu`); `target/fmu` (relative to the working directory) when none is found.
pub fn fmu_dir() -> PathBuf {
    crate::locate::fmu_dir().map_or_else(|_| PathBuf::from("target/fmu"), |d| d.path.clone())
}

/// Where an FMU entry's file is.
pub fn resolve_fmu_path(entry: &FmuEntry, system_dir: &Path) -> PathBuf {
    match (&entry.fmu, &entry.path) {
        (Some(id), _) => fmu_dir().join(format!("{id}.fmu")),
        (None, Some(p)) if p.is_absolute() => p.clone(),
        (None, Some(p)) => system_dir.join(p),
        (None, None) => unreachable!("checked in SystemFile::load"),
    }
}
