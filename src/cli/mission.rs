//! `aem mission`: the default coupled Venus mission.

use std::path::PathBuf;
use std::process::ExitCode;

use super::{system_or, Error};

/// Run the default coupled Venus mission (entry + thermal + power FMUs), building the FMUs
/// first if needed: prints the headline numbers, writes summary.json, mission.csv and plots.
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
}

pub fn run(a: &Args) -> Result<ExitCode, Error> {
    let system = system_or(&a.system, "venus_mission.toml")?;
    aem::mission::run(&system, &a.out, !a.quiet)?;
    Ok(ExitCode::SUCCESS)
}
