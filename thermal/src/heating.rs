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

/// How the plate meets the flow.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Attitude {
    /// Held at a fixed angle of attack (broadside at pi/2, the paper's): the windward face
    /// takes the whole flux.
    #[default]
    Broadside,
    /// Tumbling fast through uniformly random orientations: the orientation-averaged projected
    /// area A/2, shared equally by both faces.
    Tumbling,
}

impl std::str::FromStr for Attitude {
    type Err = crate::UnknownKeyword;
    /// "broadside" or "tumbling" (case-insensitive); the error says what is allowed.
    fn from_str(s: &str) -> Result<Attitude, crate::UnknownKeyword> {
        match s.trim().to_ascii_lowercase().as_str() {
            "broadside" => Ok(Attitude::Broadside),
            "tumbling" => Ok(Attitude::Tumbling),
            _ => Err(crate::UnknownKeyword {
                allowed: r#""broadside" or "tumbling""#,
            }),
        }
    }
}

impl std::fmt::Display for Attitude {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Attitude::Broadside => "broadside",
            Attitude::Tumbling => "tumbling",
        })
    }
}

/// Mean projected area of a thin two-sided plate over uniformly random orientations, as a
/// fraction of its face area: 1/2. Cauchy's surface-area formula gives S/4 for any convex body
/// (S = 2A for the plate's two faces); directly, the mean of |cos(beta)| over the sphere is
/// (1/4 pi) int_0^2pi int_0^pi |cos b| sin b db dphi = 1/2 (checked by quadrature in a test).
pub const TUMBLING_PROJECTED_AREA_FRACTION: f64 = 0.5;

/// Factor on the broadside aerodynamic flux per unit plate area: sin(angle of attack) for a
/// held plate (the projected area A sin(theta) that intercepts the flow; 1 exactly at pi/2,
/// since `FRAC_PI_2.sin() == 1.0` in f64), 1/2 for a tumbling one.
pub fn incidence_factor(attitude: Attitude, angle_of_attack_rad: f64) -> f64 {
    match attitude {
        Attitude::Broadside if angle_of_attack_rad == std::f64::consts::FRAC_PI_2 => 1.0,
        Attitude::Broadside => angle_of_attack_rad.sin(),
        Attitude::Tumbling => TUMBLING_PROJECTED_AREA_FRACTION,
    }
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

    #[test]
    fn broadside_incidence_is_exactly_one() {
        assert_eq!(std::f64::consts::FRAC_PI_2.sin(), 1.0);
        assert_eq!(
            incidence_factor(Attitude::Broadside, std::f64::consts::FRAC_PI_2),
            1.0
        );
        let f30 = incidence_factor(Attitude::Broadside, 30f64.to_radians());
        assert!((f30 - 0.5).abs() < 1e-15, "{f30}");
        assert_eq!(incidence_factor(Attitude::Broadside, 0.0), 0.0);
    }

    #[test]
    fn tumbling_factor_is_the_mean_projected_area_of_a_two_sided_plate() {
        // Quadrature over the unit sphere of the projected area |n . u| of a plate with unit
        // normal n = z, for flow directions u: midpoint rule in (polar angle, azimuth). The
        // integrand does not depend on the azimuth, but the 2-D rule is kept to check the
        // normalisation by the sphere's 4 pi.
        let (nb, np) = (4000, 64);
        let (db, dp) = (
            std::f64::consts::PI / nb as f64,
            2.0 * std::f64::consts::PI / np as f64,
        );
        let mut sum = 0.0;
        let mut area = 0.0;
        for i in 0..nb {
            let b = (i as f64 + 0.5) * db;
            for j in 0..np {
                let phi = (j as f64 + 0.5) * dp;
                let u = [b.sin() * phi.cos(), b.sin() * phi.sin(), b.cos()];
                let w = b.sin() * db * dp;
                sum += u[2].abs() * w;
                area += w;
            }
        }
        let mean = sum / area;
        assert!((area / (4.0 * std::f64::consts::PI) - 1.0).abs() < 1e-6);
        assert!(
            (mean - TUMBLING_PROJECTED_AREA_FRACTION).abs() < 1e-6,
            "quadrature {mean}"
        );
        assert_eq!(incidence_factor(Attitude::Tumbling, 0.3), 0.5);
    }
}
