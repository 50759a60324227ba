//! # aem: the AEM command-line tool and co-simulation master
//!
//! `aem simulate <scenario.toml>` runs the entry model of [`aem_model`] on a scenario file
//! ([`scenario`]), writes the trajectory CSV and prints (and optionally writes) the metrics.

pub mod campaign;
pub mod coupling;
pub mod labels;
pub mod locate;
pub mod master;
pub mod mission;
pub mod output;
pub mod plot;
pub mod progress;
pub mod scenario;
pub mod system;
pub mod table;
pub mod verify;

/// `println!` for command output that ends the process with status 141 (as if killed by
/// SIGPIPE, so a pipeline never mistakes it for success) when stdout is closed, e.g.
/// `aem verify | head`, instead of panicking on the broken pipe.
#[macro_export]
macro_rules! outln {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        if writeln!(std::io::stdout(), $($t)*).is_err() {
            std::process::exit(141);
        }
    }};
}
