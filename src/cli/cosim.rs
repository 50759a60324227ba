//! `aem cosim`: any system file of FMI 2.0 CS FMUs.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use aem::master::{plain, Outcome, RunOutcome};

use super::{Error, EXIT_INCOMPLETE};

/// Co-simulate any system file of FMI 2.0 CS FMUs: writes DIR/results.csv (every variable)
/// and DIR/summary.json (the outcome and the system's metrics). Exits with 3 when the run
/// ends without an impact (outcome `escaped` or `time_limit`; 0 with --allow-incomplete) and
/// with 1 on an error.
#[derive(clap::Args)]
pub struct Args {
    /// System file (TOML, or JSON with a .json extension).
    system: PathBuf,
    /// Output folder.
    #[arg(long, default_value = "results")]
    out: PathBuf,
    /// Exit 0 also when the run ends without an impact (outcome `escaped` or `time_limit`);
    /// an error still fails.
    #[arg(long)]
    allow_incomplete: bool,
}

pub fn run(a: &Args) -> Result<ExitCode, Error> {
    let outcome = cosim(&a.system, &a.out)?;
    Ok(exit_for(&outcome, a.allow_incomplete, &a.system))
}

/// The exit code of a run that produced `outcome`: success for an impact (and, with
/// `--allow-incomplete`, for `escaped` and `time_limit`), with the reason on stderr otherwise,
/// after the system file's path.
pub fn exit_for(outcome: &RunOutcome, allow_incomplete: bool, system: &Path) -> ExitCode {
    let Some(why) = outcome.reason() else {
        return ExitCode::SUCCESS;
    };
    let file = system.display();
    match outcome.outcome {
        Outcome::Escaped | Outcome::TimeLimit if allow_incomplete => {
            eprintln!("warning: {file}: {why} (--allow-incomplete: exit 0)");
            ExitCode::SUCCESS
        }
        Outcome::Escaped | Outcome::TimeLimit => {
            eprintln!("error: {file}: {why}");
            ExitCode::from(EXIT_INCOMPLETE)
        }
        _ => {
            eprintln!("error: {file}: {why}");
            ExitCode::FAILURE
        }
    }
}

/// Runs the system file and writes everything; an error begins with the system file's path.
fn cosim(system: &Path, out: &Path) -> Result<RunOutcome, Error> {
    let in_file = |e: &dyn std::fmt::Display| format!("{}: {e}", system.display());
    // The FMUs named by identifier, up front (a malformed file is reported by the check).
    if let Ok(sys) = aem::system::SystemFile::load(system) {
        aem::mission::ensure_fmus(&sys).map_err(|e| in_file(&e))?;
    }
    let prepared = aem::master::prepare_file(system)?;
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let csv_path = out.join("results.csv");
    let file = File::create(&csv_path).map_err(|e| format!("{}: {e}", csv_path.display()))?;
    let mut w = BufWriter::new(file);
    let outcome = prepared.run(Some(&mut w), |_| {});
    w.flush()
        .map_err(|e| format!("{}: {e}", csv_path.display()))?;
    let summary = serde_json::json!({
        "outcome": outcome.outcome,
        "metrics": outcome.metrics,
        "final_time_s": outcome.final_time,
        "communication_steps": outcome.steps,
        "terminated_by": outcome.terminated_by,
        "error": outcome.error.as_ref().map(|e| e.to_string()),
        "mode": prepared.system.experiment.mode,
        "simulation_wall_time_s": outcome.simulation_wall_time_s,
        "integrator_steps": outcome.integrator_steps,
        "rhs_evaluations": outcome.rhs_evaluations,
        "event_indicator_evaluations": outcome.event_indicator_evaluations,
        "events": outcome.event_times.len(),
    });
    let summary_path = out.join("summary.json");
    std::fs::write(
        &summary_path,
        serde_json::to_string_pretty(&summary).expect("JSON of numbers and strings"),
    )
    .map_err(|e| format!("{}: {e}", summary_path.display()))?;
    let units = prepared.metric_units();
    let width = units
        .iter()
        .map(|(k, _)| k.chars().count())
        .chain(["outcome".len()])
        .max()
        .unwrap_or(0)
        + 2;
    aem::outln!("{:<width$}{}", "outcome", outcome.outcome);
    for (k, unit) in &units {
        let v = outcome.metrics.get(k).copied().flatten();
        let text = match (v, unit) {
            (None, _) => "n/a".to_string(),
            (Some(x), Some(u)) => format!("{} {u}", plain(x, 6)),
            (Some(x), None) => plain(x, 6),
        };
        aem::outln!("{k:<width$}{text}");
    }
    aem::outln!(
        "results: {}\nsummary: {}",
        csv_path.display(),
        summary_path.display()
    );
    match &outcome.error {
        Some(e) => Err(in_file(&format_args!(
            "stopped at t = {} s (rows so far are kept in {}):\n{e}",
            plain(outcome.final_time, 9),
            csv_path.display()
        ))
        .into()),
        None => Ok(outcome),
    }
}
