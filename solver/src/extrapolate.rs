//! First-order extrapolation of a co-simulation input over a communication step, from its
//! value and the first derivative the master gave (`fmi2SetRealInputDerivatives`). Shared by
//! the thermal and power models (aem-thermal, aem-power).
//!
//! A positive quantity (a density, a temperature, a Knudsen number) is extrapolated
//! geometrically, `u exp(dt u'/u)`: the same first derivative as the linear rule, exact
//! through an exponential atmosphere, and never <= 0. A signed one (a speed) linearly. Both
//! are bounded: beyond a factor e (or half the value) within one step the first derivative
//! says little about the input (an entry pulse peaks and turns), so the extrapolation stops
//! there instead of running away.

/// The largest change of ln(u) of a positive quantity.
pub const MAX_LOG_CHANGE: f64 = 1.0;
/// The largest relative change of a signed quantity (it is never reversed).
pub const MAX_RELATIVE_CHANGE: f64 = 0.5;

/// `u` (>= 0) extrapolated by `dt` with the rate `du`: `u exp(clamp(dt du/u))`; from u = 0,
/// linearly and not below 0. Without a rate, exactly `u`.
pub fn positive(u: f64, du: f64, dt: f64) -> f64 {
    if du == 0.0 {
        u
    } else if u > 0.0 {
        u * (dt * du / u).clamp(-MAX_LOG_CHANGE, MAX_LOG_CHANGE).exp()
    } else {
        (u + du * dt).max(0.0)
    }
}

/// `u` extrapolated linearly by `dt` with the rate `du`, the change bounded by
/// [`MAX_RELATIVE_CHANGE`] of |u|. Without a rate, exactly `u`.
pub fn signed(u: f64, du: f64, dt: f64) -> f64 {
    if du == 0.0 {
        return u;
    }
    let bound = MAX_RELATIVE_CHANGE * u.abs();
    u + (du * dt).clamp(-bound, bound)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_for_exponentials_bounded_and_identity_without_a_rate() {
        // rho = exp(t / 10): from t = 0 with rho' = 0.1, 2 s later exp(0.2).
        assert!((positive(1.0, 0.1, 2.0) / 0.2f64.exp() - 1.0).abs() < 1e-15);
        // The same first derivative as the linear rule.
        let h = 1e-6;
        assert!(((positive(3.0, -0.7, h) - 3.0) / h + 0.7).abs() < 1e-6);
        // Bounded at a factor e, never <= 0; from 0 linear.
        assert_eq!(positive(2.0, 100.0, 1.0), 2.0 * 1f64.exp());
        assert_eq!(positive(2.0, -100.0, 1.0), 2.0 * (-1f64).exp());
        assert_eq!(positive(0.0, -1.0, 1.0), 0.0);
        assert_eq!(positive(0.0, 2.0, 0.5), 1.0);
        assert_eq!(positive(5.0, 0.0, 1e9), 5.0);
        // Signed: linear, bounded at half the value, never reversed.
        assert_eq!(signed(10.0, -2.0, 1.5), 7.0);
        assert_eq!(signed(10.0, -100.0, 1.0), 5.0);
        assert_eq!(signed(-4.0, 100.0, 1.0), -2.0);
        assert_eq!(signed(3.0, 0.0, 1e9), 3.0);
    }
}
