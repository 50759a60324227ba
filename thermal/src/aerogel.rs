//! Solid + gas conductivity of the silica aerogel, constant or depending on the pore gas's
//! pressure (rarefied gas in nanometre pores, the Knudsen effect).
//!
//! The gaseous part of a porous insulation falls with the pressure once the gas's mean free
//! path grows past the pore size: k_gas(p) = Pi k_g0 / (1 + 2 beta Kn_pore) (Zeng, Hunt and
//! Greif, J. Heat Transfer 117:758, 1995; Hummer et al., Thermochim. Acta 218:269, 1993; the
//! Kaganer form). Kn_pore = lambda / delta is inversely proportional to the pressure, so
//! k_gas(p) = k_gas,inf / (1 + p_half / p) = k_gas,inf p / (p + p_half): half the free-gas
//! value at p = p_half. The solid part k_solid does not depend on the pressure.
//!
//! PHYSICS.md section 2 gives two published points (solid + gas, no radiation): 9.3 mW/(m K) at
//! 1 atm and 3.2 mW/(m K) at 0.1 atm (ASME J. Heat Transfer 137(8) 081601, 2015). The form has
//! three constants, so one is fixed from first principles: k_gas,inf = Pi k_g0, the free-gas
//! conductivity of air at 300 K (k_g0 = 26.3 mW/(m K), Incropera and DeWitt Table A.4) times the
//! porosity Pi = 1 - 100/2200 of a 100 kg/m^3 aerogel on a 2200 kg/m^3 amorphous-silica
//! skeleton. k_solid and p_half then follow from the two points in closed form
//! ([`KnudsenFit::published`]): p_half = 2.60e5 Pa (2.6 atm), k_solid = 2.26 mW/(m K).

use serde::{Deserialize, Serialize};

/// One standard atmosphere, Pa.
pub const ATM_PA: f64 = 101_325.0;
/// Published solid + gas conductivity at 1 atm, W/(m K) (PHYSICS.md section 2).
pub const K_AT_1_ATM_W_MK: f64 = 9.3e-3;
/// Published solid + gas conductivity at 0.1 atm, W/(m K) (PHYSICS.md section 2).
pub const K_AT_01_ATM_W_MK: f64 = 3.2e-3;
/// Free-gas conductivity of air at 300 K, W/(m K) (Incropera and DeWitt, Table A.4).
pub const FREE_GAS_CONDUCTIVITY_W_MK: f64 = 0.0263;
/// Skeletal density of amorphous silica, kg/m^3.
pub const SILICA_SKELETON_DENSITY_KG_M3: f64 = 2200.0;
/// Bulk density of the aerogel the published points belong to, kg/m^3 (PHYSICS.md: ~100).
pub const REFERENCE_AEROGEL_DENSITY_KG_M3: f64 = 100.0;

/// How the aerogel's solid + gas conductivity is obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum AerogelConductivityModel {
    /// The constant `aerogel_conductivity_W_mK` (the 1-atm value by default).
    #[default]
    Constant,
    /// [`KnudsenFit::published`] at the `pressure_Pa` input.
    Pressure,
}

impl std::str::FromStr for AerogelConductivityModel {
    type Err = crate::UnknownKeyword;
    /// "constant" or "pressure" (case-insensitive); the error says what is allowed.
    fn from_str(s: &str) -> Result<Self, crate::UnknownKeyword> {
        match s.trim().to_ascii_lowercase().as_str() {
            "constant" => Ok(AerogelConductivityModel::Constant),
            "pressure" => Ok(AerogelConductivityModel::Pressure),
            _ => Err(crate::UnknownKeyword {
                allowed: r#""constant" or "pressure""#,
            }),
        }
    }
}

impl std::fmt::Display for AerogelConductivityModel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            AerogelConductivityModel::Constant => "constant",
            AerogelConductivityModel::Pressure => "pressure",
        })
    }
}

/// k(p) = k_solid + k_gas_inf p / (p + p_half), W/(m K).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KnudsenFit {
    /// Solid conduction (the p -> 0 limit), W/(m K).
    pub k_solid_W_mK: f64,
    /// Gas part at p >> p_half (porosity times the free-gas conductivity), W/(m K).
    pub k_gas_inf_W_mK: f64,
    /// Pressure at which the gas part is half its free value, Pa.
    pub p_half_Pa: f64,
}

impl KnudsenFit {
    /// The fit through two points (p1, k1), (p2, k2), p1 > p2 > 0, k1 > k2, for a given
    /// k_gas_inf. k1 - k2 = A (p1/(p1+x) - p2/(p2+x)) with x = p_half is the quadratic
    /// D x^2 + (D (p1 + p2) - (p1 - p2)) x + D p1 p2 = 0, D = (k1 - k2)/A. Its roots multiply
    /// to p1 p2; the smaller gives k_solid < 0 for the published points, so the larger is taken.
    /// `None` when no root gives k_solid > 0.
    pub fn through(p1: f64, k1: f64, p2: f64, k2: f64, k_gas_inf: f64) -> Option<KnudsenFit> {
        let d = (k1 - k2) / k_gas_inf;
        let b = d * (p1 + p2) - (p1 - p2);
        let disc = b * b - 4.0 * d * d * p1 * p2;
        if !(d > 0.0 && disc >= 0.0) {
            return None;
        }
        let x = (-b + disc.sqrt()) / (2.0 * d);
        let fit = KnudsenFit {
            k_solid_W_mK: k1 - k_gas_inf * p1 / (p1 + x),
            k_gas_inf_W_mK: k_gas_inf,
            p_half_Pa: x,
        };
        (fit.k_solid_W_mK > 0.0 && x > 0.0).then_some(fit)
    }

    /// The fit through the two published points (see the module documentation).
    pub fn published() -> KnudsenFit {
        let porosity = 1.0 - REFERENCE_AEROGEL_DENSITY_KG_M3 / SILICA_SKELETON_DENSITY_KG_M3;
        KnudsenFit::through(
            ATM_PA,
            K_AT_1_ATM_W_MK,
            0.1 * ATM_PA,
            K_AT_01_ATM_W_MK,
            porosity * FREE_GAS_CONDUCTIVITY_W_MK,
        )
        .expect("the published aerogel points have a fit with k_solid > 0")
    }

    /// Solid + gas conductivity at pressure `p_Pa` (>= 0; finite at 0: k_solid), W/(m K).
    pub fn conductivity_W_mK(&self, p_Pa: f64) -> f64 {
        self.k_solid_W_mK + self.k_gas_inf_W_mK * p_Pa / (p_Pa + self.p_half_Pa)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fit_reproduces_both_published_points_and_the_vacuum_limit() {
        let fit = KnudsenFit::published();
        let k1 = fit.conductivity_W_mK(ATM_PA);
        let k01 = fit.conductivity_W_mK(0.1 * ATM_PA);
        assert!((k1 / 9.3e-3 - 1.0).abs() < 1e-12, "k(1 atm) = {k1}");
        assert!((k01 / 3.2e-3 - 1.0).abs() < 1e-12, "k(0.1 atm) = {k01}");
        // p -> 0: the solid part alone, finite at p = 0 exactly.
        let k0 = fit.conductivity_W_mK(0.0);
        assert!(k0.is_finite());
        assert_eq!(k0, fit.k_solid_W_mK);
        assert!((fit.conductivity_W_mK(1e-9) - k0).abs() < 1e-15);
        // p -> inf: solid + porosity times the free gas.
        let kinf = fit.conductivity_W_mK(1e18);
        assert!((kinf - (fit.k_solid_W_mK + fit.k_gas_inf_W_mK)).abs() < 1e-12);
        // Physical values: a solid part of a few mW/(m K), and p_half of order bar (pores of
        // some 10-100 nm against the 68 nm mean free path of air at 1 atm).
        assert!(
            fit.k_solid_W_mK > 1e-3 && fit.k_solid_W_mK < 3.2e-3,
            "{fit:?}"
        );
        assert!(fit.p_half_Pa > 1e4 && fit.p_half_Pa < 1e6, "{fit:?}");
        assert!(
            (fit.k_gas_inf_W_mK - (1.0 - 100.0 / 2200.0) * 0.0263).abs() < 1e-15,
            "{fit:?}"
        );
        // Monotone in p.
        let mut last = 0.0;
        for e in -3..8 {
            let k = fit.conductivity_W_mK(10f64.powi(e));
            assert!(k > last);
            last = k;
        }
    }

    #[test]
    fn the_other_root_is_unphysical() {
        // Both roots of the quadratic pass through the two points; their product is p1 p2.
        let fit = KnudsenFit::published();
        let (p1, p2) = (ATM_PA, 0.1 * ATM_PA);
        let x2 = p1 * p2 / fit.p_half_Pa;
        let a = fit.k_gas_inf_W_mK;
        let ks1 = K_AT_1_ATM_W_MK - a * p1 / (p1 + x2);
        let ks2 = K_AT_01_ATM_W_MK - a * p2 / (p2 + x2);
        assert!((ks1 - ks2).abs() < 1e-15, "{ks1} {ks2}");
        assert!(ks1 < 0.0, "{ks1}");
        // No fit when the points cannot be reached with this gas part.
        assert!(KnudsenFit::through(p1, 9.3e-3, p2, 3.2e-3, 1e-3).is_none());
    }
}
