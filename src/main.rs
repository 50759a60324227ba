//! The `aem` command-line tool.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use aem::{output, scenario};
use clap::{Parser, Subcommand};

/// Any error of a command, printed as "error: ..." before the process fails.
type Error = Box<dyn std::error::Error>;

#[derive(Parser)]
#[command(name = "aem", version, about = "Atmospheric Entry Model for ChipSats")]
struct Cli {
    #[command(subcommand)]
    command: Command,
    /// Folder of the FMUs (.fmu files) named by model identifier. Default: $AEM_FMU_DIR, else
    /// the distribution's share/aem/fmu next to the executable, else the source tree's
    /// target/fmu.
    #[arg(long, global = true, value_name = "DIR")]
    fmu_dir: Option<PathBuf>,
}

#[derive(Subcommand)]
enum Command {
    /// Run an entry scenario: write the trajectory CSV and print the metrics.
    Simulate {
        /// Scenario file (TOML), e.g. examples/chipsat_venus.toml.
        scenario: PathBuf,
        /// Output folder for trajectory.csv (and metrics.json).
        #[arg(long, default_value = "results")]
        out: PathBuf,
        /// Also write the metrics as JSON to this file.
        #[arg(long)]
        json: Option<PathBuf>,
    },
    /// Run the default coupled Venus mission (entry + thermal + power FMUs), building the FMUs
    /// first if needed: prints the headline numbers, writes summary.json, mission.csv and plots.
    Mission {
        /// Output folder.
        #[arg(long, default_value = "results")]
        out: PathBuf,
        /// System file (default: examples/venus_mission.toml).
        #[arg(long)]
        system: Option<PathBuf>,
        /// Do not show progress.
        #[arg(long)]
        quiet: bool,
    },
    /// Parametric sweep over FMU parameters (default: the paper's Table 8 thickness sweep):
    /// writes DIR/sweep.csv (one row per run) and a PNG of one metric.
    Sweep {
        /// System file (default: examples/entry_venus.toml).
        #[arg(long)]
        system: Option<PathBuf>,
        /// NAME=VALUES, e.g. thickness=25e-6,1e-4 or thickness=log:25e-6:2.5e-3:7 or
        /// angle_of_attack=lin:0.5:1.5708:5; repeat for a grid.
        #[arg(long = "param")]
        params: Vec<String>,
        /// Metric to plot against the first parameter.
        #[arg(long, default_value = "useful_time_s")]
        metric: String,
        #[arg(long, default_value = "results/sweep")]
        out: PathBuf,
        /// Worker threads (default: every core).
        #[arg(long)]
        jobs: Option<usize>,
    },
    /// Swarm Monte Carlo: N members with parameters and inputs drawn from distributions
    /// (reproducible from the seed); writes members.csv, stats.csv, stats.json, a histogram.
    Montecarlo {
        /// System file (default: examples/venus_mission.toml).
        #[arg(long)]
        system: Option<PathBuf>,
        #[arg(long, default_value_t = 100)]
        members: usize,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// NAME=uniform:LOW:HIGH | normal:MEAN:STD | lognormal:MU:SIGMA; repeat. Default:
        /// density_scale=lognormal:0:0.1 and v0=normal:7237:20.
        #[arg(long = "dist")]
        dists: Vec<String>,
        /// Metric shown in the histogram.
        #[arg(long, default_value = "useful_time_s")]
        metric: String,
        /// Electronics limit for the thermal fraction [K].
        #[arg(long, default_value_t = 398.15)]
        temperature_limit: f64,
        #[arg(long, default_value = "results/montecarlo")]
        out: PathBuf,
        #[arg(long)]
        jobs: Option<usize>,
    },
    /// Verify FMUs against the benchmark trajectories (exit code 0 only if every check passes).
    Verify {
        /// An .fmu file or a folder of FMUs (default: the FMU folder, see --fmu-dir).
        target: Option<PathBuf>,
        /// Also write JUnit XML (one testcase per case and variable).
        #[arg(long)]
        junit: Option<PathBuf>,
        /// Benchmark folder (default: the distribution's share/aem/benchmarks, or
        /// tests/benchmarks of the source tree).
        #[arg(long)]
        benchmarks: Option<PathBuf>,
        /// Regenerate the references of the applicable cases (high-accuracy mode) instead;
        /// a case with a `reference_script` (an exact solution) keeps its reference.
        #[arg(long)]
        generate: bool,
    },
    /// Co-simulate any system file of FMI 2.0 CS FMUs: writes DIR/results.csv (every variable)
    /// and DIR/summary.json (the system's metrics).
    Cosim {
        /// System file (TOML, or JSON with a .json extension).
        system: PathBuf,
        /// Output folder.
        #[arg(long, default_value = "results")]
        out: PathBuf,
    },
}

fn split_pairs(items: &[String], flag: &str) -> Result<Vec<(String, String)>, String> {
    items
        .iter()
        .map(|s| {
            s.split_once('=')
                .map(|(a, b)| (a.trim().to_string(), b.trim().to_string()))
                .ok_or_else(|| format!("{flag} {s}: expected NAME=VALUE"))
        })
        .collect()
}

fn default_jobs(jobs: Option<usize>) -> usize {
    jobs.unwrap_or_else(|| {
        std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1)
    })
}

fn sweep(
    system: &Option<PathBuf>,
    params: &[String],
    metric: &str,
    out: &Path,
    jobs: Option<usize>,
) -> Result<(), Error> {
    let default = params.is_empty();
    let args = aem::campaign::SweepArgs {
        system: system_or(system, "entry_venus.toml")?,
        params: split_pairs(params, "--param")?,
        metric: metric.to_string(),
        out: out.to_path_buf(),
        jobs: default_jobs(jobs),
        progress: true,
    };
    let records = aem::campaign::sweep(&args)?;
    if default && metric == "useful_time_s" {
        aem::outln!("Table 8: useful time at 47-51 km against thickness");
        aem::outln!(
            "{:>14} {:>12} {:>12} {:>9}",
            "thickness [mm]",
            "AEM [h]",
            "paper [h]",
            "diff"
        );
        for (r, (t, paper)) in records.iter().zip(aem::campaign::TABLE8.iter()) {
            let h = r.metrics["useful_time_s"].map(|s| s / 3600.0);
            match h {
                Some(h) => aem::outln!(
                    "{:>14.3} {:>12.4} {:>12.2} {:>+8.1}%",
                    t * 1e3,
                    h,
                    paper,
                    (h / paper - 1.0) * 100.0
                ),
                None => aem::outln!("{:>14.3} {:>12} {:>12.2}", t * 1e3, "failed", paper),
            }
        }
    } else {
        aem::outln!("{} runs", records.len());
    }
    aem::outln!("sweep: {}", out.join("sweep.csv").display());
    Ok(())
}

#[allow(clippy::too_many_arguments)]
fn montecarlo(
    system: &Option<PathBuf>,
    members: usize,
    seed: u64,
    dists: &[String],
    metric: &str,
    temperature_limit: f64,
    out: &Path,
    jobs: Option<usize>,
) -> Result<(), Error> {
    let dists = if dists.is_empty() {
        vec![
            ("density_scale".to_string(), "lognormal:0:0.1".to_string()),
            ("v0".to_string(), "normal:7237:20".to_string()),
        ]
    } else {
        split_pairs(dists, "--dist")?
    };
    let args = aem::campaign::MonteCarloArgs {
        system: system_or(system, "venus_mission.toml")?,
        members,
        seed,
        dists,
        metric: metric.to_string(),
        temperature_limit_K: temperature_limit,
        out: out.to_path_buf(),
        jobs: default_jobs(jobs),
        progress: true,
    };
    let st = aem::campaign::montecarlo(&args)?;
    aem::outln!(
        "{} members, seed {}, {} failed",
        st.members,
        st.seed,
        st.failed_runs
    );
    aem::outln!(
        "{:<30} {:>12} {:>12} {:>12} {:>12} {:>12}",
        "metric",
        "mean",
        "std",
        "p5",
        "p50",
        "p95"
    );
    for (m, s) in &st.metrics {
        if let Some(s) = s {
            aem::outln!(
                "{m:<30} {:>12.5e} {:>12.5e} {:>12.5e} {:>12.5e} {:>12.5e}",
                s.mean,
                s.std,
                s.p5,
                s.p50,
                s.p95
            );
        }
    }
    if let Some(f) = st.fraction_under_thermal_limits {
        aem::outln!("fraction under the thermal limits: {f:.3}");
    }
    if let Some(f) = st.fraction_with_power_at_47km {
        aem::outln!("fraction with power left at 47 km: {f:.3}");
    }
    aem::outln!("statistics: {}", out.join("stats.json").display());
    Ok(())
}

fn verify(
    target: &Option<PathBuf>,
    junit: &Option<PathBuf>,
    benchmarks: &Option<PathBuf>,
    generate: bool,
) -> Result<bool, Error> {
    use aem::verify;
    // Relative to the working directory, not to each case's system file.
    let (target, why) = match target {
        Some(t) => (t.clone(), "given on the command line".to_string()),
        None => {
            let d = aem::locate::fmu_dir()?;
            let o = d.origin;
            (
                d.path.clone(),
                format!("the FMU folder {}: {}", o.describe(), o.fix()),
            )
        }
    };
    let target = std::path::absolute(&target).map_err(|e| format!("verify: the FMU path: {e}"))?;
    let (fmu_dir, available) =
        verify::available_fmus(&target).map_err(|e| format!("{e} ({why})"))?;
    if available.is_empty() {
        return Err(format!("{}: no .fmu files ({why})", target.display()).into());
    }
    let bench = match benchmarks {
        Some(b) => b.clone(),
        None => aem::locate::benchmarks()?,
    };
    let cases = verify::load_cases(&bench)?;
    if generate {
        // As typed, but for the executable's own path.
        let command = std::iter::once("aem".to_string())
            .chain(std::env::args().skip(1))
            .collect::<Vec<_>>()
            .join(" ");
        for case in &cases {
            if let Some(script) = &case.options.reference_script {
                aem::outln!(
                    "kept {} (the exact solution: python3 {})",
                    case.dir.join("reference.csv").display(),
                    case.dir.join(script).display()
                );
            } else if verify::case_fmus(case)?
                .iter()
                .all(|id| available.contains(id))
            {
                verify::generate(case, &fmu_dir, &command)?;
                aem::outln!("generated {}", case.dir.join("reference.csv").display());
            }
        }
        return Ok(true);
    }
    let checks = verify::verify(&cases, &fmu_dir, &available)?;
    if checks.is_empty() {
        return Err(format!(
            "no benchmark case in {} applies to {}",
            bench.display(),
            available.join(", ")
        )
        .into());
    }
    aem::outln!("{}", verify::report(&checks).trim_end());
    if let Some(j) = junit {
        std::fs::write(j, verify::junit(&checks)).map_err(|e| format!("{}: {e}", j.display()))?;
        aem::outln!("JUnit: {}", j.display());
    }
    Ok(checks.iter().all(|c| c.passed))
}

/// The system file given, or the default one, `examples/<default>`.
fn system_or(system: &Option<PathBuf>, default: &str) -> Result<PathBuf, Error> {
    match system {
        Some(s) => Ok(s.clone()),
        None => Ok(aem::locate::example(default)?),
    }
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

fn main() -> ExitCode {
    let cli = Cli::parse();
    if let Some(d) = &cli.fmu_dir {
        aem::locate::set_fmu_dir_flag(d.clone());
    }
    let result = match &cli.command {
        Command::Simulate {
            scenario,
            out,
            json,
        } => simulate(scenario, out, json.as_ref()),
        Command::Mission { out, system, quiet } => system_or(system, "venus_mission.toml")
            .and_then(|system| Ok(aem::mission::run(&system, out, !quiet).map(|_| ())?)),
        Command::Cosim { system, out } => cosim(system, out),
        Command::Verify {
            target,
            junit,
            benchmarks,
            generate,
        } => match verify(target, junit, benchmarks, *generate) {
            Ok(true) => Ok(()),
            Ok(false) => return ExitCode::FAILURE,
            Err(e) => Err(e),
        },
        Command::Sweep {
            system,
            params,
            metric,
            out,
            jobs,
        } => sweep(system, params, metric, out, *jobs),
        Command::Montecarlo {
            system,
            members,
            seed,
            dists,
            metric,
            temperature_limit,
            out,
            jobs,
        } => montecarlo(
            system,
            *members,
            *seed,
            dists,
            metric,
            *temperature_limit,
            out,
            *jobs,
        ),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
