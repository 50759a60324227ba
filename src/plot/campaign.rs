//! The figures of `aem sweep` (a metric against the first swept parameter, with the paper's
//! Table 8 where it applies) and `aem montecarlo` (the histogram of a metric).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::{figure, Panel, PlotError, Series, Style};
use crate::campaign::{RunRecord, TABLE8};
use crate::labels::{axis_label, display, format_value, name};

/// "Peak chip temperature" from "peak chip temperature".
fn capitalised(s: &str) -> String {
    let mut c = s.chars();
    c.next()
        .map(|f| f.to_uppercase().chain(c).collect())
        .unwrap_or_default()
}

/// Whether a sweep key names the chip thickness (`thickness`, `entry.thickness`,
/// `entry.thickness+thermal.chip_thickness`).
fn is_thickness(key: &str) -> bool {
    let first = key.split('+').next().unwrap_or(key).trim();
    let var = first.split_once('.').map_or(first, |(_, v)| v);
    var == "thickness" || var == "chip_thickness"
}

/// A legend label and its points.
type Curve = (String, Vec<(f64, f64)>);

/// `aem sweep`'s figure, `sweep_<metric>.png` and `.svg` in `out`: the metric against the
/// first swept parameter (`specs`: the (name, values spec) pairs), one curve with markers per
/// combination of the other parameters; a log x axis when the first grid is `log:` or spans
/// more than a decade; the paper's Table 8 overlaid for `useful_time_s` against the chip
/// thickness. Returns the files written.
pub fn plot_sweep(
    out: &Path,
    metric: &str,
    specs: &[(String, String)],
    records: &[RunRecord],
) -> Result<Vec<PathBuf>, PlotError> {
    let Some((x_key, x_spec)) = specs.first() else {
        return Ok(vec![]);
    };
    let mut curves: BTreeMap<Vec<u64>, Curve> = BTreeMap::new();
    for r in records {
        if let Some(Some(m)) = r.metrics.get(metric) {
            let others = &r.values[1..];
            let label = specs[1..]
                .iter()
                .zip(others)
                .map(|((k, _), v)| format_value(k, *v))
                .collect::<Vec<_>>()
                .join(", ");
            // Ordered by the values of the other parameters (f64 bits of non-negative values
            // sort like the values; the order only needs to be stable).
            let key = others.iter().map(|v| v.to_bits()).collect();
            curves
                .entry(key)
                .or_insert_with(|| (label, vec![]))
                .1
                .push((display(x_key, r.values[0]), display(metric, *m)));
        }
    }
    let paper = is_thickness(x_key) && metric == "useful_time_s";
    let mut series: Vec<Series> = curves
        .into_values()
        .map(|(label, mut pts)| {
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            let label = if label.is_empty() && paper {
                "AEM".to_string()
            } else {
                label
            };
            // One quantity at several parameter values: the palette in order (blue, red,
            // green, …), each curve its own colour.
            Series::new(label, pts)
                .quantity("")
                .style(Style::LineMarkers)
        })
        .collect();
    if paper {
        let pts = TABLE8
            .iter()
            .map(|(t, h)| (display(x_key, *t), display(metric, h * 3600.0)))
            .collect();
        series.push(Series::new("paper, Table 8", pts).style(Style::Reference));
    }
    let xs: Vec<f64> = series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.0))
        .collect();
    let positive_span = |v: &[f64]| {
        let lo = v.iter().cloned().fold(f64::INFINITY, f64::min);
        let hi = v.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        if lo > 0.0 {
            hi / lo
        } else {
            0.0
        }
    };
    let log_x = x_spec.starts_with("log:") || positive_span(&xs) > 10.0;
    let ys: Vec<f64> = series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.1))
        .collect();
    let mut panel = Panel::new(
        &format!("{} against {}", capitalised(&name(metric)), name(x_key)),
        &axis_label(x_key),
        &axis_label(metric),
        series,
    );
    if log_x {
        panel = panel.log_x();
        // A power law (Table 8: useful time ∝ thickness^-1/2) is a straight line on log-log.
        if positive_span(&ys) > 5.0 {
            panel = panel.log_y();
        }
    }
    figure(&out.join(format!("sweep_{metric}.png")), &[panel])
}

/// Histogram of values as a step outline (counts per bin).
fn histogram(values: &[f64], bins: usize) -> Vec<(f64, f64)> {
    if values.is_empty() {
        return vec![];
    }
    let lo = values.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = values.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let (lo, w) = if hi > lo {
        (lo, (hi - lo) / bins as f64)
    } else {
        // All equal: one bin of ±1 % around the value.
        let w = if lo == 0.0 { 1.0 } else { 0.02 * lo.abs() };
        (lo - w / 2.0, w / bins as f64)
    };
    let mut counts = vec![0usize; bins];
    for v in values {
        let i = (((v - lo) / w) as usize).min(bins - 1);
        counts[i] += 1;
    }
    let mut pts = vec![(lo, 0.0)];
    for (i, c) in counts.iter().enumerate() {
        let (a, b) = (lo + i as f64 * w, lo + (i + 1) as f64 * w);
        pts.push((a, *c as f64));
        pts.push((b, *c as f64));
    }
    pts.push((lo + bins as f64 * w, 0.0));
    pts
}

/// Bins for n values: about √n, 5 to 20.
fn bins(n: usize) -> usize {
    ((n as f64).sqrt().ceil() as usize).clamp(5, 20)
}

/// `aem montecarlo`'s figure, `histogram_<metric>.png` and `.svg` in `out`: the metric's
/// values (SI) over the members, in √n bins (5 to 20) of its display unit. Returns the files written.
pub fn plot_histogram(
    out: &Path,
    metric: &str,
    values: &[f64],
    members: usize,
    seed: u64,
) -> Result<Vec<PathBuf>, PlotError> {
    let shown: Vec<f64> = values.iter().map(|v| display(metric, *v)).collect();
    let panel = Panel::new(
        &format!(
            "{} over {members} members (seed {seed})",
            capitalised(&name(metric))
        ),
        &axis_label(metric),
        &axis_label("members"),
        vec![Series::new("", histogram(&shown, bins(shown.len())))],
    )
    .integer_y();
    figure(&out.join(format!("histogram_{metric}.png")), &[panel])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn histogram_counts_every_value_once() {
        let h = histogram(&[1.0, 2.0, 2.0, 3.0], 2);
        assert_eq!(
            h,
            [
                (1.0, 0.0),
                (1.0, 1.0),
                (2.0, 1.0),
                (2.0, 3.0),
                (3.0, 3.0),
                (3.0, 0.0)
            ]
        );
        assert!(is_thickness("entry.thickness+thermal.chip_thickness"));
        assert!(!is_thickness("shield_thickness"));
    }
}
