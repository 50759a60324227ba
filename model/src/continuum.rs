//! Continuum-flow drag of a flat plate that depends on the flow (the `continuum_drag = "disc"`
//! option), and the gas viscosity of the Reynolds number.
//!
//! - **Viscosity**: Sutherland's law `μ = μ_ref (T/T_ref)^1.5 (T_ref + S)/(T + S)` with the
//!   constants of the thermal crate (`thermal/src/gas.rs`; White, *Viscous Fluid Flow*,
//!   Tables 1-2 and 1-3): CO2 μ_ref = 1.370e-5 Pa s at 273 K, S = 222 K; air μ_ref = 1.716e-5
//!   Pa s at 273.15 K, S = 110.4 K.
//! - **Subsonic**: the broadside-disc correlation of Clift, Grace and Weber, *Bubbles, Drops,
//!   and Particles* (Academic Press 1978), Chapter 6 (discs falling broadside), with Re on the
//!   diameter (here: the plate's characteristic length):
//!   - Re ≤ 0.01: `C_D = 64/(π Re) (1 + Re/(2π))` (Oberbeck's Stokes drag with Oseen's
//!     correction);
//!   - 0.01 < Re ≤ 1.5: `C_D = 64/(π Re) (1 + 10^x)`, `x = −0.883 + 0.906 log10 Re −
//!     0.025 (log10 Re)²`;
//!   - 1.5 < Re ≤ 133: `C_D = 64/(π Re) (1 + 0.138 Re^0.792)`;
//!   - Re > 133: `C_D = 1.17`.
//! - **Supersonic**: modified Newtonian, `C_p = C_p,max sin²α` on the face, with `C_p,max`
//!   the stagnation-pressure coefficient behind a normal shock (Rayleigh's pitot formula;
//!   Anderson, *Hypersonic and High-Temperature Gas Dynamics*, §3.3):
//!   `C_p,max = 2/(γM²) (p₀₂/p₁ − 1)`, `p₀₂/p₁ = [(γ+1)²M² / (4γM² − 2(γ−1))]^(γ/(γ−1)) ·
//!   (1 − γ + 2γM²)/(γ+1)`; it tends to 2 as M → ∞ and γ → 1. Below Mach 1 (inside the
//!   bridge only) the same coefficient is the isentropic one, `p₀/p = (1 + (γ−1)M²/2)^(γ/(γ−1))`,
//!   which joins the shock formula at M = 1 in value.
//! - **Bridge across Mach 1**: `C = C_sub + (C_sup − C_sub) S(x)`, `x = (M − 0.8)/0.4`
//!   clamped to [0, 1], `S(x) = 3x² − 2x³` (smoothstep: continuous in value and slope): the
//!   subsonic correlation up to M = 0.8, the Newtonian value from M = 1.2.
//!
//! At an angle of attack α (the plate broadside at α = 90°) the subsonic value acts on the
//! projected area (`C_D = C_D,disc sin α`, no lift: the paper's continuum C_L = 0), the
//! Newtonian pressure is projected on the drag and lift directions (`C_D = C_p,max sin³α`,
//! `C_L = C_p,max sin²α cos α`). For a tumbling plate both are averaged over orientations
//! ([`crate::attitude`]): ⟨sin α⟩ = 1/2 (the mean projected area A/2 of a thin plate, Cauchy's
//! S/4 with S = 2A), ⟨sin³α⟩ = 1/4, and no lift.

use serde::{Deserialize, Serialize};

use crate::attitude::{Attitude, MEAN_SIN, MEAN_SIN_CUBED};

/// The continuum drag model of a flat plate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ContinuumDrag {
    /// The paper's constant `cd_continuum` (1.28), C_L = 0, at any angle of attack.
    #[default]
    Constant,
    /// The broadside-disc correlation in Re (subsonic), modified Newtonian (supersonic) and
    /// the smooth bridge across Mach 1 (module documentation).
    Disc,
}

/// Sutherland viscosity of a planet's gas.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GasViscosity {
    /// Carbon dioxide (Venus, Mars).
    Co2,
    /// Air (Earth).
    Air,
}

impl GasViscosity {
    /// The gas of a planet: CO2 for "venus", air for "earth"; for any other planet the one
    /// nearer in molar mass to the table's gas constant `gas_constant_J_kgK` (CO2 44 g/mol:
    /// R = 189 J/(kg K); air 29 g/mol: R = 287 J/(kg K); the boundary is their mean 238).
    #[allow(non_snake_case)]
    pub fn of_planet(name: &str, gas_constant_J_kgK: f64) -> GasViscosity {
        match name {
            "venus" => GasViscosity::Co2,
            "earth" => GasViscosity::Air,
            _ if gas_constant_J_kgK < 238.0 => GasViscosity::Co2,
            _ => GasViscosity::Air,
        }
    }

    /// Sutherland constants (μ_ref [Pa s], T_ref [K], S [K]), as in `thermal/src/gas.rs`.
    pub fn sutherland(self) -> (f64, f64, f64) {
        match self {
            GasViscosity::Co2 => (1.370e-5, 273.0, 222.0),
            GasViscosity::Air => (1.716e-5, 273.15, 110.4),
        }
    }

    /// Dynamic viscosity at `temperature_K` [Pa s].
    #[allow(non_snake_case)]
    pub fn viscosity_Pa_s(self, temperature_K: f64) -> f64 {
        let (mu_ref, t_ref, s) = self.sutherland();
        let t = temperature_K;
        mu_ref * (t / t_ref).powf(1.5) * (t_ref + s) / (t + s)
    }
}

/// Reynolds number ρ v L / μ.
#[inline]
#[allow(non_snake_case)]
pub fn reynolds(rho_kg_m3: f64, speed_m_s: f64, length_m: f64, viscosity_Pa_s: f64) -> f64 {
    rho_kg_m3 * speed_m_s * length_m / viscosity_Pa_s
}

/// The broadside-disc C_D of Clift, Grace and Weber (1978) at Reynolds number `re` (> 0;
/// module documentation). A Reynolds number ≤ 0 (at rest) gives +∞.
pub fn disc_drag_coefficient(re: f64) -> f64 {
    use std::f64::consts::PI;
    if re > 133.0 {
        return 1.17;
    }
    let stokes = 64.0 / (PI * re);
    if re > 1.5 {
        stokes * (1.0 + 0.138 * re.powf(0.792))
    } else if re > 0.01 {
        let l = re.log10();
        stokes * (1.0 + 10f64.powf(-0.883 + 0.906 * l - 0.025 * l * l))
    } else {
        stokes * (1.0 + re / (2.0 * PI))
    }
}

/// The stagnation-pressure coefficient `C_p,max` at Mach `mach` for the ratio of specific heats
/// `gamma`: behind a normal shock for M ≥ 1 (Rayleigh's pitot formula), isentropic below.
pub fn stagnation_pressure_coefficient(mach: f64, gamma: f64) -> f64 {
    let m2 = mach * mach;
    let e = gamma / (gamma - 1.0);
    let ratio = if mach >= 1.0 {
        let a = (gamma + 1.0).powi(2) * m2 / (4.0 * gamma * m2 - 2.0 * (gamma - 1.0));
        a.powf(e) * (1.0 - gamma + 2.0 * gamma * m2) / (gamma + 1.0)
    } else {
        (1.0 + 0.5 * (gamma - 1.0) * m2).powf(e)
    };
    2.0 / (gamma * m2) * (ratio - 1.0)
}

/// The Newtonian limit of [`stagnation_pressure_coefficient`] as M → ∞:
/// `[(γ+1)²/(4γ)]^(γ/(γ−1)) · 4/(γ+1)` (1.839 for γ = 1.4; 2 as γ → 1).
pub fn newtonian_limit(gamma: f64) -> f64 {
    ((gamma + 1.0).powi(2) / (4.0 * gamma)).powf(gamma / (gamma - 1.0)) * 4.0 / (gamma + 1.0)
}

/// Mach numbers where the bridge starts and ends.
pub const BRIDGE_MACH: (f64, f64) = (0.8, 1.2);

/// The weight of the supersonic value in the bridge across Mach 1 (0 below M = 0.8, 1 above
/// M = 1.2, smoothstep between).
pub fn supersonic_weight(mach: f64) -> f64 {
    let x = ((mach - BRIDGE_MACH.0) / (BRIDGE_MACH.1 - BRIDGE_MACH.0)).clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

/// The flow seen by the continuum model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContinuumFlow {
    pub reynolds: f64,
    pub mach: f64,
    /// Ratio of specific heats of the gas.
    pub gamma: f64,
}

/// Continuum (C_D, C_L) of the flat plate for the `"disc"` model at angle of attack
/// `angle_of_attack_rad` (broadside attitude) or averaged over orientations (tumbling).
pub fn disc_coefficients(
    flow: &ContinuumFlow,
    attitude: Attitude,
    angle_of_attack_rad: f64,
) -> (f64, f64) {
    let w = supersonic_weight(flow.mach);
    let cd_disc = if w < 1.0 {
        disc_drag_coefficient(flow.reynolds)
    } else {
        0.0
    };
    let cp = if w > 0.0 {
        stagnation_pressure_coefficient(flow.mach, flow.gamma)
    } else {
        0.0
    };
    let ((cd_sub, cl_sub), (cd_sup, cl_sup)) = match attitude {
        Attitude::Broadside => {
            let (s, c) = angle_of_attack_rad.sin_cos();
            ((cd_disc * s, 0.0), (cp * s * s * s, cp * s * s * c))
        }
        Attitude::Tumbling => ((cd_disc * MEAN_SIN, 0.0), (cp * MEAN_SIN_CUBED, 0.0)),
    };
    if w <= 0.0 {
        (cd_sub, cl_sub)
    } else if w >= 1.0 {
        (cd_sup, cl_sup)
    } else {
        (
            cd_sub + (cd_sup - cd_sub) * w,
            cl_sub + (cl_sup - cl_sub) * w,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, PI};

    fn rel(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }

    #[test]
    fn disc_correlation_published_points_and_limits() {
        // Oberbeck's Stokes drag of a broadside disc, F = 8 μ U d: C_D = 64/(π Re), with
        // Oseen's first correction (1 + Re/(2π)).
        for re in [1e-6, 1e-4, 1e-3] {
            let want = 64.0 / (PI * re) * (1.0 + re / (2.0 * PI));
            assert!(rel(disc_drag_coefficient(re), want) < 1e-15, "Re = {re}");
        }
        // The branches of Clift, Grace and Weber join at their boundaries: Re = 0.01 (1.2e-5),
        // 1.5 (0.13 %), and 133 reaches the 1.17 of high Reynolds numbers (to 0.02 %).
        let f = |re: f64, l: f64| 64.0 / (PI * re) * (1.0 + 10f64.powf(l));
        let x = |re: f64| {
            let l = f64::log10(re);
            -0.883 + 0.906 * l - 0.025 * l * l
        };
        assert!(rel(disc_drag_coefficient(0.02), f(0.02, x(0.02))) < 1e-15);
        assert!(
            rel(
                disc_drag_coefficient(0.010_000_1),
                disc_drag_coefficient(0.01)
            ) < 2e-5
        );
        assert!(rel(disc_drag_coefficient(1.500_001), disc_drag_coefficient(1.5)) < 2e-3);
        assert!(rel(disc_drag_coefficient(133.0), 1.17) < 3e-4);
        assert_eq!(disc_drag_coefficient(133.000_1), 1.17);
        assert_eq!(disc_drag_coefficient(1e5), 1.17);
        // Values of the correlation by hand: Re = 1: 64/π (1 + 10^-0.883) = 23.039; Re = 10:
        // 6.4/π (1 + 0.138·10^0.792) = 3.7786; Re = 100: 0.64/π (1 + 0.138·100^0.792) = 1.2824.
        assert!(rel(disc_drag_coefficient(1.0), 23.0389) < 1e-5);
        assert!(rel(disc_drag_coefficient(10.0), 3.7786) < 1e-4);
        assert!(rel(disc_drag_coefficient(100.0), 1.2824) < 1e-4);
    }

    #[test]
    fn newtonian_branch_and_its_limits() {
        // Rayleigh's pitot formula, γ = 1.4: p02/p1 = 5.640 at M = 2 (NACA 1135 tables):
        // C_p,max = (5.640 − 1)/(0.7 · 4) = 1.657.
        assert!(rel(stagnation_pressure_coefficient(2.0, 1.4), 1.6572) < 2e-4);
        // Hypersonic: → the Newtonian limit 1.839 (γ = 1.4) and 2 as γ → 1.
        assert!(rel(newtonian_limit(1.4), 1.8394) < 1e-4);
        assert!(
            rel(
                stagnation_pressure_coefficient(1e4, 1.4),
                newtonian_limit(1.4)
            ) < 1e-7
        );
        assert!(rel(newtonian_limit(1.0 + 1e-6), 2.0) < 1e-6);
        assert!(rel(stagnation_pressure_coefficient(1e4, 1.000_001), 2.0) < 1e-5);
        // Continuous at M = 1: the isentropic value ((γ+1)/2)^(γ/(γ−1)) joins the shock's.
        let g = 1.3;
        let below = stagnation_pressure_coefficient(1.0 - 1e-9, g);
        let at = stagnation_pressure_coefficient(1.0, g);
        assert!(rel(below, at) < 1e-8);
        assert!(rel(at, 2.0 / g * (((g + 1.0) / 2.0).powf(g / (g - 1.0)) - 1.0)) < 1e-14);
        // The supersonic branch of the plate model is C_p,max sin³α (drag), sin²α cos α (lift).
        let flow = ContinuumFlow {
            reynolds: 1e6,
            mach: 25.0,
            gamma: 1.3,
        };
        let cp = stagnation_pressure_coefficient(25.0, 1.3);
        let (cd, cl) = disc_coefficients(&flow, Attitude::Broadside, FRAC_PI_2);
        assert_eq!(cd, cp);
        assert!(cl.abs() < 1e-15);
        let a = 0.6f64;
        let (cd, cl) = disc_coefficients(&flow, Attitude::Broadside, a);
        assert!(rel(cd, cp * a.sin().powi(3)) < 1e-15);
        assert!(rel(cl, cp * a.sin().powi(2) * a.cos()) < 1e-15);
        assert!(rel(cp, newtonian_limit(1.3)) < 2e-3);
        let (cd, cl) = disc_coefficients(&flow, Attitude::Tumbling, a);
        assert_eq!((cd, cl), (cp / 4.0, 0.0));
    }

    #[test]
    fn the_bridge_is_continuous_across_mach_1() {
        let at = |m: f64| {
            let flow = ContinuumFlow {
                reynolds: 500.0,
                mach: m,
                gamma: 1.3,
            };
            disc_coefficients(&flow, Attitude::Broadside, FRAC_PI_2).0
        };
        assert_eq!(at(0.5), 1.17);
        assert_eq!(at(0.8), 1.17);
        assert_eq!(at(1.2), stagnation_pressure_coefficient(1.2, 1.3));
        let mut prev = at(0.7);
        let mut m = 0.7;
        while m < 1.3 {
            m += 1e-4;
            let c = at(m);
            assert!((c - prev).abs() < 1e-3, "jump at M = {m}: {prev} -> {c}");
            prev = c;
        }
        // Midway: the mean of the two branches.
        let mid = 0.5 * (1.17 + stagnation_pressure_coefficient(1.0, 1.3));
        assert!(rel(at(1.0), mid) < 1e-14);
    }

    #[test]
    fn sutherland_viscosities() {
        // White, Viscous Fluid Flow, Table 1-2: air 1.716e-5 Pa s at 273 K; CO2 1.370e-5 Pa s.
        assert_eq!(GasViscosity::Air.viscosity_Pa_s(273.15), 1.716e-5);
        assert_eq!(GasViscosity::Co2.viscosity_Pa_s(273.0), 1.370e-5);
        // Incropera Table A.4 at 300 K: air 1.846e-5, CO2 1.49e-5 Pa s (within 1 %).
        assert!(rel(GasViscosity::Air.viscosity_Pa_s(300.0), 1.846e-5) < 0.01);
        assert!(rel(GasViscosity::Co2.viscosity_Pa_s(300.0), 1.49e-5) < 0.01);
        assert_eq!(GasViscosity::of_planet("venus", 287.0), GasViscosity::Co2);
        assert_eq!(GasViscosity::of_planet("earth", 189.0), GasViscosity::Air);
        assert_eq!(GasViscosity::of_planet("mars", 191.0), GasViscosity::Co2);
        assert_eq!(reynolds(1.5, 0.7, 0.01, 1.5e-5), 1.5 * 0.7 * 0.01 / 1.5e-5);
    }
}
