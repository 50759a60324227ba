//! The comparison of a result with its reference.

use std::cmp::Ordering;
use std::collections::BTreeMap;

use super::{Check, Options, Table, Unit, Worst};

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

/// Compares a result with the reference, one [`Check`] per compared variable; `units` are the
/// units of the case's variables (by name, as in the tables), from the FMUs.
pub fn compare(
    case: &str,
    o: &Options,
    result: &Table,
    reference: &Table,
    units: &BTreeMap<String, Unit>,
) -> Vec<Check> {
    let xname = o
        .sweep
        .as_ref()
        .map_or(o.x.clone(), |s| s.parameter.clone());
    let unit_of = |v: &str| units.get(v).cloned().unwrap_or_default();
    o.compare
        .iter()
        .map(|c| {
            let mut check = Check {
                case: case.into(),
                variable: c.variable.clone(),
                unit: unit_of(&c.variable),
                x: xname.clone(),
                x_unit: unit_of(&xname),
                max_error: 0.0,
                worst: None,
                passed: true,
                missing: false,
                failure: None,
            };
            let mut lacks = Vec::new();
            for (side, table) in [("the reference", reference), ("the FMU result", result)] {
                for col in [&xname, &c.variable] {
                    if table.col(col).is_none()
                        && !lacks.iter().any(|(s, c)| s == &side && c == &col)
                    {
                        lacks.push((side, col));
                    }
                }
            }
            let (Some(xr), Some(yr), Some(xs), Some(ys)) = (
                reference.col(&xname),
                reference.col(&c.variable),
                result.col(&xname),
                result.col(&c.variable),
            ) else {
                check.passed = false;
                check.missing = true;
                check.failure = Some(
                    lacks
                        .iter()
                        .map(|(side, col)| format!("{case}: {side} lacks column `{col}`"))
                        .collect::<Vec<_>>()
                        .join("; "),
                );
                return check;
            };
            if xr.is_empty() {
                check.passed = false;
                check.failure = Some(format!("{case}: the reference has no rows"));
                return check;
            }
            let mut worst_ratio = 0.0f64;
            for (&x, &y_ref) in xr.iter().zip(yr) {
                let tol = c.atol + c.rtol * y_ref.abs();
                let Some(y) = interpolate(xs, ys, x) else {
                    check.passed = false;
                    check.failure = Some(format!(
                        "{case}: {}: the FMU result does not reach {}",
                        c.variable,
                        abscissa(&xname, &check.x_unit, x)
                    ));
                    return check;
                };
                let err = (y - y_ref).abs();
                let ratio = if err.is_nan() {
                    f64::INFINITY
                } else if tol > 0.0 {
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
                // The first point of the largest ratio (a NaN error is the worst).
                if check.worst.is_none() || ratio > worst_ratio {
                    worst_ratio = ratio;
                    check.worst = Some(Worst {
                        at: x,
                        got: y,
                        reference: y_ref,
                        error: err,
                        tolerance: tol,
                    });
                }
            }
            check
        })
        .collect()
}

/// "altitude 149.92 km": an abscissa value in its display unit, 5 significant digits.
pub fn abscissa(name: &str, unit: &Unit, x: f64) -> String {
    let (v, u) = unit.to_display(x);
    let v = trim_zeros(&number(v, 5));
    if u.is_empty() {
        format!("{name} {v}")
    } else {
        format!("{name} {v} {u}")
    }
}

/// `x` rounded to `digits` significant digits, in plain notation ("10.0", "0.00213", "1240").
pub fn plain(x: f64, digits: usize) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let decimals = |mag: i32| (digits as i32 - 1 - mag).max(0) as usize;
    let mag = x.abs().log10().floor() as i32;
    let s = format!("{x:.*}", decimals(mag));
    // 9.996 to 3 digits rounds up to 10.00: one decimal less.
    match s.parse::<f64>() {
        Ok(r) if r.abs() >= 10f64.powi(mag + 1) => format!("{x:.*}", decimals(mag + 1)),
        _ => s,
    }
}

/// `x` to `digits` significant digits: in plain notation from 1e-4 to 1e6 (and 0), else as
/// "1.59e-12".
pub fn number(x: f64, digits: usize) -> String {
    if x == 0.0 || !x.is_finite() || (1e-4..1e6).contains(&x.abs()) {
        plain(x, digits)
    } else {
        format!("{x:.*e}", digits.max(1) - 1)
    }
}

/// "149.920" -> "149.92", "25.000" -> "25", "2.5000e-5" -> "2.5e-5".
fn trim_zeros(s: &str) -> String {
    let (mantissa, exponent) = s.split_once('e').map_or((s, None), |(m, e)| (m, Some(e)));
    let mantissa = if mantissa.contains('.') {
        mantissa.trim_end_matches('0').trim_end_matches('.')
    } else {
        mantissa
    };
    match exponent {
        Some(e) => format!("{mantissa}e{e}"),
        None => mantissa.to_string(),
    }
}

/// The decimals of a number in plain notation.
fn decimals_of(s: &str) -> usize {
    s.split_once('.').map_or(0, |(_, d)| d.len())
}

/// " m/s", or nothing for a dimensionless variable.
fn suffix(unit: &Unit) -> String {
    if unit.name.is_empty() {
        String::new()
    } else {
        format!(" {}", unit.name)
    }
}

impl Check {
    /// Why the check failed (None when it passed): "chipsat_venus: velocity at altitude
    /// 149.92 km: got 7247.1 m/s, reference 7237.1 m/s, error 10.0 > tolerance 0.72", or the
    /// missing columns, or the abscissa the result does not reach.
    pub fn message(&self) -> Option<String> {
        if self.passed {
            return None;
        }
        if let Some(f) = &self.failure {
            return Some(f.clone());
        }
        let w = self.worst.as_ref()?;
        let (digits, error, tolerance) = error_and_tolerance(w.error, w.tolerance);
        // The values with as many decimals as the error has, so that their difference shows.
        let decimals = decimals_of(&plain(w.error, digits));
        let value = |y: f64| {
            if w.error.is_finite() {
                format!("{y:.decimals$}")
            } else {
                number(y, 6)
            }
        };
        let u = suffix(&self.unit);
        Some(format!(
            "{}: {} at {}: got {}{u}, reference {}{u}, error {error} > tolerance {tolerance}",
            self.case,
            self.variable,
            abscissa(&self.x, &self.x_unit, w.at),
            value(w.got),
            value(w.reference),
        ))
    }
}

/// The error (3 significant digits) and the tolerance (2), with more digits while the two
/// shown do not differ in the direction they do; the error's digits.
fn error_and_tolerance(error: f64, tolerance: f64) -> (usize, String, String) {
    let mut digits = 2;
    loop {
        let (e, t) = (number(error, digits + 1), number(tolerance, digits));
        let shown = |s: &str| s.parse::<f64>().unwrap_or(f64::NAN);
        let differ = matches!(
            shown(&e).partial_cmp(&shown(&t)),
            Some(Ordering::Greater) | None
        );
        if digits >= 16 || differ {
            return (digits + 1, e, t);
        }
        digits += 1;
    }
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

    fn options(text: &str) -> Options {
        toml::from_str(&format!(
            "fmu = \"X\"\nstop_time = 1.0\nstep_size = 0.5\n{text}"
        ))
        .unwrap()
    }

    fn table(names: &[&str], cols: &[&[f64]]) -> Table {
        Table {
            names: names.iter().map(|s| s.to_string()).collect(),
            cols: cols.iter().map(|c| c.to_vec()).collect(),
            ..Default::default()
        }
    }

    #[test]
    fn comparison_uses_atol_plus_rtol() {
        let o = options("[[compare]]\nvariable = \"y\"\nrtol = 0.01\natol = 0.1\n");
        let units = BTreeMap::from([
            ("time".to_string(), Unit::plain("s")),
            ("y".to_string(), Unit::plain("V")),
        ]);
        let reference = table(&["time", "y"], &[&[0.0, 1.0], &[10.0, 20.0]]);
        let ok = table(&["time", "y"], &[&[0.0, 0.5, 1.0], &[10.2, 15.0, 20.29]]);
        let c = &compare("c", &o, &ok, &reference, &units)[0];
        assert!(c.passed, "{c:?}");
        assert!((c.max_error - 0.29).abs() < 1e-12);
        assert_eq!(c.message(), None);
        let bad = table(&["time", "y"], &[&[0.0, 1.0], &[10.0, 20.31]]);
        let c = &compare("c", &o, &bad, &reference, &units)[0];
        assert!(!c.passed);
        let w = c.worst.unwrap();
        assert!((w.tolerance - 0.3).abs() < 1e-12 && w.at == 1.0);
        assert!((w.error - 0.31).abs() < 1e-12, "{c:?}");
        assert_eq!((w.got, w.reference), (20.31, 20.0));
        assert_eq!(
            c.message().unwrap(),
            "c: y at time 1 s: got 20.310 V, reference 20.000 V, error 0.310 > tolerance 0.30"
        );
    }

    /// The example: the worst point of a 10 m/s error against altitude.
    #[test]
    fn the_failure_names_case_variable_abscissa_values_error_and_tolerance() {
        let km = Unit {
            name: "m".into(),
            display: Some(crate::verify::units::DisplayUnit {
                name: "km".into(),
                factor: 0.001,
                offset: 0.0,
            }),
        };
        let check = Check {
            case: "chipsat_venus".into(),
            variable: "velocity".into(),
            unit: Unit::plain("m/s"),
            x: "altitude".into(),
            x_unit: km,
            max_error: 9.999996568455572,
            worst: Some(Worst {
                at: 149920.26615897397,
                got: 7247.099996568456,
                reference: 7237.1,
                error: 9.999996568455572,
                tolerance: 7.201422859893606e-1,
            }),
            passed: false,
            missing: false,
            failure: None,
        };
        assert_eq!(
            check.message().unwrap(),
            "chipsat_venus: velocity at altitude 149.92 km: got 7247.1 m/s, reference 7237.1 m/s, \
             error 10.0 > tolerance 0.72"
        );
        // An error just above its tolerance gets the digits that show it.
        let close = Check {
            unit: Unit::plain("1"),
            worst: Some(Worst {
                error: 0.72049,
                tolerance: 0.72014,
                got: 24.95,
                reference: 25.67049,
                at: 1.0e5,
            }),
            ..check
        };
        assert_eq!(
            close.message().unwrap(),
            "chipsat_venus: velocity at altitude 100 km: got 24.9500, reference 25.6705, \
             error 0.7205 > tolerance 0.720"
        );
    }

    #[test]
    fn a_missing_column_names_the_side_that_lacks_it() {
        let o = options(
            "x = \"altitude\"\n[[compare]]\nvariable = \"mach\"\nrtol = 0.0\natol = 1.0\n\
             [[compare]]\nvariable = \"velocity\"\nrtol = 0.0\natol = 1.0\n",
        );
        let reference = table(&["altitude", "velocity"], &[&[2.0, 1.0], &[5.0, 4.0]]);
        let result = table(&["altitude", "mach"], &[&[2.0, 1.0], &[3.0, 2.0]]);
        let checks = compare("venus", &o, &result, &reference, &BTreeMap::new());
        let messages: Vec<String> = checks.iter().map(|c| c.message().unwrap()).collect();
        assert_eq!(
            messages,
            [
                "venus: the reference lacks column `mach`",
                "venus: the FMU result lacks column `velocity`"
            ]
        );
        assert!(checks
            .iter()
            .all(|c| c.missing && c.worst.is_none() && !c.passed));
    }

    #[test]
    fn numbers_in_plain_notation_with_their_digits() {
        assert_eq!(plain(9.999996568455572, 3), "10.0");
        assert_eq!(plain(0.7201422859893606, 2), "0.72");
        assert_eq!(plain(0.0021345, 3), "0.00213");
        assert_eq!(plain(1240.2, 3), "1240");
        assert_eq!(number(1.5876e-12, 3), "1.59e-12");
        assert_eq!(number(0.0001, 3), "0.000100");
        assert_eq!(number(0.0, 3), "0");
        assert_eq!(
            abscissa("thickness", &Unit::plain("m"), 2.5e-5),
            "thickness 2.5e-5 m"
        );
        assert_eq!(abscissa("time", &Unit::plain("s"), 5400.0), "time 5400 s");
        assert_eq!(abscissa("mach", &Unit::plain("1"), 2.5), "mach 2.5");
    }
}
