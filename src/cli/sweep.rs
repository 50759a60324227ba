//! `aem sweep`: a parametric sweep over FMU parameters.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use super::{default_jobs, split_pairs, system_or, Error};

/// Parametric sweep over FMU parameters (default: the paper's Table 8 thickness sweep):
/// writes DIR/sweep.csv (one row per run) and a PNG of one metric.
#[derive(clap::Args)]
pub struct Args {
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
}

pub fn run(a: &Args) -> Result<ExitCode, Error> {
    sweep(&a.system, &a.params, &a.metric, &a.out, a.jobs)?;
    Ok(ExitCode::SUCCESS)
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
