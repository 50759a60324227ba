//! The subcommands of `aem`, one module each: its `Args` (the clap options) and its `run`,
//! which returns the process's exit code or an error printed as "error: ...".

pub mod cosim;
pub mod mission;
pub mod montecarlo;
pub mod simulate;
pub mod sweep;
pub mod verify;

use std::path::PathBuf;

/// The exit code of a run that ended without an impact (`escaped`, `time_limit`) in
/// simulate, mission and cosim, unless `--allow-incomplete`; an error exits with 1.
pub const EXIT_INCOMPLETE: u8 = 3;

/// Any error of a command, printed as "error: ..." before the process fails.
pub type Error = Box<dyn std::error::Error>;

/// `NAME=VALUE` items of a repeated flag, trimmed.
pub fn split_pairs(items: &[String], flag: &str) -> Result<Vec<(String, String)>, String> {
    items
        .iter()
        .map(|s| {
            s.split_once('=')
                .map(|(a, b)| (a.trim().to_string(), b.trim().to_string()))
                .ok_or_else(|| format!("{flag} {s}: expected NAME=VALUE"))
        })
        .collect()
}

/// `--jobs`, else every core.
pub fn default_jobs(jobs: Option<usize>) -> usize {
    jobs.unwrap_or_else(|| {
        std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1)
    })
}

/// The system file given, or the default one, `examples/<default>`.
pub fn system_or(system: &Option<PathBuf>, default: &str) -> Result<PathBuf, Error> {
    match system {
        Some(s) => Ok(s.clone()),
        None => Ok(aem::locate::example(default)?),
    }
}
