//! `aem montecarlo`: swarm members with drawn parameters, and their statistics.

use std::collections::BTreeMap;

use super::random::{Distribution, SplitMix64};
use super::stats::{stats, Stats};
use super::{check_campaign, failed_runs, load_system, resolve_param, run_and_write, write_json};
use super::{CampaignError, FailedRun, ParamRef, RunRecord, Running};
use crate::system::Mode;

/// The metric of the thermal criterion: the chip's peak temperature in the entry pulse (the
/// first hour), not over the whole descent (whose peak is the Venus surface's 735 K).
pub const THERMAL_METRIC: &str = "peak_entry_chip_temperature_K";

/// Arguments of `aem montecarlo`.
pub struct MonteCarloArgs {
    pub system: std::path::PathBuf,
    pub members: usize,
    pub seed: u64,
    /// (name, distribution spec) pairs, drawn in this order.
    pub dists: Vec<(String, String)>,
    /// Metric shown in the histogram.
    pub metric: String,
    pub temperature_limit_K: f64,
    pub out: std::path::PathBuf,
    pub jobs: usize,
    pub progress: bool,
}

/// The members' parameter values for a seed (the shared, documented generator).
pub fn draw_members(dists: &[Distribution], members: usize, seed: u64) -> Vec<Vec<f64>> {
    (0..members)
        .map(|i| {
            let mut rng = SplitMix64::for_member(seed, i as u64);
            dists.iter().map(|d| d.draw(&mut rng)).collect()
        })
        .collect()
}

/// Statistics of a campaign, as written to stats.json.
#[derive(Debug, Clone, serde::Serialize)]
pub struct CampaignStats {
    pub members: usize,
    pub seed: u64,
    /// How the members ran: "co-simulation" or "model-exchange" (the system file's
    /// `experiment.mode`).
    pub mode: &'static str,
    pub failed_runs: usize,
    /// Every failed member: its index, parameter values and error.
    pub failed: Vec<FailedRun>,
    pub metrics: BTreeMap<String, Option<Stats>>,
    /// The criterion of `fraction_under_thermal_limits`,
    /// "peak_entry_chip_temperature_K <= 398.15 K" (null if the system has no such metric).
    pub thermal_criterion: Option<String>,
    /// Fraction of the members that ran whose [`THERMAL_METRIC`] is at most the limit (null if
    /// the system has no such metric).
    pub fraction_under_thermal_limits: Option<f64>,
    /// Fraction of the members not browned out when they left the band at 47 km (null if the
    /// system has no `brownout_at_47km` metric).
    pub fraction_with_power_at_47km: Option<f64>,
}

/// The statistics of the members' `records` (failed ones excluded) and the fractions.
pub fn campaign_stats(
    params: &[ParamRef],
    records: &[RunRecord],
    metric_names: &[String],
    (seed, mode): (u64, Mode),
    temperature_limit_K: f64,
) -> CampaignStats {
    let ok: Vec<&RunRecord> = records.iter().filter(|r| r.error.is_none()).collect();
    let mut metrics = BTreeMap::new();
    for m in metric_names {
        let vals: Vec<f64> = ok
            .iter()
            .filter_map(|r| r.metrics.get(m).copied().flatten())
            .collect();
        metrics.insert(m.clone(), stats(&vals));
    }
    let frac = |f: &dyn Fn(&RunRecord) -> Option<bool>| -> Option<f64> {
        let v: Vec<bool> = ok.iter().filter_map(|r| f(r)).collect();
        if v.is_empty() || ok.is_empty() {
            None
        } else {
            Some(v.iter().filter(|b| **b).count() as f64 / ok.len() as f64)
        }
    };
    let has_thermal = metric_names.iter().any(|m| m == THERMAL_METRIC);
    let thermal = if has_thermal {
        // A member whose metric is undefined (it never got there) does not count as under.
        frac(&|r| {
            let t = r.metrics.get(THERMAL_METRIC).copied().flatten();
            Some(t.is_some_and(|t| t <= temperature_limit_K))
        })
    } else {
        None
    };
    let power = frac(&|r| {
        if !r.metrics.contains_key("brownout_at_47km") {
            return None;
        }
        // Null: the member never left the band (impact inside it, or never reached it).
        Some(r.metrics.get("brownout_at_47km").copied().flatten() == Some(0.0))
    });
    CampaignStats {
        members: records.len(),
        seed,
        mode: mode.as_str(),
        failed_runs: records.len() - ok.len(),
        failed: failed_runs(params, records),
        metrics,
        thermal_criterion: has_thermal
            .then(|| format!("{THERMAL_METRIC} <= {temperature_limit_K} K")),
        fraction_under_thermal_limits: thermal,
        fraction_with_power_at_47km: power,
    }
}

/// What `aem montecarlo` did: the statistics (with the failed members) and the files written.
#[derive(Debug, Clone)]
pub struct MonteCarloOutput {
    pub stats: CampaignStats,
    pub params: Vec<ParamRef>,
    /// members.csv, stats.csv, stats.json, the histogram's PNG and SVG.
    pub written: Vec<std::path::PathBuf>,
}

/// `aem montecarlo`: N members with drawn parameters; writes members.csv, stats.csv,
/// stats.json and a histogram PNG. A member whose drawn value lies outside the variable's
/// declared range fails without running.
pub fn montecarlo(args: &MonteCarloArgs) -> Result<MonteCarloOutput, CampaignError> {
    if args.members == 0 {
        return Err(CampaignError::Invalid(
            "--members must be at least 1".into(),
        ));
    }
    let (system, prepared) = load_system(&args.system)?;
    let mut params = Vec::new();
    let mut dists = Vec::new();
    for (name, spec) in &args.dists {
        let param = resolve_param(&prepared, name)?;
        let dist = Distribution::parse(spec)
            .map_err(|e| CampaignError::Invalid(format!("--dist {name}: {e}")))?;
        if param.integer && !dist.is_integer() {
            return Err(CampaignError::Invalid(format!(
                "--dist {name}={spec}: '{name}' is an Integer variable: draw it with member (a \
                 seed of its own for each member), uniform_int:LOW:HIGH or fixed:N"
            )));
        }
        params.push(param);
        dists.push(dist);
    }
    let runs = draw_members(&dists, args.members, args.seed);
    let metric_names = check_campaign(
        &prepared,
        (&system, &args.system),
        &params,
        &runs[0],
        &args.metric,
    )?;
    let csv = args.out.join("members.csv");
    let how = Running::new((args.jobs, args.progress), "montecarlo", "members");
    let records = run_and_write(&prepared, &params, &runs, &metric_names, &how, &csv)?;
    let st = campaign_stats(
        &params,
        &records,
        &metric_names,
        (args.seed, system.experiment.mode),
        args.temperature_limit_K,
    );
    let rows = st.metrics.iter().map(|(m, s)| match s {
        Some(s) => [m.clone(), s.count.to_string()]
            .into_iter()
            .chain([s.mean, s.std, s.p5, s.p50, s.p95, s.min, s.max].map(|x| x.to_string()))
            .collect::<Vec<String>>(),
        None => [m.clone(), "0".into()]
            .into_iter()
            .chain(std::iter::repeat_n(String::new(), 7))
            .collect(),
    });
    let stats_csv = args.out.join("stats.csv");
    crate::table::write_file(
        &stats_csv,
        &[
            "metric", "count", "mean", "std", "p5", "p50", "p95", "min", "max",
        ],
        rows,
    )?;
    let json = args.out.join("stats.json");
    write_json(&json, &st)?;
    let mut written = vec![csv, stats_csv, json];
    let vals: Vec<f64> = records
        .iter()
        .filter(|r| r.error.is_none())
        .filter_map(|r| r.metrics.get(&args.metric).copied().flatten())
        .collect();
    written.extend(crate::plot::plot_histogram(
        &args.out,
        &args.metric,
        &vals,
        args.members,
        args.seed,
    )?);
    Ok(MonteCarloOutput {
        stats: st,
        params,
        written,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::campaign::{parse_values, percentile};

    #[test]
    fn splitmix64_matches_the_reference_sequence() {
        // Reference values of Vigna's splitmix64.c with seed 1234567.
        let mut r = SplitMix64::new(1234567);
        let expected = [
            6457827717110365317u64,
            3203168211198807973,
            9817491932198370423,
            4593380528125082431,
            16408922859458223821,
        ];
        for e in expected {
            assert_eq!(r.next_u64(), e);
        }
    }

    #[test]
    fn distributions_have_the_right_moments() {
        let mut r = SplitMix64::new(42);
        let n = 200_000;
        let d = Distribution::parse("normal:3:2").unwrap();
        let xs: Vec<f64> = (0..n).map(|_| d.draw(&mut r)).collect();
        let s = stats(&xs).unwrap();
        assert!(
            (s.mean - 3.0).abs() < 0.02 && (s.std - 2.0).abs() < 0.02,
            "{s:?}"
        );
        let d = Distribution::parse("uniform:1:5").unwrap();
        let xs: Vec<f64> = (0..n).map(|_| d.draw(&mut r)).collect();
        let s = stats(&xs).unwrap();
        assert!(
            (s.mean - 3.0).abs() < 0.01
                && (s.std - 4.0 / 12f64.sqrt()).abs() < 0.01
                && s.min >= 1.0
                && s.max < 5.0
        );
        let d = Distribution::parse("lognormal:0:0.5").unwrap();
        let xs: Vec<f64> = (0..n).map(|_| d.draw(&mut r)).collect();
        let s = stats(&xs).unwrap();
        // Median of a log-normal is exp(mu) = 1; mean exp(mu + sigma²/2).
        assert!(
            (s.p50 - 1.0).abs() < 0.01 && (s.mean - (0.125f64).exp()).abs() < 0.01,
            "{s:?}"
        );
        assert!(Distribution::parse("uniform:2:1").is_err());
        assert!(Distribution::parse("gamma:1:1").is_err());
    }

    #[test]
    fn integer_member_and_fixed_draws() {
        let mut r = SplitMix64::new(9);
        let d = Distribution::parse("uniform_int:-2:3").unwrap();
        let mut counts = [0usize; 6];
        for _ in 0..60_000 {
            let x = d.draw(&mut r);
            assert_eq!(x.fract(), 0.0);
            counts[(x + 2.0) as usize] += 1;
        }
        // Each of the 6 values 1/6 of the time: 10,000 +- 4.5 standard deviations (91).
        assert!(
            counts.iter().all(|c| c.abs_diff(10_000) < 410),
            "{counts:?}"
        );
        assert_eq!(
            Distribution::parse("uniform_int:4:4").unwrap().draw(&mut r),
            4.0
        );
        // member: the top 31 bits of the stream's next output.
        let mut a = SplitMix64::for_member(5, 2);
        let mut b = a.clone();
        let m = Distribution::parse("member").unwrap();
        assert_eq!(m.draw(&mut a), (b.next_u64() >> 33) as f64);
        assert!(m.is_integer() && d.is_integer());
        let f = Distribution::parse("fixed:0.5").unwrap();
        assert_eq!(f.draw(&mut a), 0.5);
        assert_eq!(a.next_u64(), b.next_u64(), "fixed draws nothing");
        assert!(!f.is_integer() && Distribution::parse("fixed:3").unwrap().is_integer());
        assert!(!Distribution::parse("normal:0:1").unwrap().is_integer());
        for bad in [
            "uniform_int:3:2",
            "uniform_int:0.5:2",
            "uniform_int:0:4294967296",
            "fixed:x",
            "fixed:inf",
            "member:1",
        ] {
            assert!(Distribution::parse(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn value_lists_and_spacings() {
        assert_eq!(parse_values("1,2.5,3").unwrap(), vec![1.0, 2.5, 3.0]);
        assert_eq!(
            parse_values("lin:0:1:5").unwrap(),
            vec![0.0, 0.25, 0.5, 0.75, 1.0]
        );
        let l = parse_values("log:1e-3:1e-1:3").unwrap();
        assert_eq!(l, vec![1e-3, 1e-2, 1e-1], "12 significant digits");
        assert_eq!(
            parse_values("log:25e-6:2.5e-3:3").unwrap(),
            vec![2.5e-5, 2.5e-4, 2.5e-3]
        );
        assert_eq!(
            parse_values("lin:0.8:1.5707963267948966:4").unwrap(),
            vec![
                0.8,
                1.05693210893,
                1.31386421786,
                std::f64::consts::FRAC_PI_2
            ],
            "the ends as given, the values between to 12 digits"
        );
        assert!(parse_values("log:0:1:3").is_err());
        assert!(parse_values("1,x").is_err());
    }

    fn member(t: Option<f64>, error: Option<&str>) -> RunRecord {
        RunRecord {
            values: vec![1.0],
            metrics: [(THERMAL_METRIC.to_string(), t)].into_iter().collect(),
            error: error.map(String::from),
        }
    }

    #[test]
    fn the_thermal_fraction_counts_the_entry_pulse_peak_at_most_the_limit() {
        let p = ParamRef {
            targets: vec![("entry".into(), "v0".into())],
            column: "v0".into(),
            ranges: vec![Default::default()],
            integer: false,
        };
        let records = [
            member(Some(390.0), None),
            member(Some(398.15), None),
            member(Some(571.6), None),
            member(None, None),
            member(None, Some("entry: fmi2DoStep: returned fmi2Error")),
        ];
        let names = [THERMAL_METRIC.to_string()];
        let st = campaign_stats(
            std::slice::from_ref(&p),
            &records,
            &names,
            (1, Mode::ModelExchange),
            398.15,
        );
        // 2 of the 4 members that ran: at the limit counts as under; undefined does not.
        assert_eq!(st.fraction_under_thermal_limits, Some(0.5));
        assert_eq!(
            st.thermal_criterion.as_deref(),
            Some("peak_entry_chip_temperature_K <= 398.15 K")
        );
        assert_eq!(st.failed_runs, 1);
        assert_eq!(st.mode, "model-exchange");
        assert_eq!(st.failed.len(), 1);
        assert_eq!(st.failed[0].index, 4);
        assert_eq!(st.failed[0].label, "v0 = 1");
        // Without the metric: no criterion, no fraction.
        let other = [member(Some(300.0), None)];
        let st = campaign_stats(
            &[p],
            &other,
            &["useful_time_s".to_string()],
            (1, Mode::CoSimulation),
            398.15,
        );
        assert_eq!(st.thermal_criterion, None);
        assert_eq!(st.fraction_under_thermal_limits, None);
    }

    #[test]
    fn percentiles_interpolate_like_numpy() {
        let v = [1.0, 2.0, 3.0, 4.0];
        assert_eq!(percentile(&v, 50.0), 2.5);
        assert!((percentile(&v, 5.0) - 1.15).abs() < 1e-12);
        assert!((percentile(&v, 95.0) - 3.85).abs() < 1e-12);
    }
}
