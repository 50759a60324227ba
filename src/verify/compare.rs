//! The comparison of a result with its reference.

use super::{Check, Options, Table};
use std::cmp::Ordering;

/// Linear interpolation of (xs, ys) at x; xs monotonic (either direction). None outside.
pub fn interpolate(xs: &[f64], ys: &[f64], x: f64) -> Option<f64> {
    if xs.is_empty() {
        return None;
    }
    let increasing = xs[xs.len() - 1] >= xs[0];
    let key = |v: f64| if increasing { v } else { -v };
    let (kx, first, last) = (key(x), key(xs[0]), key(xs[xs.len() - 1]));
    let span = (last - first).abs().max(1.0);
    if kx < first - 1e-12 * span || kx > last + 1e-12 * span {
        return None;
    }
    let i = xs.partition_point(|&v| key(v) <= kx);
    if i == 0 {
        return Some(ys[0]);
    }
    if i >= xs.len() {
        return Some(ys[xs.len() - 1]);
    }
    let (x0, x1) = (xs[i - 1], xs[i]);
    if x1 == x0 {
        return Some(ys[i]);
    }
    Some(ys[i - 1] + (ys[i] - ys[i - 1]) * (x - x0) / (x1 - x0))
}

/// Compares a result with the reference, one [`Check`] per compared variable.
pub fn compare(case: &str, o: &Options, result: &Table, reference: &Table) -> Vec<Check> {
    let xname = o
        .sweep
        .as_ref()
        .map_or(o.x.clone(), |s| s.parameter.clone());
    o.compare
        .iter()
        .map(|c| {
            let mut check = Check {
                case: case.into(),
                variable: c.variable.clone(),
                max_error: 0.0,
                worst_error: 0.0,
                tolerance: c.atol,
                at: f64::NAN,
                passed: true,
                failure: None,
            };
            let (Some(xr), Some(yr), Some(xs), Some(ys)) = (
                reference.col(&xname),
                reference.col(&c.variable),
                result.col(&xname),
                result.col(&c.variable),
            ) else {
                check.passed = false;
                check.failure = Some(format!(
                    "'{}' or '{xname}' missing from the result or the reference",
                    c.variable
                ));
                return check;
            };
            let mut worst = 0.0f64;
            for (&x, &y_ref) in xr.iter().zip(yr) {
                let tol = c.atol + c.rtol * y_ref.abs();
                let Some(y) = interpolate(xs, ys, x) else {
                    check.passed = false;
                    check.failure = Some(format!("the result does not reach {xname} = {x}"));
                    return check;
                };
                let err = (y - y_ref).abs();
                let ratio = if tol > 0.0 {
                    err / tol
                } else if err > 0.0 {
                    f64::INFINITY
                } else {
                    0.0
                };
                // Also fails a NaN error or tolerance.
                if err.partial_cmp(&tol).is_none_or(Ordering::is_gt) {
                    check.passed = false;
                }
                check.max_error =
                    check
                        .max_error
                        .max(if err.is_nan() { f64::INFINITY } else { err });
                if ratio > worst || check.at.is_nan() || err.is_nan() {
                    worst = if err.is_nan() { f64::INFINITY } else { ratio };
                    check.worst_error = if err.is_nan() { f64::INFINITY } else { err };
                    check.tolerance = tol;
                    check.at = x;
                }
            }
            check
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolation_in_either_direction() {
        assert_eq!(
            interpolate(&[0.0, 1.0, 2.0], &[0.0, 10.0, 20.0], 1.5),
            Some(15.0)
        );
        assert_eq!(
            interpolate(&[2.0, 1.0, 0.0], &[20.0, 10.0, 0.0], 0.5),
            Some(5.0)
        );
        assert_eq!(interpolate(&[0.0, 1.0], &[0.0, 1.0], 2.0), None);
    }

    #[test]
    fn comparison_uses_atol_plus_rtol() {
        let o: Options = toml::from_str(
            "fmu = \"X\"\nstop_time = 1.0\nstep_size = 0.5\n[[compare]]\nvariable = \"y\"\nrtol = 0.01\natol = 0.1\n",
        )
        .unwrap();
        let reference = Table {
            names: vec!["time".into(), "y".into()],
            cols: vec![vec![0.0, 1.0], vec![10.0, 20.0]],
            ..Default::default()
        };
        let ok = Table {
            names: vec!["time".into(), "y".into()],
            cols: vec![vec![0.0, 0.5, 1.0], vec![10.2, 15.0, 20.29]],
            ..Default::default()
        };
        let c = &compare("c", &o, &ok, &reference)[0];
        assert!(c.passed, "{c:?}");
        assert!((c.max_error - 0.29).abs() < 1e-12);
        let bad = Table {
            names: vec!["time".into(), "y".into()],
            cols: vec![vec![0.0, 1.0], vec![10.0, 20.31]],
            ..Default::default()
        };
        let c = &compare("c", &o, &bad, &reference)[0];
        assert!(!c.passed);
        assert!((c.tolerance - 0.3).abs() < 1e-12 && c.at == 1.0);
        assert!((c.worst_error - 0.31).abs() < 1e-12, "{c:?}");
    }
}
