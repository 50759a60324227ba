//! `aem montecarlo`: swarm Monte Carlo.

use std::path::PathBuf;
use std::process::ExitCode;

use aem::campaign::{metric_unit, table_number, CampaignStats, THERMAL_METRIC};

use super::{default_jobs, split_pairs, system_or, Error};

/// Swarm Monte Carlo: N members with parameters and inputs drawn from distributions
/// (reproducible from the seed); writes DIR/members.csv (one row per member, with an `error`
/// column), DIR/stats.csv, DIR/stats.json (statistics, fractions, the failed members) and a
/// histogram PNG of one metric.
#[derive(clap::Args)]
#[command(after_help = AFTER_HELP)]
pub struct Args {
    /// System file (default: examples/venus_mission.toml, the coupled entry, thermal and power
    /// mission), in either mode of the master: examples/venus_mission_me.toml runs every
    /// member in Model Exchange.
    #[arg(long, value_name = "FILE")]
    system: Option<PathBuf>,
    /// Number of members.
    #[arg(long, default_value_t = 100, value_name = "N")]
    members: usize,
    /// Seed of the random numbers: the same seed draws the same members (SplitMix64, the
    /// generator of examples/swarm_dask.py).
    #[arg(long, default_value_t = 1, value_name = "N")]
    seed: u64,
    /// A drawn parameter or input, NAME=DIST; repeat (drawn in the order given). NAME as for
    /// `aem sweep --param`; DIST is uniform:LOW:HIGH, normal:MEAN:STD, lognormal:MU:SIGMA
    /// (exp of a normal of mean MU and std SIGMA), uniform_int:LOW:HIGH, member (a seed of
    /// its own for each member, e.g. seed=member for the turbulence) or fixed:VALUE. Default:
    /// density_scale=lognormal:0:0.1 and v0=normal:7237:20.
    #[arg(long = "dist", value_name = "NAME=DIST")]
    dists: Vec<String>,
    /// Metric shown in the histogram (one of the system's metrics).
    #[arg(long, default_value = "useful_time_s", value_name = "NAME")]
    metric: String,
    /// Electronics limit of the thermal criterion, peak_entry_chip_temperature_K <= LIMIT [K].
    #[arg(long, default_value_t = 398.15, value_name = "K")]
    temperature_limit: f64,
    /// Output folder (created).
    #[arg(long, default_value = "results/montecarlo", value_name = "DIR")]
    out: PathBuf,
    /// Worker threads (default: every core).
    #[arg(long, value_name = "N")]
    jobs: Option<usize>,
    /// Exit with success even if some members failed (they are still listed).
    #[arg(long)]
    keep_going: bool,
}

const AFTER_HELP: &str = "\
Distributions (--dist NAME=...):
  uniform:LOW:HIGH      uniform in [LOW, HIGH), HIGH > LOW
  normal:MEAN:STD       normal, STD >= 0
  lognormal:MU:SIGMA    exp(normal(MU, SIGMA)), SIGMA >= 0; median exp(MU)
  uniform_int:LOW:HIGH  whole numbers uniform in [LOW, HIGH], both included
  member                a seed of its own for each member: a whole number in [0, 2^31 - 1]
                        drawn from the member's stream (reproducible from --seed)
  fixed:VALUE           VALUE for every member (draws nothing)
An Integer variable (ChipSatEntry's turbulence seed) takes uniform_int, member or a whole
fixed value. Each member draws its values, in the order given, from its own SplitMix64
stream (the campaign seed plus the member's index times 0x9E3779B97F4A7C15).
Wind Monte Carlo: --system examples/entry_venus_turbulence.toml --dist seed=member
[--dist entry.turbulence_sigma=fixed:0.5 --dist entry.turbulence_time=fixed:1000].
A member whose drawn value lies outside the variable's declared min/max fails without running.

The thermal fraction counts the members whose chip temperature peak in the entry pulse
(peak_entry_chip_temperature_K, the first hour) is at most --temperature-limit; the peak of the
whole descent is the Venus surface's. The power fraction counts the members not browned out
when they leave the 47 km band (brownout_at_47km).

A member that fails keeps its row in members.csv with its error; every failed member is listed
in stats.json and on stderr, and the command exits with an error after writing every file
unless --keep-going.

Metrics of the default system (examples/venus_mission.toml): time_to_ground_s, useful_time_s,
peak_acceleration_load, peak_heat_flux_W_m2, peak_chip_temperature_K, brownout_time_s,
brownout, bits_transmitted, heat_load_J_m2, peak_entry_chip_temperature_K,
first_over_limit_s, melted, brownout_at_47km, stored_energy_at_47km_J. An unknown --metric is
refused, listing the metrics of the system used.";

pub fn run(a: &Args) -> Result<ExitCode, Error> {
    let dists = if a.dists.is_empty() {
        vec![
            ("density_scale".to_string(), "lognormal:0:0.1".to_string()),
            ("v0".to_string(), "normal:7237:20".to_string()),
        ]
    } else {
        split_pairs(&a.dists, "--dist")?
    };
    let args = aem::campaign::MonteCarloArgs {
        system: system_or(&a.system, "venus_mission.toml")?,
        members: a.members,
        seed: a.seed,
        dists,
        metric: a.metric.clone(),
        temperature_limit_K: a.temperature_limit,
        out: a.out.clone(),
        jobs: default_jobs(a.jobs),
        progress: true,
    };
    let mc = aem::campaign::montecarlo(&args)?;
    print_stats(&mc.stats);
    aem::campaign::print_written(&mc.written);
    let st = &mc.stats;
    aem::campaign::print_failed("montecarlo", "member", &st.failed, st.members, a.keep_going);
    Ok(if st.failed.is_empty() || a.keep_going {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}

/// The statistics table (4 significant digits, plain notation, each metric's unit) and the
/// fractions with their criteria.
fn print_stats(st: &CampaignStats) {
    aem::outln!(
        "{} members, seed {}, {} failed ({})",
        st.members,
        st.seed,
        st.failed_runs,
        st.mode
    );
    let width = st.metrics.keys().map(String::len).max().unwrap_or(6).max(6);
    aem::outln!(
        "{:<width$} {:>5} {:>6} {:>11} {:>11} {:>11} {:>11} {:>11}",
        "metric",
        "unit",
        "count",
        "mean",
        "std",
        "p5",
        "p50",
        "p95"
    );
    for (m, s) in &st.metrics {
        let unit = metric_unit(m);
        match s {
            Some(s) => {
                let cells = [s.mean, s.std, s.p5, s.p50, s.p95].map(table_number);
                aem::outln!(
                    "{m:<width$} {unit:>5} {:>6} {:>11} {:>11} {:>11} {:>11} {:>11}",
                    s.count,
                    cells[0],
                    cells[1],
                    cells[2],
                    cells[3],
                    cells[4]
                );
            }
            None => aem::outln!(
                "{m:<width$} {unit:>5} {:>6}   (not defined in any member)",
                0
            ),
        }
    }
    let ran = st.members - st.failed_runs;
    let count = |f: f64| (f * ran as f64).round() as usize;
    match (&st.thermal_criterion, st.fraction_under_thermal_limits) {
        (Some(c), Some(f)) => aem::outln!(
            "under the thermal limit ({c}): {} of {ran} members, fraction {f:.3}",
            count(f)
        ),
        (Some(c), None) => aem::outln!("under the thermal limit ({c}): no member ran"),
        (None, _) => {
            aem::outln!("thermal fraction: not computed, the system has no {THERMAL_METRIC} metric")
        }
    }
    if let Some(f) = st.fraction_with_power_at_47km {
        aem::outln!(
            "power left at 47 km (brownout_at_47km = 0): {} of {ran} members, fraction {f:.3}",
            count(f)
        );
    }
}
