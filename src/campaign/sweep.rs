//! `aem sweep`: a grid over FMU parameters.

use super::{check_campaign, load_system, resolve_param, run_and_write};
use super::{CampaignError, RunRecord};

/// Parses a list of values: `a,b,c`, `lin:a:b:n` or `log:a:b:n`.
pub fn parse_values(spec: &str) -> Result<Vec<f64>, CampaignError> {
    let bad = |m: &str| CampaignError::Invalid(format!("values '{spec}': {m}"));
    if let Some(rest) = spec
        .strip_prefix("lin:")
        .or_else(|| spec.strip_prefix("log:"))
    {
        let parts: Vec<&str> = rest.split(':').collect();
        if parts.len() != 3 {
            return Err(bad("expected lin:start:stop:count or log:start:stop:count"));
        }
        let a: f64 = parts[0].parse().map_err(|_| bad("start is not a number"))?;
        let b: f64 = parts[1].parse().map_err(|_| bad("stop is not a number"))?;
        let n: usize = parts[2]
            .parse()
            .map_err(|_| bad("count is not a whole number"))?;
        if n < 2 {
            return Err(bad("count must be at least 2"));
        }
        let log = spec.starts_with("log:");
        if log && !(a > 0.0 && b > 0.0) {
            return Err(bad("log spacing needs positive ends"));
        }
        return Ok((0..n)
            .map(|i| {
                let f = i as f64 / (n - 1) as f64;
                if log {
                    (a.ln() + (b.ln() - a.ln()) * f).exp()
                } else {
                    a + (b - a) * f
                }
            })
            .collect());
    }
    spec.split(',')
        .map(|s| {
            s.trim()
                .parse::<f64>()
                .map_err(|_| bad(&format!("'{s}' is not a number")))
        })
        .collect()
}

/// The seven thicknesses of the paper's Table 8 [m] and its useful times [h].
pub const TABLE8: [(f64, f64); 7] = [
    (2.5e-3, 0.16),
    (1.0e-3, 0.27),
    (0.5e-3, 0.37),
    (0.25e-3, 0.51),
    (0.1e-3, 0.85),
    (0.05e-3, 1.14),
    (0.025e-3, 1.61),
];

/// Arguments of `aem sweep`.
pub struct SweepArgs {
    pub system: std::path::PathBuf,
    /// (name, values spec) pairs; empty = the Table 8 thickness sweep.
    pub params: Vec<(String, String)>,
    /// Metric plotted against the first parameter.
    pub metric: String,
    pub out: std::path::PathBuf,
    pub jobs: usize,
    pub progress: bool,
}

/// `aem sweep`: a grid over FMU parameters; writes sweep.csv and a PNG of one metric.
pub fn sweep(args: &SweepArgs) -> Result<Vec<RunRecord>, CampaignError> {
    let (system, prepared) = load_system(&args.system)?;
    let specs: Vec<(String, String)> = if args.params.is_empty() {
        vec![(
            "thickness".into(),
            TABLE8
                .iter()
                .map(|(t, _)| t.to_string())
                .collect::<Vec<_>>()
                .join(","),
        )]
    } else {
        args.params.clone()
    };
    let mut params = Vec::new();
    let mut axes = Vec::new();
    for (name, spec) in &specs {
        params.push(resolve_param(&prepared, name)?);
        axes.push(
            parse_values(spec)
                .map_err(|e| CampaignError::Invalid(format!("--param {name}: {e}")))?,
        );
    }
    let first: Vec<f64> = axes.iter().map(|a| a[0]).collect();
    let metric_names = check_campaign(&prepared, &system, &params, &first, &args.metric)?;
    // Cartesian grid, last parameter fastest.
    let mut runs: Vec<Vec<f64>> = vec![vec![]];
    for a in &axes {
        runs = runs
            .into_iter()
            .flat_map(|r| a.iter().map(move |v| [r.clone(), vec![*v]].concat()))
            .collect();
    }
    let records = run_and_write(
        &prepared,
        &params,
        &runs,
        &metric_names,
        (args.jobs, args.progress),
        &args.out.join("sweep.csv"),
    )?;
    crate::plot::plot_sweep(&args.out, &args.metric, &specs, &records)?;
    let failed = records.iter().filter(|r| r.error.is_some()).count();
    if failed > 0 {
        eprintln!(
            "{failed} of {} runs failed; see the error column of sweep.csv",
            records.len()
        );
    }
    Ok(records)
}
