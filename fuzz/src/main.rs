//! `aem-fuzz`: fuzz a packaged FMU through its C ABI. See the crate documentation and the
//! README's reliability section.

use aem_fuzz::{child_main, fmu, fuzz, resolve_fmu, Options};
use clap::Parser;
use std::path::PathBuf;

#[derive(Parser, Debug)]
#[command(
    name = "aem-fuzz",
    about = "Fuzz a packaged FMI 2.0 Co-Simulation FMU through its C ABI"
)]
struct Args {
    /// The FMU: a path, or a model identifier (target/fmu/NAME.fmu).
    #[arg(long)]
    fmu: String,
    /// Fuzz for this many seconds.
    #[arg(long)]
    seconds: Option<f64>,
    /// Fuzz this many cases (with --seconds: whichever ends first).
    #[arg(long)]
    cases: Option<u64>,
    /// The first case's seed; case i has seed SEED+i.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// NAME=VALUE: set this parameter after every instantiate and reset, never fuzz it.
    #[arg(long = "set")]
    pins: Vec<String>,
    /// At most this many calls per case.
    #[arg(long, default_value_t = 200)]
    max_calls: u64,
    /// Where findings are written (MODEL-SEED.txt).
    #[arg(long, default_value = "target/fuzz")]
    out: PathBuf,
    /// Replay one case and print its whole call trace.
    #[arg(long)]
    replay: Option<u64>,
    /// Instantiate/serialize/free this many times in this process (for valgrind).
    #[arg(long)]
    leak_cycle: Option<u64>,
    /// With --leak-cycle: leave the FMU states to fmi2FreeInstance.
    #[arg(long)]
    keep_states: bool,
    /// Internal: run one case (the child process of a fuzz run).
    #[arg(long, hide = true)]
    case: Option<u64>,
    /// Internal: the directory the parent unzipped the FMU into.
    #[arg(long, hide = true)]
    unpacked: Option<PathBuf>,
}

fn main() {
    let args = Args::parse();
    if let (Some(seed), Some(dir)) = (args.case, &args.unpacked) {
        std::process::exit(child_main(dir, seed, &args.pins, args.max_calls));
    }
    let fmu_path = resolve_fmu(&args.fmu);
    if let Some(n) = args.leak_cycle {
        if let Err(e) = aem_fuzz::leak_cycle(&fmu_path, n, args.keep_states) {
            eprintln!("aem-fuzz: {e}");
            std::process::exit(2);
        }
        return;
    }
    let exe = std::env::current_exe().unwrap_or_else(|_| PathBuf::from("aem-fuzz"));
    let replay = args.replay.is_some();
    let opts = Options {
        exe,
        fmu: fmu_path,
        seed: args.replay.unwrap_or(args.seed),
        cases: if replay { Some(1) } else { args.cases },
        seconds: if replay { None } else { args.seconds },
        pins: args.pins,
        max_calls: args.max_calls,
        out: (!replay).then_some(args.out),
        verbose: !replay,
    };
    if replay {
        let unpacked = match fmu::Unpacked::extract(&opts.fmu)
            .and_then(|u| u.model_description().map(|md| (u, md)))
        {
            Ok(x) => x,
            Err(e) => {
                eprintln!("aem-fuzz: {e}");
                std::process::exit(2);
            }
        };
        match aem_fuzz::run_one(
            &opts,
            &unpacked.0.dir,
            &unpacked.1.model_identifier,
            opts.seed,
        ) {
            Ok(r) => {
                for line in &r.trace {
                    println!("{line}");
                }
                match r.finding {
                    Some(f) => {
                        print!("{f}");
                        std::process::exit(1);
                    }
                    None => println!("seed {}: {} calls, no finding", opts.seed, r.calls),
                }
            }
            Err(e) => {
                eprintln!("aem-fuzz: {e}");
                std::process::exit(2);
            }
        }
        return;
    }
    match fuzz(&opts) {
        Ok(s) => {
            println!(
                "{}: {} cases, {} calls in {:.1} s ({:.0} calls/s), {} findings; slowest call {:.3} s (seed {}: {})",
                s.model,
                s.cases,
                s.calls,
                s.seconds,
                s.calls_per_second(),
                s.findings.len(),
                s.slowest.0,
                s.slowest.1,
                s.slowest.2
            );
            if !s.findings.is_empty() {
                std::process::exit(1);
            }
        }
        Err(e) => {
            eprintln!("aem-fuzz: {e}");
            std::process::exit(2);
        }
    }
}
