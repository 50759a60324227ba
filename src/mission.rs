//! `aem mission`: the product's main job. Runs the coupled Venus mission
//! (`examples/venus_mission.toml`: ChipSatEntry → ChipSatThermal → ChipSatPower) through the
//! co-simulation master, prints the headline numbers and writes `summary.json`, the CSV of
//! every variable and the PNG plots.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use serde_json::json;

use crate::master::{prepare, RunOutcome};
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
    #[error("the mission stopped early (results so far are kept in {}):\n{error}", out.display())]
    Stopped {
        out: PathBuf,
        error: crate::master::MasterError,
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

fn format_metric(name: &str, unit: &str, v: Option<f64>) -> String {
    match v {
        None => "n/a".into(),
        Some(x) => match unit {
            "h" => format!("{:.3} h ({x:.0} s)", x / 3600.0),
            "W/cm2" => format!("{:.4} W/cm2 ({x:.1} W/m2)", x / 1e4),
            "kbit" => format!("{:.3} kbit", x / 1e3),
            "s" if name == "brownout_time_s" => format!("{x:.3} s ({:.3} h)", x / 3600.0),
            _ => format!("{x:.4} {unit}"),
        },
    }
}

/// Runs a mission system file and writes everything into `out`.
pub fn run(system_path: &Path, out: &Path, progress: bool) -> Result<RunOutcome, MissionError> {
    let system = SystemFile::load(system_path)?;
    ensure_fmus(&system)?;
    std::fs::create_dir_all(out).map_err(|e| file_error(out, e))?;
    let prepared = prepare(system, system_path.parent().unwrap_or(Path::new(".")))?;
    let csv_path = out.join("mission.csv");
    let file = File::create(&csv_path).map_err(|e| file_error(&csv_path, e))?;
    let mut w = BufWriter::new(file);
    let started = std::time::Instant::now();
    let mut last_pct = 0;
    let outcome = prepared.run(Some(&mut w), |f| {
        let pct = (f * 100.0) as u32;
        if progress && pct >= last_pct + 5 {
            last_pct = pct;
            eprint!("\rmission: {pct:3}% of the simulated time span");
        }
    });
    if progress {
        eprintln!(
            "\rmission: done in {:.1} s                        ",
            started.elapsed().as_secs_f64()
        );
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
    for (k, v) in &metrics {
        summary.insert(k.clone(), json!(v));
    }
    summary.insert("system".into(), json!(crate::locate::shown(system_path)));
    summary.insert("final_time_s".into(), json!(outcome.final_time));
    summary.insert("communication_steps".into(), json!(outcome.steps));
    summary.insert(
        "terminated_by".into(),
        json!(outcome
            .terminated_by
            .as_ref()
            .map(|(n, t)| json!({"fmu": n, "time_s": t}))),
    );
    summary.insert(
        "error".into(),
        json!(outcome.error.as_ref().map(|e| e.to_string())),
    );
    let summary_path = out.join("summary.json");
    std::fs::write(
        &summary_path,
        serde_json::to_string_pretty(&summary).unwrap(),
    )
    .map_err(|e| file_error(&summary_path, e))?;

    crate::outln!("{}", prepared.system.description);
    for (name, label, unit) in HEADLINE {
        crate::outln!(
            "{label:<34}{}",
            format_metric(name, unit, metrics.get(*name).cloned().flatten())
        );
    }
    crate::outln!("summary: {}", summary_path.display());
    crate::outln!("every variable: {}", csv_path.display());
    if let Some(e) = &outcome.error {
        return Err(MissionError::Stopped {
            out: out.to_path_buf(),
            error: e.clone(),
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
