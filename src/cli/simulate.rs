//! `aem simulate`: one entry scenario.

use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use aem::{output, scenario};

use super::Error;

/// Run an entry scenario: write the trajectory CSV and print the metrics.
#[derive(clap::Args)]
pub struct Args {
    /// Scenario file (TOML), e.g. examples/chipsat_venus.toml.
    scenario: PathBuf,
    /// Output folder for trajectory.csv (and metrics.json).
    #[arg(long, default_value = "results")]
    out: PathBuf,
    /// Also write the metrics as JSON to this file.
    #[arg(long)]
    json: Option<PathBuf>,
}

pub fn run(a: &Args) -> Result<ExitCode, Error> {
    simulate(&a.scenario, &a.out, a.json.as_ref())?;
    Ok(ExitCode::SUCCESS)
}

fn simulate(path: &Path, out: &Path, json: Option<&PathBuf>) -> Result<(), Error> {
    let loaded = scenario::load(path)?;
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let csv_path = out.join("trajectory.csv");
    let file = File::create(&csv_path).map_err(|e| format!("{}: {e}", csv_path.display()))?;
    let mut w = aem::table::writer(BufWriter::new(file));
    w.write_record(output::TRAJECTORY_COLUMNS)
        .map_err(|e| format!("{}: {e}", csv_path.display()))?;
    let mut io_err = None;
    let solver = &loaded.scenario.solver;
    let result = aem_model::simulate(&loaded.config, solver.t_max_s, solver.output_step_s, |o| {
        if io_err.is_none() {
            if let Err(e) = output::write_row(&mut w, o) {
                io_err = Some(e);
            }
        }
    });
    // The rows written so far are kept even if the run failed.
    w.flush()
        .map_err(|e| format!("{}: {e}", csv_path.display()))?;
    if let Some(e) = io_err {
        return Err(format!("{}: {e}", csv_path.display()).into());
    }
    let (metrics, stats) = result.map_err(|e| format!("{}: {e}", path.display()))?;
    if !loaded.scenario.description.is_empty() {
        aem::outln!("{}", loaded.scenario.description);
    }
    aem::outln!("{}", output::format_metrics(&metrics).trim_end());
    aem::outln!(
        "integrator: {} steps, {} RHS evaluations, {} root-function evaluations",
        stats.steps,
        stats.rhs_evals,
        stats.root_evals
    );
    aem::outln!("trajectory: {}", csv_path.display());
    for p in aem::plot::plot_trajectory(&csv_path).map_err(|e| e.to_string())? {
        aem::outln!("plot: {}", p.display());
    }
    if let Some(j) = json {
        let text = serde_json::to_string_pretty(
            &serde_json::json!({ "metrics": metrics, "solver": stats }),
        )
        .map_err(|e| e.to_string())?;
        std::fs::write(j, text).map_err(|e| format!("{}: {e}", j.display()))?;
        aem::outln!("metrics: {}", j.display());
    }
    Ok(())
}
