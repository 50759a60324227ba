//! Aerodynamic coefficients of the two vehicle kinds, by flow regime.
//!
//! - Free-molecular flow (Kn > 10): Storch's flat-plate coefficients (paper eqs 2.2.a/b),
//!   `C_D = 2[η_t + η_n (v_w/v) sin α + (2 − η_n − η_t) sin²α] sin α`,
//!   `C_L = [η_n (v_w/v) + (2 − η_n − η_t) sin α] sin 2α`, with `v_w = √(π Γ T / 2)`.
//! - Continuum flow (Kn < 0.1): `C_D = 1.28` (a parameter), `C_L = 0`.
//! - Transitional flow (0.1 ≤ Kn ≤ 10), two selectable rules ([`TransitionalModel`]).
//!
//! Options beyond the paper ([`AeroOptions`]; each default is the paper's model): the
//! attitude ([`crate::attitude`]: broadside or tumbling), the continuum drag
//! ([`crate::continuum`]: constant or the disc/Newtonian model) and the temperature of the
//! diffuse re-emission ([`Reemission`]).

use serde::{Deserialize, Serialize};

use crate::attitude::Attitude;
use crate::continuum::ContinuumDrag;

/// Which temperature sets Storch's diffuse re-emission speed `v_w = √(π Γ T / 2)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Reemission {
    /// The local gas temperature (the paper).
    #[default]
    Gas,
    /// The wall (plate surface) temperature, an input: molecules diffusely re-emitted by the
    /// wall leave with its Maxwellian (Schaaf and Chambré, *Flow of Rarefied Gases*, 1958).
    /// Also the temperature of the Storch value frozen at the Kn = 10 crossing.
    Wall,
}

/// The aerodynamic options of a flat plate; the default is the paper's model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[allow(non_snake_case)]
pub struct AeroOptions {
    pub attitude: Attitude,
    pub continuum_drag: ContinuumDrag,
    pub reemission: Reemission,
    /// The wall temperature of [`Reemission::Wall`] [K] (> 0; unused with `Gas`).
    pub wall_temperature_K: f64,
}

/// The default wall temperature [K]: unused unless the re-emission is at the wall.
pub const DEFAULT_WALL_TEMPERATURE_K: f64 = 300.0;

impl Default for AeroOptions {
    fn default() -> Self {
        AeroOptions {
            attitude: Attitude::Broadside,
            continuum_drag: ContinuumDrag::Constant,
            reemission: Reemission::Gas,
            wall_temperature_K: DEFAULT_WALL_TEMPERATURE_K,
        }
    }
}

/// Knudsen number above which the flow is free molecular.
pub const KN_FREE_MOLECULAR: f64 = 10.0;
/// Knudsen number below which the flow is continuum.
pub const KN_CONTINUUM: f64 = 0.1;

/// Flow regime, with the integer codes of the FMU's `regime` output.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Regime {
    FreeMolecular = 0,
    Transitional = 1,
    Continuum = 2,
}

impl From<Regime> for i32 {
    /// The integer code: 0 free molecular, 1 transitional, 2 continuum.
    fn from(r: Regime) -> i32 {
        r as i32
    }
}

impl Regime {
    /// The regime for a Knudsen number (Table 1 of the paper).
    pub fn from_knudsen(kn: f64) -> Regime {
        if kn > KN_FREE_MOLECULAR {
            Regime::FreeMolecular
        } else if kn >= KN_CONTINUUM {
            Regime::Transitional
        } else {
            Regime::Continuum
        }
    }
}

/// How C_D is bridged in transitional flow.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum TransitionalModel {
    /// The paper's rule: C_D linear in altitude between the Kn = 10 altitude (Storch's value,
    /// frozen at the state where the vehicle crossed Kn = 10) and the Kn = 0.1 altitude (the
    /// continuum value).
    #[default]
    LinearAltitude,
    /// A smooth bridge in log10 Kn with the Storch value at the current state: the sine-squared
    /// bridging function of Wilmoth, Mitcheltree and Moss (AIAA 97-2510, 1997, used for
    /// Stardust), `C = C_c + (C_fm − C_c) sin²(π/2 · x)`, `x = (log10 Kn − log10 0.1) / 2`,
    /// i.e. with its end points placed at Kn = 0.1 and Kn = 10.
    SineSquaredBridge,
}

/// Accommodation coefficients and angle of attack for Storch's formulas.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FlatPlateAero {
    pub angle_of_attack_rad: f64,
    pub eta_n: f64,
    pub eta_t: f64,
}

/// Normal component of the thermal velocity, v_w = √(π Γ T / 2) [m/s].
#[inline]
#[allow(non_snake_case)]
pub fn thermal_velocity_m_s(gas_constant_J_kgK: f64, temperature_K: f64) -> f64 {
    (std::f64::consts::PI * gas_constant_J_kgK * temperature_K / 2.0).sqrt()
}

impl FlatPlateAero {
    /// Storch's free-molecular (C_D, C_L) at speed `v` for thermal velocity `v_w`.
    #[inline]
    pub fn storch(&self, v_m_s: f64, v_w_m_s: f64) -> (f64, f64) {
        let (s, c) = self.angle_of_attack_rad.sin_cos();
        let ratio = v_w_m_s / v_m_s.max(1e-12);
        let rest = 2.0 - self.eta_n - self.eta_t;
        let cd = 2.0 * (self.eta_t + self.eta_n * ratio * s + rest * s * s) * s;
        let cl = (self.eta_n * ratio + rest * s) * (2.0 * s * c);
        (cd, cl)
    }
}

/// The sine-squared bridge weight of [`TransitionalModel::SineSquaredBridge`]: 1 at Kn = 10,
/// 0 at Kn = 0.1, clamped outside.
#[inline]
pub fn sine_squared_weight(knudsen: f64) -> f64 {
    let x = ((knudsen.log10() - KN_CONTINUUM.log10())
        / (KN_FREE_MOLECULAR.log10() - KN_CONTINUUM.log10()))
    .clamp(0.0, 1.0);
    let s = (std::f64::consts::FRAC_PI_2 * x).sin();
    s * s
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    #[test]
    fn storch_face_on_fully_diffuse_limit() {
        let a = FlatPlateAero {
            angle_of_attack_rad: FRAC_PI_2,
            eta_n: 1.0,
            eta_t: 1.0,
        };
        let (cd, cl) = a.storch(7000.0, 300.0);
        assert!((cd - (2.0 + 2.0 * 300.0 / 7000.0)).abs() < 1e-14);
        assert!(cl.abs() < 1e-13);
    }

    #[test]
    fn storch_specular_face_on_is_four() {
        // η_n = η_t = 0 (specular reflection), α = 90°: C_D = 2·2 = 4, independent of v_w.
        let a = FlatPlateAero {
            angle_of_attack_rad: FRAC_PI_2,
            eta_n: 0.0,
            eta_t: 0.0,
        };
        let (cd, _) = a.storch(7000.0, 300.0);
        assert!((cd - 4.0).abs() < 1e-14);
    }

    #[test]
    fn storch_edge_on_has_no_drag_and_lift_at_45_degrees() {
        let a = FlatPlateAero {
            angle_of_attack_rad: 0.0,
            eta_n: 1.0,
            eta_t: 1.0,
        };
        let (cd, cl) = a.storch(7000.0, 300.0);
        assert_eq!(cd, 0.0);
        assert_eq!(cl, 0.0);
        let a = FlatPlateAero {
            angle_of_attack_rad: FRAC_PI_2 / 2.0,
            eta_n: 1.0,
            eta_t: 1.0,
        };
        let (cd, cl) = a.storch(1000.0, 100.0);
        let s = (FRAC_PI_2 / 2.0).sin();
        assert!((cd - 2.0 * (1.0 + 0.1 * s) * s).abs() < 1e-14);
        assert!((cl - 0.1).abs() < 1e-14);
    }

    #[test]
    fn regimes_follow_table_1() {
        assert_eq!(Regime::from_knudsen(10.5), Regime::FreeMolecular);
        assert_eq!(Regime::from_knudsen(10.0), Regime::Transitional);
        assert_eq!(Regime::from_knudsen(0.1), Regime::Transitional);
        assert_eq!(Regime::from_knudsen(0.0999), Regime::Continuum);
    }

    #[test]
    fn sine_squared_bridge_end_points_and_midpoint() {
        assert!((sine_squared_weight(10.0) - 1.0).abs() < 1e-15);
        assert!(sine_squared_weight(0.1).abs() < 1e-15);
        assert!((sine_squared_weight(1.0) - 0.5).abs() < 1e-15);
        assert_eq!(sine_squared_weight(1e3), 1.0);
    }
}
