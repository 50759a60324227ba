//! Axis ranges and tick labels formatted for their range.
//!
//! Linear axes: 1-2-5 steps, the axis snapped to whole steps, labels with just the decimals
//! the step needs (`10000`, `35.2`, never `35.0`), `m×10ⁿ` when the numbers get long. Log
//! axes: positions are log10 of the value; decades labelled `10ⁿ`, with the 2 and 5 of each
//! decade labelled too when fewer than four decades show, and plain 1-2-5 ticks on an axis
//! narrower than a decade.

/// A labelled tick at `pos` (axis coordinates: the value, or its log10 on a log axis).
#[derive(Debug, Clone, PartialEq)]
pub struct Tick {
    pub pos: f64,
    pub label: String,
}

/// An axis: its extent in axis coordinates, labelled ticks and unlabelled minor grid lines.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    pub lo: f64,
    pub hi: f64,
    pub log: bool,
    pub major: Vec<Tick>,
    pub minor: Vec<f64>,
}

impl Axis {
    /// A data value in axis coordinates (log10 on a log axis).
    pub fn to_axis(&self, v: f64) -> f64 {
        if self.log {
            v.log10()
        } else {
            v
        }
    }
    /// Whether a data value can be drawn on this axis.
    pub fn accepts(&self, v: f64) -> bool {
        v.is_finite() && (!self.log || v > 0.0)
    }
    /// The labels, in order.
    pub fn labels(&self) -> Vec<&str> {
        self.major.iter().map(|t| t.label.as_str()).collect()
    }
}

/// The step of about `target` intervals over `span`: 1, 2 or 5 × 10ⁿ.
fn nice_step(span: f64, target: f64) -> f64 {
    let raw = span / target;
    let p = 10f64.powf(raw.log10().floor());
    let m = raw / p;
    let nice = if m < 1.5 {
        1.0
    } else if m < 3.5 {
        2.0
    } else if m < 7.5 {
        5.0
    } else {
        10.0
    };
    nice * p
}

const SUPERSCRIPT: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];

/// `10ⁿ` with a superscript exponent.
pub fn power_of_ten(n: i32) -> String {
    let mut s = String::from("10");
    if n < 0 {
        s.push('⁻');
    }
    for c in n.unsigned_abs().to_string().chars() {
        s.push(SUPERSCRIPT[c.to_digit(10).unwrap_or(0) as usize]);
    }
    s
}

/// The value of a tick label written by this module: a plain number, `10ⁿ` or `m×10ⁿ`.
pub fn parse_label(label: &str) -> Option<f64> {
    let label = label.trim().replace('−', "-");
    if let Ok(v) = label.parse::<f64>() {
        return Some(v);
    }
    let (mantissa, power) = match label.split_once('×') {
        Some((m, p)) => (m.parse::<f64>().ok()?, p),
        None => (1.0, label.as_str()),
    };
    let exp = power.strip_prefix("10")?;
    if exp.is_empty() {
        return None;
    }
    let mut digits = String::new();
    for c in exp.chars() {
        if c == '⁻' {
            digits.push('-');
        } else {
            let d = SUPERSCRIPT.iter().position(|&s| s == c)?;
            digits.push(char::from(b'0' + d as u8));
        }
    }
    Some(mantissa * 10f64.powi(digits.parse().ok()?))
}

/// `v` (a multiple of `step`) with the decimals the step needs; `m×10ⁿ` when the axis
/// reaches 10⁶ or its step is below 10⁻³ (so no label gets long).
fn format_stepped(v: f64, step: f64, max_abs: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    if max_abs >= 1e6 || step < 1e-3 {
        let e = max_abs.log10().floor() as i32;
        let m = v / 10f64.powi(e);
        let d = decimals(step / 10f64.powi(e));
        let ms = trim_zeros(&format!("{m:.d$}"));
        return if ms == "1" {
            power_of_ten(e)
        } else {
            format!("{ms}×{}", power_of_ten(e))
        };
    }
    let s = trim_zeros(&format!("{v:.*}", decimals(step)));
    if s == "-0" {
        "0".into()
    } else {
        s
    }
}

/// "1.50" → "1.5", "1.0" → "1", "20" → "20".
fn trim_zeros(s: &str) -> String {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s.to_string()
    }
}

fn decimals(step: f64) -> usize {
    (-(step.log10() + 1e-9).floor()).max(0.0) as usize
}

/// The finite (and, on a log axis, positive) range of values; a unit range when there are none.
pub fn data_range(values: impl Iterator<Item = f64>, log: bool) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite() && (!log || *v > 0.0)) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return if log { (0.1, 1.0) } else { (0.0, 1.0) };
    }
    (lo, hi)
}

/// A linear axis over [lo, hi]: about 5–8 ticks, the ends on whole steps. `integer` keeps the
/// step at 1 or more (counts).
pub fn linear(lo: f64, hi: f64, integer: bool) -> Axis {
    let (lo, hi) = if hi > lo {
        (lo, hi)
    } else {
        let pad = if lo == 0.0 { 1.0 } else { lo.abs() * 0.05 };
        (lo - pad, hi + pad)
    };
    let mut step = nice_step(hi - lo, 6.0);
    if integer {
        step = step.max(1.0).round();
    }
    let k0 = (lo / step + 1e-9).floor() as i64;
    let k1 = (hi / step - 1e-9).ceil() as i64;
    let (a, b) = (k0 as f64 * step, k1 as f64 * step);
    let max_abs = a.abs().max(b.abs());
    let major = (k0..=k1)
        .map(|k| {
            let v = k as f64 * step;
            Tick {
                pos: v,
                label: format_stepped(v, step, max_abs),
            }
        })
        .collect();
    Axis {
        lo: a,
        hi: b,
        log: false,
        major,
        minor: vec![],
    }
}

/// A log axis over [lo, hi] (both > 0): whole decades at the ends.
pub fn log(lo: f64, hi: f64) -> Axis {
    let (lo, hi) = if hi > lo {
        (lo, hi)
    } else {
        (lo / 2.0, hi * 2.0)
    };
    let n0 = (lo.log10() + 1e-9).floor() as i32;
    let n1 = (hi.log10() - 1e-9).ceil() as i32;
    if n1 - n0 <= 1 {
        // Within about a decade: 1-2-5 ticks of a linear axis, placed logarithmically.
        let lin = linear(lo, hi, false);
        let step = lin.major.get(1).map_or(1.0, |t| t.pos) - lin.major[0].pos;
        let (a, b) = ((lo / step).floor() * step, (hi / step).ceil() * step);
        let (a, b) = (if a > 0.0 { a } else { lo }, b);
        let major = lin
            .major
            .into_iter()
            .filter(|t| t.pos > 0.0 && t.pos >= a * (1.0 - 1e-9) && t.pos <= b * (1.0 + 1e-9))
            .map(|t| Tick {
                pos: t.pos.log10(),
                label: t.label,
            })
            .collect();
        return Axis {
            lo: a.log10(),
            hi: b.log10(),
            log: true,
            major,
            minor: vec![],
        };
    }
    let decades = n1 - n0 + 1;
    let mut major = Vec::new();
    let mut minor = Vec::new();
    let with_25 = decades <= 4;
    let plain = with_25 && n0 >= -2 && n1 <= 4;
    let every = if decades > 12 { 2 } else { 1 };
    for n in n0..=n1 {
        let p = 10f64.powi(n);
        if (n - n0) % every == 0 {
            major.push(Tick {
                pos: n as f64,
                label: if plain {
                    format_stepped(p, p, 1.0)
                } else {
                    power_of_ten(n)
                },
            });
        } else {
            // An unlabelled decade keeps its grid line.
            minor.push(n as f64);
        }
        if n == n1 {
            break;
        }
        for m in 2..=9 {
            let pos = (m as f64 * p).log10();
            if with_25 && (m == 2 || m == 5) {
                major.push(Tick {
                    pos,
                    label: if plain {
                        format_stepped(m as f64 * p, p, 1.0)
                    } else {
                        format!("{m}×{}", power_of_ten(n))
                    },
                });
            } else if decades <= 7 {
                // (A grid line per unit of the decade is clutter over many decades.)
                minor.push(pos);
            }
        }
    }
    let (mut a, mut b) = (n0 as f64, n1 as f64);
    if with_25 {
        // The ends on the labelled ticks next to the data, not on whole decades.
        let (la, lb) = (lo.log10() + 1e-9, hi.log10() - 1e-9);
        a = major
            .iter()
            .map(|t| t.pos)
            .filter(|p| *p <= la)
            .fold(a, f64::max);
        b = major
            .iter()
            .map(|t| t.pos)
            .filter(|p| *p >= lb)
            .fold(b, f64::min);
        major.retain(|t| t.pos >= a - 1e-9 && t.pos <= b + 1e-9);
        minor.retain(|p| *p >= a && *p <= b);
    }
    Axis {
        lo: a,
        hi: b,
        log: true,
        major,
        minor,
    }
}

/// The axis for a set of values.
pub fn axis_for(values: impl Iterator<Item = f64>, log_scale: bool, integer: bool) -> Axis {
    let (lo, hi) = data_range(values, log_scale);
    if log_scale {
        log(lo, hi)
    } else {
        linear(lo, hi, integer)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn labels(a: &Axis) -> Vec<String> {
        a.major.iter().map(|t| t.label.clone()).collect()
    }

    #[test]
    fn linear_ticks_have_no_trailing_zero_decimals() {
        let a = linear(0.0, 10000.0, false);
        assert_eq!(labels(&a), ["0", "2000", "4000", "6000", "8000", "10000"]);
        assert_eq!((a.lo, a.hi), (0.0, 10000.0));
        let a = linear(35.0, 36.0, false);
        assert_eq!(labels(&a), ["35", "35.2", "35.4", "35.6", "35.8", "36"]);
        let a = linear(-1.3, 0.7, false);
        assert_eq!(
            labels(&a),
            [
                "-1.4", "-1.2", "-1", "-0.8", "-0.6", "-0.4", "-0.2", "0", "0.2", "0.4", "0.6",
                "0.8"
            ]
        );
        let a = linear(0.0, 0.96, false);
        assert_eq!(labels(&a), ["0", "0.2", "0.4", "0.6", "0.8", "1"]);
        let a = linear(0.0, 3.0, true);
        assert_eq!(labels(&a), ["0", "1", "2", "3"]);
        let a = linear(0.0, 2.5e6, false);
        assert_eq!(labels(&a)[1], "0.5×10⁶");
        let a = linear(0.0, 2e-4, false);
        assert_eq!(labels(&a)[1..3], ["0.2×10⁻⁴", "0.4×10⁻⁴"]);
        // A constant: a small range around it, still clean.
        assert_eq!(
            labels(&linear(5.0, 5.0, false)),
            ["4.7", "4.8", "4.9", "5", "5.1", "5.2", "5.3"]
        );
    }

    #[test]
    fn log_ticks_are_powers_of_ten() {
        let a = log(1e-5, 1e5);
        assert_eq!(
            labels(&a),
            [
                "10⁻⁵", "10⁻⁴", "10⁻³", "10⁻²", "10⁻¹", "10⁰", "10¹", "10²", "10³", "10⁴", "10⁵"
            ]
        );
        assert_eq!((a.lo, a.hi), (-5.0, 5.0));
        assert!(a.minor.is_empty());
        assert_eq!(log(1e-3, 1e3).minor.len(), 48);
        // Three decades or fewer: the 2 and 5 are labelled too, plainly when short.
        let a = log(0.3, 40.0);
        assert_eq!(labels(&a), ["0.2", "0.5", "1", "2", "5", "10", "20", "50"]);
        assert_eq!((a.lo, a.hi), (0.2f64.log10(), 50f64.log10()));
        let a = log(3e-6, 2e-4);
        assert_eq!(labels(&a)[..3], ["2×10⁻⁶", "5×10⁻⁶", "10⁻⁵"]);
        // Within a decade: 1-2-5 ticks of the range.
        let a = log(1100.0, 7300.0);
        assert_eq!(
            labels(&a),
            ["1000", "2000", "3000", "4000", "5000", "6000", "7000", "8000"]
        );
        assert!(a.lo <= 1100f64.log10() && a.hi >= 7300f64.log10());
        // Many decades: every other one labelled, the others a grid line.
        let a = log(1e-7, 1e5);
        assert_eq!(
            labels(&a),
            ["10⁻⁷", "10⁻⁵", "10⁻³", "10⁻¹", "10¹", "10³", "10⁵"]
        );
        assert_eq!(a.minor, [-6.0, -4.0, -2.0, 0.0, 2.0, 4.0]);
        for l in labels(&log(1e-30, 1e30)) {
            assert!(parse_label(&l).is_some(), "{l}");
        }
    }

    #[test]
    fn labels_parse_back() {
        assert_eq!(parse_label("10⁻⁵"), Some(1e-5));
        assert_eq!(parse_label("2×10³"), Some(2000.0));
        assert_eq!(parse_label("35.2"), Some(35.2));
        assert_eq!(parse_label("10"), Some(10.0));
        assert_eq!(parse_label("x"), None);
        assert_eq!(parse_label("10x"), None);
    }
}
