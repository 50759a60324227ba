//! `aem montecarlo`: swarm Monte Carlo.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use super::{default_jobs, split_pairs, system_or, Error};

/// Swarm Monte Carlo: N members with parameters and inputs drawn from distributions
/// (reproducible from the seed); writes members.csv, stats.csv, stats.json, a histogram.
#[derive(clap::Args)]
pub struct Args {
    /// System file (default: examples/venus_mission.toml).
    #[arg(long)]
    system: Option<PathBuf>,
    #[arg(long, default_value_t = 100)]
    members: usize,
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// NAME=uniform:LOW:HIGH | normal:MEAN:STD | lognormal:MU:SIGMA; repeat. Default:
    /// density_scale=lognormal:0:0.1 and v0=normal:7237:20.
    #[arg(long = "dist")]
    dists: Vec<String>,
    /// Metric shown in the histogram.
    #[arg(long, default_value = "useful_time_s")]
    metric: String,
    /// Electronics limit for the thermal fraction [K].
    #[arg(long, default_value_t = 398.15)]
    temperature_limit: f64,
    #[arg(long, default_value = "results/montecarlo")]
    out: PathBuf,
    #[arg(long)]
    jobs: Option<usize>,
}

pub fn run(a: &Args) -> Result<ExitCode, Error> {
    montecarlo(
        &a.system,
        a.members,
        a.seed,
        &a.dists,
        &a.metric,
        a.temperature_limit,
        &a.out,
        a.jobs,
    )?;
    Ok(ExitCode::SUCCESS)
}

#[allow(clippy::too_many_arguments)]
fn montecarlo(
    system: &Option<PathBuf>,
    members: usize,
    seed: u64,
    dists: &[String],
    metric: &str,
    temperature_limit: f64,
    out: &Path,
    jobs: Option<usize>,
) -> Result<(), Error> {
    let dists = if dists.is_empty() {
        vec![
            ("density_scale".to_string(), "lognormal:0:0.1".to_string()),
            ("v0".to_string(), "normal:7237:20".to_string()),
        ]
    } else {
        split_pairs(dists, "--dist")?
    };
    let args = aem::campaign::MonteCarloArgs {
        system: system_or(system, "venus_mission.toml")?,
        members,
        seed,
        dists,
        metric: metric.to_string(),
        temperature_limit_K: temperature_limit,
        out: out.to_path_buf(),
        jobs: default_jobs(jobs),
        progress: true,
    };
    let st = aem::campaign::montecarlo(&args)?;
    aem::outln!(
        "{} members, seed {}, {} failed",
        st.members,
        st.seed,
        st.failed_runs
    );
    aem::outln!(
        "{:<30} {:>12} {:>12} {:>12} {:>12} {:>12}",
        "metric",
        "mean",
        "std",
        "p5",
        "p50",
        "p95"
    );
    for (m, s) in &st.metrics {
        if let Some(s) = s {
            aem::outln!(
                "{m:<30} {:>12.5e} {:>12.5e} {:>12.5e} {:>12.5e} {:>12.5e}",
                s.mean,
                s.std,
                s.p5,
                s.p50,
                s.p95
            );
        }
    }
    if let Some(f) = st.fraction_under_thermal_limits {
        aem::outln!("fraction under the thermal limits: {f:.3}");
    }
    if let Some(f) = st.fraction_with_power_at_47km {
        aem::outln!("fraction with power left at 47 km: {f:.3}");
    }
    aem::outln!("statistics: {}", out.join("stats.json").display());
    Ok(())
}
