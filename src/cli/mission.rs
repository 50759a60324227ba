//! `aem mission`: the default coupled Venus mission.

use std::path::PathBuf;
use std::process::ExitCode;

use super::{cosim::exit_for, system_or, Error};

/// Run the default coupled Venus mission (entry + thermal + power FMUs), building the FMUs
/// first if needed: prints the outcome and the headline numbers, writes summary.json,
/// mission.csv and plots, and prints their paths. Exits with 3 when the chip did not reach the
/// ground (outcome `escaped` or `time_limit`; 0 with --allow-incomplete) and with 1 on an
/// error.
#[derive(clap::Args)]
pub struct Args {
    /// Output folder.
    #[arg(long, default_value = "results")]
    out: PathBuf,
    /// System file (default: examples/venus_mission.toml).
    #[arg(long)]
    system: Option<PathBuf>,
    /// Do not show progress.
    #[arg(long)]
    quiet: bool,
    /// Exit 0 also when the run ends without an impact (outcome `escaped` or `time_limit`);
    /// an error still fails.
    #[arg(long)]
    allow_incomplete: bool,
}

pub fn run(a: &Args) -> Result<ExitCode, Error> {
    let system = system_or(&a.system, "venus_mission.toml")?;
    let outcome = aem::mission::run(&system, &a.out, !a.quiet)?;
    Ok(exit_for(&outcome, a.allow_incomplete, &system))
}
