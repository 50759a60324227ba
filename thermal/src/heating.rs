//! Aerodynamic heating by flow regime and low-speed convective exchange.

use serde::{Deserialize, Serialize};

/// Knudsen number above which the flow is free molecular.
pub const KN_FREE_MOLECULAR: f64 = 10.0;
/// Knudsen number below which the flow is continuum.
pub const KN_CONTINUUM: f64 = 0.1;

/// Flow regime by Knudsen number.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum FlowRegime {
    /// Kn > 10.
    FreeMolecular,
    /// 0.1 <= Kn <= 10.
    Transitional,
    /// Kn < 0.1.
    Continuum,
}

impl FlowRegime {
    /// 0 free molecular, 1 transitional, 2 continuum.
    pub fn code(self) -> i32 {
        match self {
            FlowRegime::FreeMolecular => 0,
            FlowRegime::Transitional => 1,
            FlowRegime::Continuum => 2,
        }
    }

    pub fn from_knudsen(kn: f64) -> FlowRegime {
        if kn > KN_FREE_MOLECULAR {
            FlowRegime::FreeMolecular
        } else if kn < KN_CONTINUUM {
            FlowRegime::Continuum
        } else {
            FlowRegime::Transitional
        }
    }
}

/// Free-molecular heat flux 1/2 alpha rho |v|^3, W/m^2.
pub fn free_molecular_flux(alpha: f64, density: f64, velocity: f64) -> f64 {
    0.5 * alpha * density * velocity.abs().powi(3)
}

/// Sutton-Graves stagnation-point flux k sqrt(rho / R_n) |v|^3, W/m^2.
pub fn sutton_graves_flux(k: f64, density: f64, nose_radius: f64, velocity: f64) -> f64 {
    k * (density / nose_radius).sqrt() * velocity.abs().powi(3)
}

/// Matting's bridging function q_c (1 - exp(-q_fm / q_c)) (Matting 1971).
pub fn matting_bridge(q_fm: f64, q_c: f64) -> f64 {
    // q_c = 0 only when rho = 0 or v = 0, where q_fm = 0 too.
    if q_c <= 0.0 {
        return 0.0;
    }
    -q_c * (-q_fm / q_c).exp_m1()
}

/// 3x^2 - 2x^3 on [0, 1], clamped outside.
pub fn smoothstep(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

/// Weight of the continuum convective exchange: 1 for Kn <= 0.1, 0 for Kn >= 10, smoothstep in
/// log10(Kn) between.
pub fn continuum_weight(kn: f64) -> f64 {
    smoothstep((1.0 - kn.log10()) / 2.0)
}

/// Aerodynamic heat flux (W/m^2) and its regime.
///
/// Free molecular (Kn > 10): q_fm. Continuum (Kn < 0.1): q_c. Transitional: Matting's bridge
/// q_M = q_c (1 - exp(-q_fm/q_c)). With `smooth_edges`, the transitional value is blended towards
/// the pure limits near the regime edges so that q is continuous in Kn:
/// q = q_M + w_hi (q_fm - q_M) + w_lo (q_c - q_M), w_hi = smoothstep(log10 Kn) (from Kn = 1 to 10),
/// w_lo = smoothstep(-log10 Kn) (from Kn = 1 down to 0.1).
pub fn aerodynamic_flux(kn: f64, q_fm: f64, q_c: f64, smooth_edges: bool) -> (f64, FlowRegime) {
    let regime = FlowRegime::from_knudsen(kn);
    let q = match regime {
        FlowRegime::FreeMolecular => q_fm,
        FlowRegime::Continuum => q_c,
        FlowRegime::Transitional => {
            let q_m = matting_bridge(q_fm, q_c);
            if smooth_edges {
                let s = kn.log10();
                let w_hi = smoothstep(s);
                let w_lo = smoothstep(-s);
                q_m + w_hi * (q_fm - q_m) + w_lo * (q_c - q_m)
            } else {
                q_m
            }
        }
    };
    (q, regime)
}

/// Laminar flat-plate Nusselt number with a still-gas conduction floor:
/// Nu = Nu_min + 0.664 Re^0.5 Pr^(1/3).
pub fn flat_plate_nusselt(reynolds: f64, prandtl: f64, nu_min: f64) -> f64 {
    nu_min + 0.664 * reynolds.max(0.0).sqrt() * prandtl.cbrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matting_limits() {
        // q_fm << q_c: free-molecular limit.
        assert!((matting_bridge(1.0, 1e6) - 1.0).abs() < 1e-6);
        // q_fm >> q_c: continuum limit.
        assert!((matting_bridge(1e6, 1.0) - 1.0).abs() < 1e-12);
        assert_eq!(matting_bridge(0.0, 0.0), 0.0);
    }

    #[test]
    fn flux_is_continuous_across_regime_edges() {
        let (q_fm, q_c) = (3.0e4, 2.0e4);
        for &edge in &[KN_FREE_MOLECULAR, KN_CONTINUUM] {
            let (a, _) = aerodynamic_flux(edge * (1.0 + 1e-9), q_fm, q_c, true);
            let (b, _) = aerodynamic_flux(edge * (1.0 - 1e-9), q_fm, q_c, true);
            assert!((a - b).abs() < 1e-4, "edge {edge}: {a} vs {b}");
        }
        // Strict mode has a jump at the edges (documented).
        let (a, _) = aerodynamic_flux(10.0 * (1.0 + 1e-9), q_fm, q_c, false);
        let (b, _) = aerodynamic_flux(10.0 * (1.0 - 1e-9), q_fm, q_c, false);
        assert!((a - b).abs() > 1.0);
        // At Kn = 1 the blend is pure Matting.
        let (m, r) = aerodynamic_flux(1.0, q_fm, q_c, true);
        assert_eq!(r, FlowRegime::Transitional);
        assert!((m - matting_bridge(q_fm, q_c)).abs() < 1e-9);
        assert!(
            (continuum_weight(0.1) - 1.0).abs() < 1e-12 && continuum_weight(10.0).abs() < 1e-12
        );
    }
}
