//! `aem verify`: the FMUs against the benchmark trajectories.

use std::path::PathBuf;
use std::process::ExitCode;

use aem::progress::{Mode, Progress};

use super::Error;

/// Verify FMUs against the benchmark trajectories (exit code 0 only if every check passes).
#[derive(clap::Args)]
pub struct Args {
    /// An .fmu file or a folder of FMUs (default: the FMU folder, see --fmu-dir).
    target: Option<PathBuf>,
    /// Also write JUnit XML: a testsuite per case (its time, its table as system-out), a
    /// testcase per variable (a failure with the message); written also when a case or the
    /// whole run fails.
    #[arg(long)]
    junit: Option<PathBuf>,
    /// Benchmark folder, one sub-folder per case with its options.toml and reference.csv
    /// (default: the distribution's share/aem/benchmarks, or tests/benchmarks of the source
    /// tree).
    #[arg(long)]
    benchmarks: Option<PathBuf>,
    /// Regenerate the references of the applicable cases (high-accuracy mode) instead;
    /// a case with a `reference_script` (an exact solution) keeps its reference.
    #[arg(long)]
    generate: bool,
}

pub fn run(a: &Args) -> Result<ExitCode, Error> {
    let result = verify(&a.target, &a.junit, &a.benchmarks, a.generate);
    // The JUnit file is always written: a run that stopped before its cases leaves one with
    // the error.
    if let (Err(e), Some(j), false) = (&result, &a.junit, a.generate) {
        if std::fs::write(j, aem::verify::junit_error(&e.to_string())).is_ok() {
            aem::outln!("JUnit: {}", j.display());
        }
    }
    Ok(if result? {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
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
        return generate_references(&cases, &fmu_dir, &available);
    }
    let applicable = verify::applicable(&cases, &available).len();
    if applicable == 0 {
        return Err(format!(
            "no benchmark case in {} applies to {}",
            bench.display(),
            available.join(", ")
        )
        .into());
    }
    let progress = Progress::new("verify", applicable as u64, "cases", Mode::detect(true));
    let reports = verify::verify(&cases, &fmu_dir, &available, |_| progress.inc(1));
    progress.finish();
    aem::outln!("{}", verify::report(&reports).trim_end());
    if let Some(j) = junit {
        std::fs::write(j, verify::junit(&reports)).map_err(|e| format!("{}: {e}", j.display()))?;
        aem::outln!("JUnit: {}", j.display());
    }
    Ok(reports.iter().all(verify::CaseReport::passed))
}

/// `--generate`: new references for the cases that apply and have no exact solution.
fn generate_references(
    cases: &[Result<aem::verify::Case, aem::verify::BrokenCase>],
    fmu_dir: &std::path::Path,
    available: &[String],
) -> Result<bool, Error> {
    use aem::verify;
    // As typed, but for the executable's own path.
    let command = std::iter::once("aem".to_string())
        .chain(std::env::args().skip(1))
        .collect::<Vec<_>>()
        .join(" ");
    let applicable = verify::applicable(cases, available);
    let progress = Progress::new(
        "verify --generate",
        applicable.len() as u64,
        "cases",
        Mode::detect(true),
    );
    for case in applicable {
        let case = case.as_ref().map_err(|b| b.error.clone())?;
        if let Some(script) = &case.options.reference_script {
            aem::outln!(
                "kept {} (the exact solution: python3 {})",
                case.dir.join("reference.csv").display(),
                case.dir.join(script).display()
            );
        } else {
            verify::generate(case, fmu_dir, &command)?;
            aem::outln!("generated {}", case.dir.join("reference.csv").display());
            aem::outln!("generated {}", case.dir.join("reference.md").display());
        }
        progress.inc(1);
    }
    progress.finish();
    Ok(true)
}
