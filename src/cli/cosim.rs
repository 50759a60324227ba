//! `aem cosim`: any system file of FMI 2.0 CS FMUs.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use super::Error;

/// Co-simulate any system file of FMI 2.0 CS FMUs: writes DIR/results.csv (every variable)
/// and DIR/summary.json (the system's metrics).
#[derive(clap::Args)]
pub struct Args {
    /// System file (TOML, or JSON with a .json extension).
    system: PathBuf,
    /// Output folder.
    #[arg(long, default_value = "results")]
    out: PathBuf,
}

pub fn run(a: &Args) -> Result<ExitCode, Error> {
    cosim(&a.system, &a.out)?;
    Ok(ExitCode::SUCCESS)
}

fn cosim(system: &Path, out: &Path) -> Result<(), Error> {
    // The FMUs named by identifier, up front (a malformed file is reported by the run).
    if let Ok(sys) = aem::system::SystemFile::load(system) {
        aem::mission::ensure_fmus(&sys)?;
    }
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let csv_path = out.join("results.csv");
    let file = File::create(&csv_path).map_err(|e| format!("{}: {e}", csv_path.display()))?;
    let mut w = BufWriter::new(file);
    let outcome = aem::master::run_file(system, Some(&mut w), |_| {}).map_err(|e| e.to_string())?;
    w.flush()
        .map_err(|e| format!("{}: {e}", csv_path.display()))?;
    let summary = serde_json::json!({
        "metrics": outcome.metrics,
        "final_time_s": outcome.final_time,
        "communication_steps": outcome.steps,
        "terminated_by": outcome.terminated_by.as_ref().map(|(n, t)| serde_json::json!({"fmu": n, "time_s": t})),
        "error": outcome.error.as_ref().map(|e| e.to_string()),
    });
    let summary_path = out.join("summary.json");
    std::fs::write(
        &summary_path,
        serde_json::to_string_pretty(&summary).unwrap(),
    )
    .map_err(|e| format!("{}: {e}", summary_path.display()))?;
    for (k, v) in &outcome.metrics {
        aem::outln!("{k:<32}{}", v.map_or("n/a".to_string(), |x| x.to_string()));
    }
    aem::outln!(
        "results: {}\nsummary: {}",
        csv_path.display(),
        summary_path.display()
    );
    match outcome.error {
        Some(e) => Err(format!("stopped early (rows so far are kept):\n{e}").into()),
        None => Ok(()),
    }
}
