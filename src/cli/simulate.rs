//! `aem simulate`: one entry scenario.

use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use aem::{output, scenario};
use aem_model::{Metrics, Outcome};

use super::{Error, EXIT_INCOMPLETE};

/// Run an entry scenario: write the trajectory CSV and metrics.json and print the metrics.
///
/// Built-in planets (`[planet] name`): "venus" (R0 = 6051.8 km, g0 = 8.87 m/s2, default
/// atmosphere vira_day) and "earth" (R0 = 6371 km, g0 = 9.80665 m/s2, default ussa1976); any
/// other name is a custom planet that needs radius_m, g0_m_s2 and atmosphere.
///
/// Built-in atmospheres (`[planet] atmosphere`): "vira_day" (Venus, VIRA with the day-side
/// upper atmosphere, 0-150 km), "vira_night" (Venus, night side, 0-150 km), "ussa1976" (Earth,
/// U.S. Standard Atmosphere 1976, 0-1000 km), or the path of a CSV table.
///
/// The outcome of the run is printed first: impact, escaped (and why) or time_limit. Unless it
/// is impact, the command exits with code 3 after writing every file (0 with
/// --allow-incomplete); an error (bad scenario, solver failure) exits with 1.
#[derive(clap::Args)]
pub struct Args {
    /// Scenario file (TOML), e.g. examples/chipsat_venus.toml. A system file (with [fmus])
    /// belongs to `aem cosim` or `aem mission --system`.
    scenario: PathBuf,
    /// Output folder for trajectory.csv and metrics.json.
    #[arg(long, default_value = "results")]
    out: PathBuf,
    /// Also write the metrics as JSON to this file.
    #[arg(long)]
    json: Option<PathBuf>,
    /// Exit 0 even if the run ended without reaching the ground (escaped, time limit).
    #[arg(long)]
    allow_incomplete: bool,
}

pub fn run(a: &Args) -> Result<ExitCode, Error> {
    let outcome = simulate(&a.scenario, &a.out, a.json.as_ref())?;
    if outcome == Outcome::Impact {
        return Ok(ExitCode::SUCCESS);
    }
    if a.allow_incomplete {
        eprintln!("note: outcome {outcome}: accepted (--allow-incomplete)");
        return Ok(ExitCode::SUCCESS);
    }
    eprintln!(
        "aem simulate: the run did not reach the ground (outcome {outcome}); --allow-incomplete to exit 0"
    );
    Ok(ExitCode::from(EXIT_INCOMPLETE))
}

/// The metrics JSON: the outcome ("impact", "escaped", "time_limit" or "error"), the metrics
/// and the solver statistics, or the error.
fn metrics_json<S: serde::Serialize>(result: &Result<(Metrics, S), String>) -> serde_json::Value {
    match result {
        Ok((metrics, stats)) => serde_json::json!({
            "outcome": metrics.outcome,
            "metrics": metrics,
            "solver": stats,
        }),
        Err(e) => serde_json::json!({ "outcome": "error", "error": e }),
    }
}

fn write_json(files: &[&Path], value: &serde_json::Value) -> Result<(), Error> {
    let text = serde_json::to_string_pretty(value).map_err(|e| e.to_string())?;
    for f in files {
        std::fs::write(f, &text).map_err(|e| format!("{}: {e}", f.display()))?;
    }
    Ok(())
}

fn simulate(path: &Path, out: &Path, json: Option<&PathBuf>) -> Result<Outcome, Error> {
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
    let result = result.map_err(|e| format!("{}: {e}", path.display()));
    let metrics_path = out.join("metrics.json");
    let mut json_files = vec![metrics_path.as_path()];
    json_files.extend(json.map(PathBuf::as_path));
    write_json(&json_files, &metrics_json(&result))?;
    let (metrics, stats) = result?;
    for warning in &metrics.warnings {
        eprintln!("warning: {}: {warning}", path.display());
    }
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
    for j in json_files {
        aem::outln!("metrics: {}", j.display());
    }
    Ok(metrics.outcome.unwrap_or(Outcome::TimeLimit))
}
