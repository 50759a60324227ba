//! `aem sweep`: a parametric sweep over FMU parameters.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use super::{default_jobs, split_pairs, system_or, Error};

/// Parametric sweep over FMU parameters (default: the paper's Table 8 thickness sweep):
/// writes DIR/sweep.csv (one row per run, with an `error` column), DIR/summary.json (the
/// failed runs) and a PNG of one metric against the first parameter.
#[derive(clap::Args)]
#[command(after_help = AFTER_HELP)]
pub struct Args {
    /// System file (default: examples/entry_venus.toml, the entry FMU alone), in either mode of
    /// the master (`mode = "model-exchange"` in its [experiment] runs every run in Model
    /// Exchange).
    #[arg(long, value_name = "FILE")]
    system: Option<PathBuf>,
    /// A swept parameter, NAME=VALUES; repeat for a grid (every combination, the last
    /// parameter fastest). NAME is an FMU parameter or input (`instance.variable` when several
    /// FMUs have it; `a+b` sets several to the same value). VALUES is `a,b,c`,
    /// `lin:START:STOP:COUNT` or `log:START:STOP:COUNT`, in the variable's unit (SI), e.g.
    /// thickness=log:25e-6:2.5e-3:7 or angle_of_attack=lin:0.8:1.5707963268:4. Default: the
    /// seven thicknesses of Table 8.
    #[arg(long = "param", value_name = "NAME=VALUES")]
    params: Vec<String>,
    /// Metric plotted against the first parameter (one of the system's metrics).
    #[arg(long, default_value = "useful_time_s", value_name = "NAME")]
    metric: String,
    /// Output folder (created).
    #[arg(long, default_value = "results/sweep", value_name = "DIR")]
    out: PathBuf,
    /// Worker threads (default: every core).
    #[arg(long, value_name = "N")]
    jobs: Option<usize>,
    /// Exit with success even if some runs failed (they are still listed).
    #[arg(long)]
    keep_going: bool,
}

const AFTER_HELP: &str = "\
Values are checked against the variables' declared min/max (the FMUs' model descriptions)
before anything runs; a lin:/log: end point within 1e-9 relative of a bound is set to the bound
(a line on stderr says so). The values between the ends of lin:/log: are rounded to 12
significant digits, as set on the FMU and written to sweep.csv.

A run that fails (an FMU error) keeps its row, with the error in the `error` column; every failed
run is listed in summary.json and on stderr, and the command exits with an error after writing
every file unless --keep-going.

Metrics of the default system (examples/entry_venus.toml): useful_time_s,
time_to_ground_s, peak_acceleration_load, peak_acceleration_altitude_m. An unknown --metric
is refused, listing the metrics of the system used.";

pub fn run(a: &Args) -> Result<ExitCode, Error> {
    sweep(
        &a.system,
        &a.params,
        &a.metric,
        &a.out,
        (a.jobs, a.keep_going),
    )
}

fn sweep(
    system: &Option<PathBuf>,
    params: &[String],
    metric: &str,
    out: &Path,
    (jobs, keep_going): (Option<usize>, bool),
) -> Result<ExitCode, Error> {
    let default = params.is_empty();
    let args = aem::campaign::SweepArgs {
        system: system_or(system, "entry_venus.toml")?,
        params: split_pairs(params, "--param")?,
        metric: metric.to_string(),
        out: out.to_path_buf(),
        jobs: default_jobs(jobs),
        progress: true,
    };
    let swept = aem::campaign::sweep(&args)?;
    let records = &swept.records;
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
        aem::outln!(
            "{} runs, {} failed ({})",
            records.len(),
            swept.failed.len(),
            swept.mode
        );
    }
    aem::campaign::print_written(&swept.written);
    aem::campaign::print_failed("sweep", "run", &swept.failed, records.len(), keep_going);
    Ok(if swept.failed.is_empty() || keep_going {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}
