//! Many runs of one system: parametric sweeps (`aem sweep`) and swarm Monte Carlo
//! (`aem montecarlo`), on every local core.
//!
//! Each worker thread loads its own copy of the FMUs (FMU instances share no state) and takes
//! run indices from a shared counter; results are stored by index, so the output does not
//! depend on the number of workers or on scheduling.
//!
//! # Random numbers (shared with `examples/swarm_dask.py`)
//! Member `i` of a Monte Carlo run with seed `s` draws from its own SplitMix64 stream started at
//! `s + i · 0x9E3779B97F4A7C15` (wrapping). Uniforms are `(x >> 11) · 2⁻⁵³`; normals use
//! Box–Muller on two uniforms, `√(−2 ln(1 − u1)) · cos(2π u2)`; log-normals are `exp` of a
//! normal. `uniform_int:low:high` is `low + floor(u · (high − low + 1))`; `member` (a seed of
//! its own per member, for an Integer such as the turbulence `seed`) is `x >> 33`, one draw;
//! `fixed:v` draws nothing. Distributions are drawn in the order they are given. The Python
//! example implements the same generator and the first three kinds, so the same seed gives the
//! same members.

#![allow(non_snake_case)]

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use crate::master::ranges::{declared_ranges, DeclaredRange};
use crate::master::{prepare, Overrides, Prepared, RunOutcome};
use crate::progress::{Mode, Progress};
use crate::system::{ParamValue, SystemFile};

mod montecarlo;
mod random;
mod range;
mod stats;
mod sweep;

pub use montecarlo::{
    campaign_stats, draw_members, montecarlo, CampaignStats, MonteCarloArgs, MonteCarloOutput,
    THERMAL_METRIC,
};
pub use random::{Distribution, SplitMix64};
pub use range::{metric_unit, round_significant, short_number, table_number};
pub use stats::{percentile, stats, Stats};
pub use sweep::{parse_values, sweep, SweepArgs, SweepOutput, TABLE8};

/// Errors of a campaign, before or around its runs (a run that fails is recorded instead).
#[derive(Debug, Clone, thiserror::Error)]
pub enum CampaignError {
    #[error(transparent)]
    System(#[from] crate::system::SystemError),
    #[error(transparent)]
    Master(#[from] crate::master::MasterError),
    #[error(transparent)]
    Table(#[from] crate::table::TableError),
    #[error(transparent)]
    Locate(#[from] crate::locate::LocateError),
    #[error(transparent)]
    Plot(#[from] crate::plot::PlotError),
    /// A file or folder that cannot be written.
    #[error("{file}: {reason}")]
    File { file: String, reason: String },
    /// A parameter, value list, distribution or metric that does not fit the system.
    #[error("{0}")]
    Invalid(String),
}

impl CampaignError {
    pub(crate) fn file(path: &Path, e: impl std::fmt::Display) -> CampaignError {
        CampaignError::File {
            file: path.display().to_string(),
            reason: e.to_string(),
        }
    }
}

/// A parameter of the campaign: `instance.variable`, or a bare variable name when exactly one
/// FMU of the system has it; several joined with `+` receive the same value (e.g.
/// `entry.thickness+thermal.chip_thickness`).
#[derive(Debug, Clone, PartialEq)]
pub struct ParamRef {
    /// (instance, variable) pairs set to the same value.
    pub targets: Vec<(String, String)>,
    /// The name used for the CSV column (as written by the user).
    pub column: String,
    /// The declared range of each target (parallel to `targets`; default for a non-Real
    /// variable).
    pub ranges: Vec<DeclaredRange>,
    /// Whether a target is an Integer variable (e.g. ChipSatEntry's turbulence `seed`): its
    /// values are then whole numbers, set as Integers.
    pub integer: bool,
}

impl ParamRef {
    /// Adds this parameter's value to a set of overrides.
    /// An Integer parameter receives whole values as Integers (a fractional value stays Real
    /// and is refused by the system's check, naming the variable).
    pub fn apply(&self, overrides: &mut Overrides, v: f64) {
        let value = if self.integer && v.fract() == 0.0 && v.abs() <= i32::MAX as f64 {
            ParamValue::Int(v as i64)
        } else {
            ParamValue::Real(v)
        };
        for (inst, var) in &self.targets {
            overrides
                .entry(inst.clone())
                .or_default()
                .insert(var.clone(), value.clone());
        }
    }
}

/// Resolves a user-written parameter name against the system's FMUs.
pub fn resolve_param(prepared: &Prepared, name: &str) -> Result<ParamRef, CampaignError> {
    let mut targets = Vec::new();
    for part in name.split('+') {
        let part = part.trim();
        if let Some((inst, var)) = part.split_once('.') {
            if prepared.units.iter().any(|u| u.name == inst) {
                targets.push((inst.to_string(), var.to_string()));
                continue;
            }
        }
        let owners: Vec<&str> = prepared
            .units
            .iter()
            .filter(|u| u.var(part).is_some())
            .map(|u| u.name.as_str())
            .collect();
        match owners.as_slice() {
            [one] => targets.push((one.to_string(), part.to_string())),
            [] => {
                return Err(CampaignError::Invalid(format!(
                    "parameter '{part}': no FMU of the system has a variable of that name"
                )))
            }
            many => {
                return Err(CampaignError::Invalid(format!(
                    "parameter '{part}' is ambiguous (in {}): write instance.{part}",
                    many.join(", ")
                )))
            }
        }
    }
    let mut ranges = Vec::new();
    let mut integer = false;
    for (inst, var) in &targets {
        let unit = prepared.units.iter().find(|u| &u.name == inst);
        integer |= unit
            .and_then(|u| u.var(var))
            .is_some_and(|v| v.ty == crate::master::VarType::Integer);
        let declared = match unit {
            Some(u) => declared_ranges(u)?.remove(var).unwrap_or_default(),
            None => DeclaredRange::default(),
        };
        ranges.push(declared);
    }
    Ok(ParamRef {
        targets,
        column: name.to_string(),
        ranges,
        integer,
    })
}

/// One run of a campaign: its parameter values and what it produced.
#[derive(Debug, Clone)]
pub struct RunRecord {
    pub values: Vec<f64>,
    pub metrics: BTreeMap<String, Option<f64>>,
    /// Why the run did not end normally, on one line ([`one_line`]); None if it did.
    pub error: Option<String>,
}

/// A run that failed, as listed in summary.json / stats.json and printed.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct FailedRun {
    /// Its index (0-based: the row of sweep.csv / members.csv after the header).
    pub index: usize,
    /// Its parameter values, by column name.
    pub values: BTreeMap<String, f64>,
    /// Its error, on one line.
    pub error: String,
    /// "thickness = 0 m, angle_of_attack = 0.8 rad" (for printing).
    #[serde(skip)]
    pub label: String,
}

/// The failed runs of a campaign, in index order.
pub fn failed_runs(params: &[ParamRef], records: &[RunRecord]) -> Vec<FailedRun> {
    records
        .iter()
        .enumerate()
        .filter_map(|(index, r)| {
            let error = r.error.clone()?;
            let label = params
                .iter()
                .zip(&r.values)
                .map(|(p, v)| format!("{} = {}", p.column, p.with_unit(*v)))
                .collect::<Vec<_>>()
                .join(", ");
            Some(FailedRun {
                index,
                values: params
                    .iter()
                    .zip(&r.values)
                    .map(|(p, v)| (p.column.clone(), *v))
                    .collect(),
                error,
                label,
            })
        })
        .collect()
}

/// Prints every failed run on stderr ("montecarlo: member 3 (v0 = 7190 m/s) failed: ...")
/// and a count of them, ending "; exiting with an error" unless `keep_going`.
pub fn print_failed(label: &str, noun: &str, failed: &[FailedRun], total: usize, keep_going: bool) {
    if failed.is_empty() {
        return;
    }
    for f in failed {
        eprintln!(
            "{label}: {noun} {} ({}) failed: {}",
            f.index, f.label, f.error
        );
    }
    let tail = if keep_going {
        " (--keep-going: exiting with success)"
    } else {
        "; exiting with an error (--keep-going to exit with success)"
    };
    eprintln!("{label}: {} of {total} {noun}s failed{tail}", failed.len());
}

/// Prints the path of every file written, one a line: "wrote results/sweep/sweep.csv".
pub fn print_written(paths: &[std::path::PathBuf]) {
    for p in paths {
        crate::outln!("wrote {}", p.display());
    }
}

/// An error text on one line: its lines joined by " | ", without the FMU log's header and
/// its informational lines (`[INFO] ...`).
pub fn one_line(text: &str) -> String {
    text.lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && *l != "FMU log:" && !l.starts_with("[INFO]"))
        .collect::<Vec<_>>()
        .join(" | ")
}

/// Runs `runs` (each a list of values for `params`) on `jobs` worker threads. `progress` gets
/// the number of finished runs.
pub fn run_all(
    prepared: &Prepared,
    params: &[ParamRef],
    runs: &[Vec<f64>],
    jobs: usize,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<Vec<RunRecord>, CampaignError> {
    let next = AtomicUsize::new(0);
    let done = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<RunRecord>>> = Mutex::new(vec![None; runs.len()]);
    // One loaded copy of the FMUs serves every worker: instances of one FMU share no mutable
    // state, and sharing the code keeps the cores' caches for the data.
    std::thread::scope(|scope| {
        for _ in 0..jobs.max(1).min(runs.len().max(1)) {
            scope.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                if i >= runs.len() {
                    break;
                }
                let mut overrides = Overrides::new();
                for (p, v) in params.iter().zip(&runs[i]) {
                    p.apply(&mut overrides, *v);
                }
                // A value outside a declared range (a drawn one) fails the run unrun.
                let outside = params
                    .iter()
                    .zip(&runs[i])
                    .find_map(|(p, v)| p.check(*v).err());
                let rec = match outside {
                    Some(e) => RunRecord {
                        values: runs[i].clone(),
                        metrics: prepared
                            .system
                            .metrics
                            .keys()
                            .map(|m| (m.clone(), None))
                            .collect(),
                        error: Some(e),
                    },
                    None => {
                        let out: RunOutcome = prepared.run_with(&overrides, None, |_| {});
                        RunRecord {
                            values: runs[i].clone(),
                            metrics: out.metrics,
                            error: out.error.map(|e| one_line(&e.to_string())),
                        }
                    }
                };
                results.lock().unwrap()[i] = Some(rec);
                progress(done.fetch_add(1, Ordering::Relaxed) + 1);
            });
        }
    });
    Ok(results
        .into_inner()
        .unwrap()
        .into_iter()
        .map(|r| r.expect("every run finished"))
        .collect())
}

/// How a campaign runs: workers, and the progress shown on stderr ("LABEL: n/N UNIT").
pub(crate) struct Running<'a> {
    pub jobs: usize,
    pub progress: bool,
    pub label: &'a str,
    pub unit: &'a str,
}

impl<'a> Running<'a> {
    pub fn new((jobs, progress): (usize, bool), label: &'a str, unit: &'a str) -> Self {
        Running {
            jobs,
            progress,
            label,
            unit,
        }
    }
}

/// Runs a campaign on `jobs` workers (showing progress if asked) and writes its runs to
/// `csv` (creating the folder).
pub(crate) fn run_and_write(
    prepared: &Prepared,
    params: &[ParamRef],
    runs: &[Vec<f64>],
    metric_names: &[String],
    how: &Running,
    csv: &Path,
) -> Result<Vec<RunRecord>, CampaignError> {
    let progress = Progress::new(
        how.label,
        runs.len() as u64,
        how.unit,
        Mode::detect(how.progress),
    );
    let records = run_all(prepared, params, runs, how.jobs, &|done| {
        progress.set(done as u64)
    });
    match &records {
        Ok(_) => progress.finish(),
        Err(e) => progress.abandon(&e.to_string()),
    }
    let records = records?;
    let dir = csv.parent().unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir).map_err(|e| CampaignError::file(dir, e))?;
    write_runs_csv(csv, params, metric_names, &records)?;
    Ok(records)
}

/// Writes one row per run: parameter columns, metric columns, and the error (empty if none),
/// numbers as Rust prints them, the error text quoted by the CSV writer.
pub fn write_runs_csv(
    path: &Path,
    params: &[ParamRef],
    metric_names: &[String],
    records: &[RunRecord],
) -> Result<(), CampaignError> {
    let mut header: Vec<&str> = params.iter().map(|p| p.column.as_str()).collect();
    header.extend(metric_names.iter().map(String::as_str));
    header.push("error");
    let rows = records.iter().map(|r| {
        let mut row: Vec<String> = r.values.iter().map(f64::to_string).collect();
        for m in metric_names {
            let v = r.metrics.get(m).copied().flatten();
            row.push(v.map_or(String::new(), |v| v.to_string()));
        }
        row.push(r.error.clone().unwrap_or_default());
        row
    });
    Ok(crate::table::write_file(path, &header, rows)?)
}

/// Writes `value` as pretty JSON to `path`.
pub(crate) fn write_json(path: &Path, value: &impl serde::Serialize) -> Result<(), CampaignError> {
    let text = serde_json::to_string_pretty(value).map_err(|e| CampaignError::file(path, e))?;
    std::fs::write(path, text + "\n").map_err(|e| CampaignError::file(path, e))
}

pub(crate) fn load_system(path: &Path) -> Result<(SystemFile, Prepared), CampaignError> {
    let system = SystemFile::load(path)?;
    crate::mission::ensure_fmus(&system)?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let prepared = prepare(system.clone(), dir)?;
    Ok((system, prepared))
}

/// Checks a campaign before anything runs: the parameters with one run's values (names,
/// causality and types against the FMUs), and that `metric` is one of the system's metrics.
/// Returns the system's metric names.
pub(crate) fn check_campaign(
    prepared: &Prepared,
    (system, path): (&SystemFile, &Path),
    params: &[ParamRef],
    values: &[f64],
    metric: &str,
) -> Result<Vec<String>, CampaignError> {
    let mut probe = Overrides::new();
    for (p, v) in params.iter().zip(values) {
        p.apply(&mut probe, *v);
    }
    prepared.check_overrides(&probe)?;
    let metric_names: Vec<String> = system.metrics.keys().cloned().collect();
    if !metric_names.iter().any(|m| m == metric) {
        return Err(CampaignError::Invalid(format!(
            "--metric {metric}: {} has no such metric; its metrics are {}",
            path.display(),
            metric_names.join(", ")
        )));
    }
    Ok(metric_names)
}
