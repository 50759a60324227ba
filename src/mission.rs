//! `aem mission`: the product's main job. Runs the coupled Venus mission
//! (`examples/venus_mission.toml`: ChipSatEntry → ChipSatThermal → ChipSatPower) through the
//! co-simulation master, prints the outcome and the headline numbers and writes
//! `summary.json` (with `"outcome"`), the CSV of every variable and the plots, printing every
//! path it wrote.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use serde_json::json;

use crate::master::{plain, prepare, Outcome, RunOutcome};
use crate::progress::{Mode, Progress};
use crate::system::SystemFile;
use crate::table::{Table, TableError};

/// The default mission system file, `examples/venus_mission.toml` of the distribution or of
/// the source tree ([`crate::locate::example`]); that relative path when neither is found.
pub fn default_system() -> PathBuf {
    crate::locate::example("venus_mission.toml")
        .unwrap_or_else(|_| PathBuf::from("examples/venus_mission.toml"))
}

/// Checks that every FMU the system names by identifier is in the FMU folder
/// ([`crate::locate::fmu_dir`]), building them with `cargo xtask fmu` in the source tree.
pub fn ensure_fmus(system: &SystemFile) -> Result<(), crate::locate::LocateError> {
    let ids: Vec<String> = system.fmus.values().filter_map(|f| f.fmu.clone()).collect();
    if ids.is_empty() {
        return Ok(());
    }
    crate::locate::fmu_dir()?.ensure(&ids)
}

/// Errors of `aem mission`.
#[derive(Debug, Clone, thiserror::Error)]
pub enum MissionError {
    #[error(transparent)]
    System(#[from] crate::system::SystemError),
    #[error(transparent)]
    Locate(#[from] crate::locate::LocateError),
    #[error(transparent)]
    Master(#[from] crate::master::MasterError),
    #[error(transparent)]
    Table(#[from] crate::table::TableError),
    #[error(transparent)]
    Plot(#[from] crate::plot::PlotError),
    /// A file or folder that cannot be written.
    #[error("{file}: {reason}")]
    File { file: String, reason: String },
    /// The run ended with an error; the results so far are in `out`.
    #[error("{}: the mission stopped early at t = {} s (results so far are kept in {}):\n{error}", system.display(), plain(*time_s, 9), out.display())]
    Stopped {
        system: PathBuf,
        out: PathBuf,
        time_s: f64,
        error: Box<crate::master::MasterError>,
    },
    /// The run failed before its first step (e.g. an FMU refused its parameters).
    #[error("{}: the mission could not start:\n{error}", system.display())]
    NotStarted {
        system: PathBuf,
        error: Box<crate::master::MasterError>,
    },
}

fn file_error(path: &Path, e: impl std::fmt::Display) -> MissionError {
    MissionError::File {
        file: path.display().to_string(),
        reason: e.to_string(),
    }
}

/// The headline metrics, in the order they are printed, with their units.
pub const HEADLINE: &[(&str, &str, &str)] = &[
    ("time_to_ground_s", "time to surface", "h"),
    ("useful_time_s", "useful time at 47-51 km", "h"),
    ("peak_acceleration_load", "peak acceleration load", "g0"),
    ("peak_heat_flux_W_m2", "peak heat flux", "W/cm2"),
    ("peak_chip_temperature_K", "peak chip temperature", "K"),
    (
        "peak_entry_chip_temperature_K",
        "peak chip temperature, entry pulse",
        "K",
    ),
    ("brownout_time_s", "brown-out time", "s"),
    ("bits_transmitted", "data returned before brown-out", "kbit"),
];

/// A headline value in plain notation with its unit (and the SI value where the unit is
/// scaled).
fn format_metric(unit: &str, v: Option<f64>) -> String {
    match v {
        None => "n/a".into(),
        Some(x) => match unit {
            "h" => format!("{} h ({} s)", plain(x / 3600.0, 4), plain(x, 6)),
            "W/cm2" => format!("{} W/cm2 ({} W/m2)", plain(x / 1e4, 4), plain(x, 4)),
            "kbit" => format!("{} kbit", plain(x / 1e3, 4)),
            "s" => format!("{} s ({} h)", plain(x, 4), plain(x / 3600.0, 4)),
            _ => format!("{} {unit}", plain(x, 4)),
        },
    }
}

/// The headline table: the outcome, then every [`HEADLINE`] metric, the labels padded to the
/// longest so that every value starts in the same column.
pub fn headline_table(outcome: Outcome, metrics: &BTreeMap<String, Option<f64>>) -> String {
    let width = HEADLINE
        .iter()
        .map(|(_, label, _)| label.chars().count())
        .max()
        .unwrap_or(0)
        + 2;
    let mut s = format!("{:<width$}{outcome}\n", "outcome");
    for (name, label, unit) in HEADLINE {
        let v = metrics.get(*name).copied().flatten();
        let value = match (*name, v) {
            ("useful_time_s", Some(0.0)) => "0 s (the band was never reached)".to_string(),
            _ => format_metric(unit, v),
        };
        s += &format!("{label:<width$}{value}\n");
    }
    s
}

/// Runs a mission system file and writes everything into `out`. Every parameter is checked
/// before anything runs; a run that ends without an impact returns its [`RunOutcome`] (the
/// caller decides), one that ends with an error returns [`MissionError::Stopped`] (or
/// [`MissionError::NotStarted`]) after writing summary.json.
pub fn run(system_path: &Path, out: &Path, progress: bool) -> Result<RunOutcome, MissionError> {
    let system = SystemFile::load(system_path)?;
    ensure_fmus(&system)?;
    let prepared = prepare(system, system_path.parent().unwrap_or(Path::new(".")))
        .map_err(|e| e.in_file(system_path))?;
    std::fs::create_dir_all(out).map_err(|e| file_error(out, e))?;
    let csv_path = out.join("mission.csv");
    let file = File::create(&csv_path).map_err(|e| file_error(&csv_path, e))?;
    let mut w = BufWriter::new(file);
    let exp = &prepared.system.experiment;
    let span_s = exp.stop_time - exp.start_time;
    let bar = Progress::new(
        "mission",
        span_s.ceil() as u64,
        "s simulated",
        Mode::detect(progress),
    );
    let outcome = prepared.run(Some(&mut w), |f| bar.set((f * span_s) as u64));
    if outcome.outcome == Outcome::Impact {
        bar.finish();
    } else {
        bar.abandon(&format!("outcome {}", outcome.outcome));
    }
    w.flush().map_err(|e| file_error(&csv_path, e))?;
    drop(w);

    let mut metrics: BTreeMap<String, Option<f64>> = outcome.metrics.clone();
    // brownout_time is 0 until a brown-out happens: report null when none happened.
    if let (Some(Some(0.0)), Some(Some(b))) = (
        metrics.get("brownout_time_s").cloned(),
        metrics.get("brownout").cloned(),
    ) {
        if b == 0.0 {
            metrics.insert("brownout_time_s".into(), None);
        }
    }
    let mut summary = serde_json::Map::new();
    summary.insert("outcome".into(), json!(outcome.outcome));
    for (k, v) in &metrics {
        summary.insert(k.clone(), json!(v));
    }
    summary.insert("system".into(), json!(crate::locate::shown(system_path)));
    summary.insert("final_time_s".into(), json!(outcome.final_time));
    summary.insert("communication_steps".into(), json!(outcome.steps));
    summary.insert(
        "simulation_wall_time_s".into(),
        json!(outcome.simulation_wall_time_s),
    );
    if outcome.integrator_steps > 0 {
        // model exchange: the master's CVODE
        summary.insert("integrator_steps".into(), json!(outcome.integrator_steps));
        summary.insert("rhs_evaluations".into(), json!(outcome.rhs_evaluations));
        summary.insert(
            "event_indicator_evaluations".into(),
            json!(outcome.event_indicator_evaluations),
        );
    }
    summary.insert("terminated_by".into(), json!(outcome.terminated_by));
    summary.insert(
        "error".into(),
        json!(outcome.error.as_ref().map(|e| e.to_string())),
    );
    let summary_path = out.join("summary.json");
    std::fs::write(
        &summary_path,
        serde_json::to_string_pretty(&summary).expect("JSON of numbers and strings"),
    )
    .map_err(|e| file_error(&summary_path, e))?;

    let started = outcome.steps > 0;
    if started {
        crate::outln!("{}", prepared.system.description);
        crate::outln!("{}", headline_table(outcome.outcome, &metrics).trim_end());
    }
    crate::outln!("summary: {}", summary_path.display());
    crate::outln!("every variable: {}", csv_path.display());
    if let Some(e) = &outcome.error {
        return Err(if started {
            MissionError::Stopped {
                system: system_path.to_path_buf(),
                out: out.to_path_buf(),
                time_s: outcome.final_time,
                error: Box::new(e.clone()),
            }
        } else {
            MissionError::NotStarted {
                system: system_path.to_path_buf(),
                error: Box::new(e.clone()),
            }
        });
    }
    let plots = crate::plot::plot_mission(&csv_path, out)?;
    for p in plots {
        crate::outln!("plot: {}", p.display());
    }
    Ok(outcome)
}

/// Reads columns of a CSV written by the master.
pub fn read_columns(path: &Path, names: &[&str]) -> Result<Vec<Vec<f64>>, TableError> {
    let table = Table::read(path)?;
    names
        .iter()
        .map(|n| table.column(n).map(<[f64]>::to_vec))
        .collect()
}
