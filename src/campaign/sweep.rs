//! `aem sweep`: a grid over FMU parameters.

use super::range::round_significant;
use super::{check_campaign, failed_runs, load_system, resolve_param, run_and_write, write_json};
use super::{CampaignError, FailedRun, ParamRef, RunRecord, Running};

/// A value list as written: `a,b,c`, or `lin:a:b:n` / `log:a:b:n` (n values from a to b,
/// evenly or geometrically spaced).
enum ValueSpec {
    List(Vec<f64>),
    Spaced { log: bool, a: f64, b: f64, n: usize },
}

impl ValueSpec {
    fn parse(spec: &str) -> Result<ValueSpec, CampaignError> {
        let bad = |m: &str| CampaignError::Invalid(format!("values '{spec}': {m}"));
        let number = |s: &str, what: &str| -> Result<f64, CampaignError> {
            match s.trim().parse::<f64>() {
                Ok(x) if x.is_finite() => Ok(x),
                _ => Err(bad(&format!("{what} '{s}' is not a finite number"))),
            }
        };
        let Some(rest) = spec
            .strip_prefix("lin:")
            .or_else(|| spec.strip_prefix("log:"))
        else {
            return spec
                .split(',')
                .map(|s| number(s, "value"))
                .collect::<Result<_, _>>()
                .map(ValueSpec::List);
        };
        let parts: Vec<&str> = rest.split(':').collect();
        if parts.len() != 3 {
            return Err(bad("expected lin:start:stop:count or log:start:stop:count"));
        }
        let (a, b) = (number(parts[0], "start")?, number(parts[1], "stop")?);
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
        Ok(ValueSpec::Spaced { log, a, b, n })
    }

    /// The values: a list as written; a spacing from exactly `a` to exactly `b`, the values
    /// between rounded to 12 significant digits (so 0.00025, not 0.00025000000000000006).
    fn values(&self) -> Vec<f64> {
        match *self {
            ValueSpec::List(ref v) => v.clone(),
            ValueSpec::Spaced { log, a, b, n } => (0..n)
                .map(|i| {
                    if i == 0 {
                        return a;
                    }
                    if i == n - 1 {
                        return b;
                    }
                    let f = i as f64 / (n - 1) as f64;
                    let x = if log {
                        (a.ln() + (b.ln() - a.ln()) * f).exp()
                    } else {
                        a + (b - a) * f
                    };
                    round_significant(x, 12)
                })
                .collect(),
        }
    }
}

/// Parses a list of values: `a,b,c`, `lin:a:b:n` or `log:a:b:n` (generated values rounded to
/// 12 significant digits).
pub fn parse_values(spec: &str) -> Result<Vec<f64>, CampaignError> {
    Ok(ValueSpec::parse(spec)?.values())
}

/// The values of one swept parameter, within its declared ranges: a `lin:`/`log:` end point
/// within [`super::range::CLAMP_TOLERANCE`] of a bound is moved onto it (the notes say so),
/// any other value beyond a bound is an error naming it.
pub fn axis_values(p: &ParamRef, spec: &str) -> Result<(Vec<f64>, Vec<String>), CampaignError> {
    let mut parsed = ValueSpec::parse(spec)?;
    let mut notes = Vec::new();
    if let ValueSpec::Spaced { a, b, .. } = &mut parsed {
        for end in [a, b] {
            let (v, note) = p.clamp_end(*end);
            *end = v;
            notes.extend(note);
        }
    }
    let values = parsed.values();
    for v in &values {
        p.check(*v).map_err(CampaignError::Invalid)?;
    }
    Ok((values, notes))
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

/// What `aem sweep` did: every run, the failed ones, and the files it wrote.
#[derive(Debug, Clone)]
pub struct SweepOutput {
    pub params: Vec<ParamRef>,
    /// "co-simulation" or "model-exchange" (the system file's `experiment.mode`).
    pub mode: &'static str,
    pub records: Vec<RunRecord>,
    pub failed: Vec<FailedRun>,
    /// The files written: sweep.csv, summary.json, the PNG.
    pub written: Vec<std::path::PathBuf>,
}

/// summary.json of a sweep.
#[derive(serde::Serialize)]
struct Summary<'a> {
    runs: usize,
    /// "co-simulation" or "model-exchange" (the system file's `experiment.mode`).
    mode: &'static str,
    failed_runs: usize,
    failed: &'a [FailedRun],
}

/// `aem sweep`: a grid over FMU parameters; writes sweep.csv (a row per run, with its error),
/// summary.json (the failed runs) and a PNG of one metric. Values are checked against the
/// FMUs' declared ranges before anything runs.
pub fn sweep(args: &SweepArgs) -> Result<SweepOutput, CampaignError> {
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
        let p = resolve_param(&prepared, name)?;
        let (values, notes) = axis_values(&p, spec)
            .map_err(|e| CampaignError::Invalid(format!("--param {name}={spec}: {e}")))?;
        for n in notes {
            eprintln!("sweep: {n}");
        }
        params.push(p);
        axes.push(values);
    }
    let first: Vec<f64> = axes.iter().map(|a| a[0]).collect();
    let metric_names = check_campaign(
        &prepared,
        (&system, &args.system),
        &params,
        &first,
        &args.metric,
    )?;
    // Cartesian grid, last parameter fastest.
    let mut runs: Vec<Vec<f64>> = vec![vec![]];
    for a in &axes {
        runs = runs
            .into_iter()
            .flat_map(|r| a.iter().map(move |v| [r.clone(), vec![*v]].concat()))
            .collect();
    }
    let csv = args.out.join("sweep.csv");
    let how = Running::new((args.jobs, args.progress), "sweep", "runs");
    let records = run_and_write(&prepared, &params, &runs, &metric_names, &how, &csv)?;
    let failed = failed_runs(&params, &records);
    let summary = args.out.join("summary.json");
    write_json(
        &summary,
        &Summary {
            runs: records.len(),
            mode: system.experiment.mode.as_str(),
            failed_runs: failed.len(),
            failed: &failed,
        },
    )?;
    let mut written = vec![csv, summary];
    written.extend(crate::plot::plot_sweep(
        &args.out,
        &args.metric,
        &specs,
        &records,
    )?);
    Ok(SweepOutput {
        params,
        mode: system.experiment.mode.as_str(),
        records,
        failed,
        written,
    })
}
