//! `aem verify`: the FMUs against the benchmark trajectories.

use std::path::PathBuf;
use std::process::ExitCode;

use super::Error;

/// Verify FMUs against the benchmark trajectories (exit code 0 only if every check passes).
#[derive(clap::Args)]
pub struct Args {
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
}

pub fn run(a: &Args) -> Result<ExitCode, Error> {
    Ok(if verify(&a.target, &a.junit, &a.benchmarks, a.generate)? {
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
