//! Numbers in messages and tables: plain notation, trailing zeros dropped.

use crate::progress::significant;

/// `x` with at most `digits` significant digits in plain notation, without trailing zeros:
/// 5, 1.5708, -90, 0.00025, 248467.
pub fn plain(x: f64, digits: usize) -> String {
    let s = significant(x, digits);
    let s = if s.contains('.') && x.is_finite() {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    };
    if s == "-0" {
        "0".into()
    } else {
        s
    }
}

/// The fewest significant digits, from 6 up to 17, that tell `x` from every `other`
/// (e.g. a value just past a bound: 1.5708 against 1.5707963).
pub fn digits_to_tell(x: f64, others: &[f64]) -> usize {
    (6..=17)
        .find(|&d| others.iter().all(|&o| o == x || plain(x, d) != plain(o, d)))
        .unwrap_or(17)
}

#[cfg(test)]
mod tests {
    use super::*;

    // 1.5708 is the user's rounding of pi/2, on purpose.
    #[allow(clippy::approx_constant)]
    #[test]
    fn plain_numbers_drop_trailing_zeros() {
        assert_eq!(plain(5.0, 6), "5");
        assert_eq!(plain(std::f64::consts::FRAC_PI_2, 6), "1.5708");
        assert_eq!(plain(-90.0, 6), "-90");
        assert_eq!(plain(0.00025, 6), "0.00025");
        assert_eq!(plain(248467.3, 6), "248467");
        assert_eq!(plain(1240.0, 3), "1240");
        assert_eq!(plain(0.0, 6), "0");
        assert_eq!(plain(-1e-20, 3), "-0.00000000000000000001");
        assert_eq!(digits_to_tell(1.5708, &[std::f64::consts::FRAC_PI_2]), 7);
        assert_eq!(digits_to_tell(5.0, &[1.5707963]), 6);
    }
}
