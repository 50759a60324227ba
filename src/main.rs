//! The `aem` command-line tool. Each subcommand lives in its own module of [`cli`].

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod cli;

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
    Simulate(cli::simulate::Args),
    Mission(cli::mission::Args),
    Sweep(cli::sweep::Args),
    Montecarlo(cli::montecarlo::Args),
    Verify(cli::verify::Args),
    Cosim(cli::cosim::Args),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    if let Some(d) = &cli.fmu_dir {
        aem::locate::set_fmu_dir_flag(d.clone());
    }
    let result = match &cli.command {
        Command::Simulate(a) => cli::simulate::run(a),
        Command::Mission(a) => cli::mission::run(a),
        Command::Sweep(a) => cli::sweep::run(a),
        Command::Montecarlo(a) => cli::montecarlo::run(a),
        Command::Verify(a) => cli::verify::run(a),
        Command::Cosim(a) => cli::cosim::run(a),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
