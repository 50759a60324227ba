//! The attitude of the flat plate: held broadside at its angle of attack (the paper), or
//! tumbling, with every coefficient averaged over uniformly random orientations.
//!
//! For a tumbling thin plate the flow direction is uniform on the unit sphere relative to the
//! plate; with θ the angle between the flow and the plate normal, a two-sided plate sees the
//! incidence `sin α = |cos θ|`, which is uniform in [0, 1]. So `⟨sinⁿα⟩ = 1/(n + 1)`, and
//! Storch's free-molecular drag (paper eq. 2.2.a, on the plate area A)
//! `C_D = 2[η_t sin α + η_n (v_w/v) sin²α + (2 − η_n − η_t) sin³α]` averages to
//!
//! ```text
//! ⟨C_D⟩ = η_t + (2/3) η_n (v_w/v) + (2 − η_n − η_t)/2
//! ```
//!
//! (1 + (2/3) v_w/v fully diffuse; 1 specular, which is C_D = 2 on the mean projected area
//! A/2, as for any convex body with specular reflection). The lift's direction is uniform
//! around the flow, so its mean vanishes: C_L = 0. The edges (thickness ≪ side) are
//! neglected.
//!
//! Transitional flow keeps the rule of [`crate::aero::TransitionalModel`] on the averaged end
//! points: the linear-in-altitude rule freezes the averaged Storch value at the Kn = 10
//! crossing, the sine-squared bridge uses it at the current state; the continuum end is the
//! continuum average below. Continuum flow: the mean projected area of a convex body is S/4
//! (Cauchy's formula), A/2 for a thin plate (S = 2A), so a broadside coefficient acting on the
//! projected area averages to half of it: `cd_continuum / 2` (0.64 for the paper's 1.28) and
//! the disc correlation halved; the Newtonian `C_p,max sin³α` averages to `C_p,max / 4`
//! ([`crate::continuum`]). This quasi-steady average ignores the plate's own rotation (the
//! autorotation lift and extra drag of tumbling cards, Andersen, Pesavento and Wang 2005,
//! JFM 541:65) and the gliding of fluttering plates (Field et al. 1997, Nature 388:252).

use serde::{Deserialize, Serialize};

use crate::aero::FlatPlateAero;

/// ⟨sin α⟩ over uniformly random orientations (the mean projected area over A).
pub const MEAN_SIN: f64 = 0.5;
/// ⟨sin³α⟩ over uniformly random orientations (the Newtonian drag's incidence factor).
pub const MEAN_SIN_CUBED: f64 = 0.25;

/// The attitude of a flat plate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Attitude {
    /// Held at its angle of attack (the paper: face on, 90°).
    #[default]
    Broadside,
    /// Orientation-averaged coefficients (module documentation).
    Tumbling,
}

/// Storch's C_D averaged over uniformly random orientations, for the accommodation
/// coefficients `eta_n`, `eta_t` and the speed ratio `v_w / v`.
#[inline]
pub fn tumbling_storch_cd(eta_n: f64, eta_t: f64, speed_ratio: f64) -> f64 {
    eta_t + 2.0 / 3.0 * eta_n * speed_ratio + 0.5 * (2.0 - eta_n - eta_t)
}

/// The free-molecular (C_D, C_L) of the plate in this attitude at speed `v_m_s` with the
/// re-emission speed `v_w_m_s`.
#[inline]
pub fn free_molecular(
    plate: &FlatPlateAero,
    attitude: Attitude,
    v_m_s: f64,
    v_w_m_s: f64,
) -> (f64, f64) {
    match attitude {
        Attitude::Broadside => plate.storch(v_m_s, v_w_m_s),
        Attitude::Tumbling => (
            tumbling_storch_cd(plate.eta_n, plate.eta_t, v_w_m_s / v_m_s.max(1e-12)),
            0.0,
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// Gauss-Legendre nodes and weights on [-1, 1] (Newton on P_n).
    fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
        (0..n)
            .map(|i| {
                let mut x = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
                let mut dp = 0.0;
                for _ in 0..100 {
                    let (mut p0, mut p1) = (1.0, x);
                    for k in 2..=n {
                        let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                        p0 = p1;
                        p1 = p2;
                    }
                    dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
                    let dx = p1 / dp;
                    x -= dx;
                    if dx.abs() < 1e-16 {
                        break;
                    }
                }
                (x, 2.0 / ((1.0 - x * x) * dp * dp))
            })
            .collect()
    }

    /// The mean over the unit sphere of flow directions d of (C_D, |C_L|, the lift vector) of a
    /// plate with normal `n`, by a product rule in a frame whose pole is NOT the normal: Gauss-
    /// Legendre in cos θ, the trapezoid rule in φ. Each direction's incidence is computed from
    /// the 3-D vectors; its (C_D, C_L) is Storch's formula at that angle of attack, and the
    /// lift vector lies in the plane of d and n, perpendicular to d.
    fn sphere_mean(eta_n: f64, eta_t: f64, ratio: f64, n: [f64; 3], nt: usize) -> (f64, [f64; 3]) {
        let norm = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        let n = [n[0] / norm, n[1] / norm, n[2] / norm];
        let (mut cd, mut lift) = (0.0, [0.0; 3]);
        let nphi = 2 * nt;
        for (mu, w) in gauss_legendre(nt) {
            let st = (1.0 - mu * mu).sqrt();
            for j in 0..nphi {
                let phi = 2.0 * PI * j as f64 / nphi as f64;
                let d = [st * phi.cos(), st * phi.sin(), mu];
                let dn = d[0] * n[0] + d[1] * n[1] + d[2] * n[2];
                let plate = FlatPlateAero {
                    angle_of_attack_rad: dn.abs().min(1.0).asin(),
                    eta_n,
                    eta_t,
                };
                let (c_d, c_l) = plate.storch(1.0, ratio);
                let wt = w / (2.0 * nphi as f64);
                cd += wt * c_d;
                // Lift direction: the component of the normal (facing the flow) across d.
                let s = -dn.signum();
                let perp = [
                    s * (n[0] - dn * d[0]),
                    s * (n[1] - dn * d[1]),
                    s * (n[2] - dn * d[2]),
                ];
                let pn = (perp[0] * perp[0] + perp[1] * perp[1] + perp[2] * perp[2]).sqrt();
                if pn > 0.0 {
                    for k in 0..3 {
                        lift[k] += wt * c_l * perp[k] / pn;
                    }
                }
            }
        }
        (cd, lift)
    }

    #[test]
    fn tumbling_storch_equals_a_quadrature_over_the_sphere() {
        for (eta_n, eta_t, ratio) in [
            (1.0, 1.0, 0.0),
            (1.0, 1.0, 0.0439),
            (1.0, 1.0, 0.5),
            (0.8, 0.9, 0.1),
            (0.0, 0.0, 0.3),
            (0.3, 1.0, 2.0),
        ] {
            let (cd, lift) = sphere_mean(eta_n, eta_t, ratio, [0.31, -0.52, 0.79], 1200);
            let want = tumbling_storch_cd(eta_n, eta_t, ratio);
            assert!(
                (cd - want).abs() < 1e-6,
                "eta_n {eta_n}, eta_t {eta_t}, v_w/v {ratio}: quadrature {cd}, analytic {want}"
            );
            for l in lift {
                assert!(l.abs() < 1e-6, "mean lift {lift:?}");
            }
        }
        // The limits named in the module: specular 1 (C_D = 2 on A/2), diffuse 1 + 2r/3.
        assert_eq!(tumbling_storch_cd(0.0, 0.0, 0.7), 1.0);
        assert!((tumbling_storch_cd(1.0, 1.0, 0.3) - 1.2).abs() < 1e-15);
    }

    #[test]
    fn the_projected_area_averages() {
        // ⟨sin α⟩ and ⟨sin³α⟩ over the sphere, by the same kind of quadrature.
        let n = [0.6, 0.0, 0.8];
        let (mut m1, mut m3) = (0.0, 0.0);
        let nt = 800;
        for (mu, w) in gauss_legendre(nt) {
            let st = (1.0 - mu * mu).sqrt();
            for j in 0..2 * nt {
                let phi = PI * j as f64 / nt as f64;
                let s = (st * phi.cos() * n[0] + mu * n[2]).abs();
                m1 += w / (4.0 * nt as f64) * s;
                m3 += w / (4.0 * nt as f64) * s * s * s;
            }
        }
        assert!((m1 - MEAN_SIN).abs() < 1e-6, "{m1}");
        assert!((m3 - MEAN_SIN_CUBED).abs() < 1e-6, "{m3}");
    }

    #[test]
    fn broadside_is_storch() {
        let plate = FlatPlateAero {
            angle_of_attack_rad: 0.7,
            eta_n: 0.9,
            eta_t: 1.0,
        };
        assert_eq!(
            free_molecular(&plate, Attitude::Broadside, 7000.0, 300.0),
            plate.storch(7000.0, 300.0)
        );
        let (cd, cl) = free_molecular(&plate, Attitude::Tumbling, 7000.0, 300.0);
        assert_eq!(cd, tumbling_storch_cd(0.9, 1.0, 300.0 / 7000.0));
        assert_eq!(cl, 0.0);
    }
}
