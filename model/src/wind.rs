//! The wind: what the air moves at, relative to the rotating planet's surface, in the planar
//! (downrange, altitude) frame of [`crate::entry`].
//!
//! The total wind is the sum of three parts:
//! - the inputs (`wind_horizontal`, `wind_vertical`: a master's, held over a step);
//! - a built-in mean profile ([`WindModel`]): Venus-GRAM's mean zonal (westward, retrograde)
//!   wind, |u| = 1 + 99 h/80 m/s below 80 km (h in km), 100 (1 − (h − 80)/30) m/s from 80 to
//!   110 km, 0 above, times the latitude factor 1 − (φ/90°)⁴ (about 59–64 m/s across 47–51
//!   km at the equator). The planar model sees only its component along the flight
//!   direction, |u| cos(azimuth), with the azimuth the angle between the flight direction and
//!   the westward flow. The cross-track component |u| sin(azimuth) is **not modelled**: the
//!   chip, which relaxes to the air's speed in about 0.1 s in the cloud layer, drifts with it
//!   sideways too, out of the plane of the trajectory;
//! - turbulence ([`Turbulence`]): a vertical Ornstein–Uhlenbeck wind inside an altitude layer.
//!
//! # Planet rotation
//! The entry equations are written in the frame that rotates with the planet, and the
//! atmosphere co-rotates with the surface: the wind is relative to the rotating surface, and
//! downrange is measured over it. The Coriolis and centrifugal accelerations of the planet's
//! rotation are left out, as in the paper: on Venus (sidereal day 243.0 d, Ω = 2.99e-7 rad/s)
//! 2Ωv is at most 4.3e-3 m/s² at the entry speed (5e-4 of g0) and 4e-5 m/s² at 60 m/s in
//! the cloud layer. (On Earth, Ω = 7.29e-5 rad/s, 2Ωv reaches 1.1 m/s² at orbital speed:
//! there the omission is a real limitation of the paper's model.)
//!
//! # The turbulence process
//! An Ornstein–Uhlenbeck process of standard deviation σ and correlation time τ sampled
//! exactly on a fixed time grid t_k = t0 + kΔ anchored at the start time, Δ = τ /
//! [`NODES_PER_TIME`] (20 s at τ = 1000 s: a 69 h descent has 12,400 nodes):
//!
//! ```text
//! w_0 = σ ξ_0,   w_k = w_{k−1} e^{−Δ/τ} + σ √(1 − e^{−2Δ/τ}) ξ_k
//! ```
//!
//! with ξ_k the k-th standard normal of a counter-based generator keyed by the seed
//! ([`normal`]: SplitMix64 jumped to draw 2k, then Box–Muller; the same stream as the
//! campaign's `SplitMix64::new(seed).normal()` in the root crate, which this physics crate
//! cannot depend on). Between nodes the wind is interpolated linearly, so the integrator sees
//! a continuous, deterministic w(t): the trajectory does not depend on the communication
//! step, and the process is a pure function of (seed, σ, τ, t0, t) — an FMU state restores it
//! by the parameters alone. At the nodes the values are exact OU samples (variance σ²,
//! autocorrelation e^{−|Δt|/τ}); between them the variance is σ²[1 − 2s(1 − s)(1 − e^{−Δ/τ})]
//! (s the fraction of the interval), 0.9934 σ² on average.
//!
//! It acts only inside the layer [`TurbulenceConfig::low_m`, `high_m`], faded in and out
//! with a smoothstep over [`LAYER_FADE_M`] at each edge (over a quarter of the layer if it is
//! thinner than 4 fades), so that the wind is continuous in altitude: a chip pushed up
//! against the layer's edge settles there instead of chattering across a jump.

use serde::{Deserialize, Serialize};

/// Nodes of the turbulence grid per correlation time: Δ = τ / 50.
pub const NODES_PER_TIME: f64 = 50.0;

/// Width of the fade at each edge of the turbulence layer [m].
pub const LAYER_FADE_M: f64 = 250.0;

/// Largest wind speed (each input, and the turbulence's σ times 3) the model accepts [m/s].
pub const MAX_WIND_M_S: f64 = 300.0;

/// Largest turbulence standard deviation [m/s].
pub const MAX_TURBULENCE_SIGMA_M_S: f64 = 100.0;

/// Shortest turbulence correlation time [s] (the 25 µm chip relaxes to the air in ~0.1 s;
/// shorter times would only cost integrator steps at the grid's kinks).
pub const MIN_TURBULENCE_TIME_S: f64 = 10.0;

/// The built-in mean wind profile.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WindModel {
    /// No built-in wind (the paper's still atmosphere).
    #[default]
    None,
    /// Venus-GRAM's mean zonal wind (see the module documentation).
    VenusZonalMean,
}

/// The turbulence parameters (σ = 0: none).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TurbulenceConfig {
    pub sigma_m_s: f64,
    pub time_s: f64,
    pub low_m: f64,
    pub high_m: f64,
    pub seed: u64,
}

impl Default for TurbulenceConfig {
    /// Off (σ = 0), τ = 1000 s, the convective cloud layer 48–55 km, seed 1.
    fn default() -> Self {
        TurbulenceConfig {
            sigma_m_s: 0.0,
            time_s: 1000.0,
            low_m: 48e3,
            high_m: 55e3,
            seed: 1,
        }
    }
}

/// Everything that sets the wind of a run. The default is no wind at all.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct WindConfig {
    pub model: WindModel,
    /// Latitude φ of the profile's latitude factor [rad].
    pub latitude_rad: f64,
    /// Angle between the flight direction and the westward zonal flow [rad].
    pub azimuth_rad: f64,
    /// The inputs at the start (a master may change them during the run) [m/s].
    pub horizontal_m_s: f64,
    pub vertical_m_s: f64,
    pub turbulence: TurbulenceConfig,
}

/// Magnitude of Venus-GRAM's mean zonal wind at altitude `h_m` and latitude `latitude_rad`
/// [m/s] (see the module documentation).
pub fn venus_zonal_mean_speed_m_s(h_m: f64, latitude_rad: f64) -> f64 {
    let h_km = h_m.max(0.0) / 1e3;
    let u = if h_km < 80.0 {
        1.0 + 99.0 * h_km / 80.0
    } else if h_km < 110.0 {
        100.0 * (1.0 - (h_km - 80.0) / 30.0)
    } else {
        0.0
    };
    let x = latitude_rad / std::f64::consts::FRAC_PI_2;
    u * (1.0 - x * x * x * x)
}

/// The SplitMix64 output mixer (Steele, Lea and Flood 2014; Vigna's constants).
#[inline]
fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

const GOLDEN: u64 = 0x9E37_79B9_7F4A_7C15;

/// The `n`-th (from 1) output of SplitMix64 seeded with `key`, as a uniform in [0, 1).
#[inline]
fn uniform(key: u64, n: u64) -> f64 {
    (mix(key.wrapping_add(n.wrapping_mul(GOLDEN))) >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// The `k`-th (from 0) standard normal of the stream keyed by `key`: Box–Muller on the
/// SplitMix64 draws 2k + 1 and 2k + 2 (a counter-based generator: any k in O(1)).
#[inline]
pub fn normal(key: u64, k: u64) -> f64 {
    let u1 = uniform(key, 2 * k + 1);
    let u2 = uniform(key, 2 * k + 2);
    (-2.0 * (1.0 - u1).ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
}

/// Nodes between the stored checkpoints of [`Turbulence`].
const CHECKPOINT_EVERY: u64 = 16;

/// The turbulence's vertical wind w(t) (see the module documentation): the OU nodes, stored
/// every [`CHECKPOINT_EVERY`] nodes as far as the run has gone (a cache of a pure function).
#[derive(Debug, Clone)]
pub struct Turbulence {
    cfg: TurbulenceConfig,
    t0: f64,
    dt: f64,
    rho: f64,
    kappa: f64,
    fade: f64,
    /// w at nodes 0, 16, 32, ...
    checkpoints: Vec<f64>,
}

impl Turbulence {
    /// The process of `cfg` on the grid anchored at `t0_s`; `None` if σ = 0.
    pub fn new(cfg: &TurbulenceConfig, t0_s: f64) -> Option<Turbulence> {
        if cfg.sigma_m_s == 0.0 {
            return None;
        }
        let dt = cfg.time_s / NODES_PER_TIME;
        let rho = (-dt / cfg.time_s).exp();
        Some(Turbulence {
            cfg: *cfg,
            t0: t0_s,
            dt,
            rho,
            kappa: cfg.sigma_m_s * (1.0 - rho * rho).sqrt(),
            fade: LAYER_FADE_M.min(0.25 * (cfg.high_m - cfg.low_m)),
            checkpoints: vec![cfg.sigma_m_s * normal(cfg.seed, 0)],
        })
    }

    /// The node spacing Δ [s].
    pub fn node_spacing_s(&self) -> f64 {
        self.dt
    }

    /// One exact OU transition to node `k` from w_{k−1}.
    #[inline]
    fn next(&self, w_prev: f64, k: u64) -> f64 {
        self.rho * w_prev + self.kappa * normal(self.cfg.seed, k)
    }

    /// The value at node `k`, from the nearest checkpoint at or before it.
    pub fn node(&self, k: u64) -> f64 {
        let i = (k / CHECKPOINT_EVERY).min(self.checkpoints.len() as u64 - 1);
        let mut w = self.checkpoints[i as usize];
        for j in i * CHECKPOINT_EVERY + 1..=k {
            w = self.next(w, j);
        }
        w
    }

    /// Stores the checkpoints up to time `t_s` (the values do not depend on it: a cache).
    pub fn prepare(&mut self, t_s: f64) {
        let k = self.index(t_s).0 + 1;
        while (self.checkpoints.len() as u64 - 1) * CHECKPOINT_EVERY + CHECKPOINT_EVERY <= k {
            let i = self.checkpoints.len() as u64;
            let w = self.node(i * CHECKPOINT_EVERY);
            self.checkpoints.push(w);
        }
    }

    /// The node index at or before `t_s` and the fraction of the interval.
    #[inline]
    fn index(&self, t_s: f64) -> (u64, f64) {
        let x = ((t_s - self.t0) / self.dt).max(0.0);
        let k = x.floor();
        (k as u64, x - k)
    }

    /// The process at time `t_s`, interpolated linearly between its nodes [m/s].
    pub fn value(&self, t_s: f64) -> f64 {
        let (k, s) = self.index(t_s);
        let a = self.node(k);
        if s == 0.0 {
            return a;
        }
        let b = self.next(a, k + 1);
        a + (b - a) * s
    }

    /// The layer's weight at altitude `h_m`: 1 inside, 0 outside, a smoothstep over the fade
    /// at each edge.
    pub fn layer_weight(&self, h_m: f64) -> f64 {
        let (low, high) = (self.cfg.low_m, self.cfg.high_m);
        if h_m <= low || h_m >= high {
            return 0.0;
        }
        let x = ((h_m - low).min(high - h_m) / self.fade).min(1.0);
        x * x * (3.0 - 2.0 * x)
    }

    /// The vertical wind of the turbulence at (t, h) [m/s].
    #[inline]
    pub fn at(&self, t_s: f64, h_m: f64) -> f64 {
        let weight = self.layer_weight(h_m);
        if weight == 0.0 {
            return 0.0;
        }
        weight * self.value(t_s)
    }
}

/// The wind of a running simulation: the inputs in force, the profile and the turbulence.
#[derive(Debug, Clone)]
pub struct Wind {
    pub model: WindModel,
    /// cos(azimuth): the along-track fraction of the profile.
    along: f64,
    latitude_rad: f64,
    pub horizontal_input_m_s: f64,
    pub vertical_input_m_s: f64,
    pub turbulence: Option<Turbulence>,
}

impl Wind {
    /// The wind of `cfg` for a run starting at `t0_s`.
    pub fn new(cfg: &WindConfig, t0_s: f64) -> Wind {
        Wind {
            model: cfg.model,
            along: cfg.azimuth_rad.cos(),
            latitude_rad: cfg.latitude_rad,
            horizontal_input_m_s: cfg.horizontal_m_s,
            vertical_input_m_s: cfg.vertical_m_s,
            turbulence: Turbulence::new(&cfg.turbulence, t0_s),
        }
    }

    /// Stores what the turbulence needs up to `t_s` (a cache).
    #[inline]
    pub fn prepare(&mut self, t_s: f64) {
        if let Some(turbulence) = &mut self.turbulence {
            turbulence.prepare(t_s);
        }
    }

    /// The total wind (horizontal along the flight direction, vertical up) at (t, h) [m/s].
    #[inline]
    pub fn at(&self, t_s: f64, h_m: f64) -> (f64, f64) {
        let mut horizontal = self.horizontal_input_m_s;
        if self.model == WindModel::VenusZonalMean {
            horizontal += venus_zonal_mean_speed_m_s(h_m, self.latitude_rad) * self.along;
        }
        let mut vertical = self.vertical_input_m_s;
        if let Some(turbulence) = &self.turbulence {
            vertical += turbulence.at(t_s, h_m);
        }
        (horizontal, vertical)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_zonal_mean_is_physics_md_section_4() {
        // 1 + 99 h/80 below 80 km: 59.16 m/s at 47 km, 64.11 m/s at 51 km (PHYSICS.md: "about
        // 59-64 m/s across 47-51 km").
        let u =
            |h_km: f64, lat_deg: f64| venus_zonal_mean_speed_m_s(h_km * 1e3, lat_deg.to_radians());
        assert!((u(47.0, 0.0) - 59.1625).abs() < 1e-12);
        assert!((u(51.0, 0.0) - 64.1125).abs() < 1e-12);
        assert!((u(0.0, 0.0) - 1.0).abs() < 1e-15);
        assert!((u(80.0, 0.0) - 100.0).abs() < 1e-12);
        assert!((u(95.0, 0.0) - 50.0).abs() < 1e-12);
        assert_eq!(u(110.0, 0.0), 0.0);
        assert_eq!(u(150.0, 0.0), 0.0);
        // Latitude factor 1 - (phi/90)^4: 1 - 1/16 at 45 deg, 0 at the pole.
        assert!((u(47.0, 45.0) - 59.1625 * (1.0 - 1.0 / 16.0)).abs() < 1e-12);
        assert!(u(47.0, 90.0).abs() < 1e-12);
        // Along the flight direction: |u| cos(azimuth).
        let cfg = WindConfig {
            model: WindModel::VenusZonalMean,
            azimuth_rad: 60f64.to_radians(),
            ..WindConfig::default()
        };
        let (wh, wv) = Wind::new(&cfg, 0.0).at(0.0, 47e3);
        assert!((wh - 0.5 * 59.1625).abs() < 1e-12, "{wh}");
        assert_eq!(wv, 0.0);
    }

    #[test]
    fn the_generator_is_the_campaigns_splitmix64_stream() {
        // SplitMix64 (Vigna's reference) seeded with 1234567: first output 6457827717110365317.
        assert_eq!(mix(1234567u64.wrapping_add(GOLDEN)), 6457827717110365317);
        // Random access: any k directly.
        let a: Vec<f64> = (0..5).map(|k| normal(7, k)).collect();
        assert_eq!(normal(7, 3), a[3]);
        assert_ne!(normal(8, 3), a[3]);
    }

    fn process(sigma: f64, tau: f64) -> Turbulence {
        let cfg = TurbulenceConfig {
            sigma_m_s: sigma,
            time_s: tau,
            low_m: 0.0,
            high_m: 1e6,
            seed: 42,
        };
        Turbulence::new(&cfg, 100.0).unwrap()
    }

    #[test]
    fn the_nodes_are_an_ou_process_of_variance_sigma2_and_time_tau() {
        // N = 2e6 exact OU nodes (AR(1), rho = e^{-1/50}) over 4e7 s = 40,000 tau.
        let (sigma, tau) = (1.3, 1000.0);
        let mut p = process(sigma, tau);
        let n: u64 = 2_000_000;
        p.prepare(100.0 + n as f64 * p.node_spacing_s());
        let w: Vec<f64> = (0..n).map(|k| p.node(k)).collect();
        let nf = n as f64;
        let mean = w.iter().sum::<f64>() / nf;
        let var = w.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (nf - 1.0);
        let lag1 = w
            .windows(2)
            .map(|p| (p[0] - mean) * (p[1] - mean))
            .sum::<f64>()
            / (nf - 1.0)
            / var;
        let rho = (-1.0 / NODES_PER_TIME).exp();
        // Standard errors of an AR(1) series: the sample variance sigma^2 sqrt(2 (1 + rho^2)
        // / (N (1 - rho^2))), the lag-1 autocorrelation sqrt((1 - rho^2) / N), the mean
        // sigma sqrt((1 + rho) / (N (1 - rho))). Each is asserted to 4 standard errors.
        let se_var = sigma * sigma * (2.0 * (1.0 + rho * rho) / (nf * (1.0 - rho * rho))).sqrt();
        let se_rho = ((1.0 - rho * rho) / nf).sqrt();
        let se_mean = sigma * ((1.0 + rho) / (nf * (1.0 - rho))).sqrt();
        assert!(mean.abs() < 4.0 * se_mean, "mean {mean}, se {se_mean}");
        assert!(
            (var - sigma * sigma).abs() < 4.0 * se_var,
            "variance {var}, sigma^2 {}, se {se_var}",
            sigma * sigma
        );
        // tau from the lag-1 autocorrelation: tau = -Delta / ln(rho); its standard error is
        // se_rho / (rho |ln rho|) relative (0.7 %).
        let tau_hat = -p.node_spacing_s() / lag1.ln();
        let se_tau = tau * se_rho / (rho * rho.ln().abs());
        assert!(
            (tau_hat - tau).abs() < 4.0 * se_tau,
            "tau {tau_hat}, expected {tau} +- {se_tau}"
        );
        // The correlation time over a whole tau: e^{-1} at lag tau (50 nodes).
        let lag50 = w
            .windows(51)
            .map(|p| (p[0] - mean) * (p[50] - mean))
            .sum::<f64>()
            / (nf - 50.0)
            / var;
        assert!((lag50 - (-1f64).exp()).abs() < 0.02, "lag tau {lag50}");
    }

    #[test]
    fn the_applied_wind_between_nodes_has_the_interpolants_variance() {
        // Sampled every 7 s (not on the 20 s grid) over 2e7 s = 20,000 tau: 2.9e6 samples,
        // about 20,000 / 0.5 = 40,000 independent values of w^2 (its correlation time is
        // tau/2): a standard error of sqrt(2 / 40,000) = 0.7 % on the variance.
        let (sigma, tau) = (0.8, 1000.0);
        let mut p = process(sigma, tau);
        let t_end = 100.0 + 2e7;
        p.prepare(t_end);
        let samples: Vec<f64> = (0..)
            .map(|i| 100.0 + 7.0 * i as f64)
            .take_while(|&t| t < t_end)
            .map(|t| p.value(t))
            .collect();
        let n = samples.len() as f64;
        let var = samples.iter().map(|x| x * x).sum::<f64>() / n;
        let rho = (-1.0 / NODES_PER_TIME).exp();
        let expected = sigma * sigma * (1.0 - (1.0 - rho) / 3.0);
        let se = sigma * sigma * (2.0 * tau / 2e7).sqrt();
        assert!(
            (var - expected).abs() < 4.0 * se,
            "variance {var}, expected {expected} +- {se}"
        );
        // Continuous: at a node the interpolant is the node.
        assert_eq!(p.value(100.0 + 3.0 * p.node_spacing_s()), p.node(3));
    }

    #[test]
    fn the_process_does_not_depend_on_how_it_is_evaluated() {
        let mut a = process(1.0, 100.0);
        let b = process(1.0, 100.0);
        a.prepare(5e4);
        // Checkpointed and from scratch (b has only node 0 stored): bit-identical.
        for t in [0.0, 100.0, 123.4, 7_777.7, 49_999.0] {
            assert_eq!(a.value(t).to_bits(), b.value(t).to_bits(), "t = {t}");
        }
        // Before the start: the start's value.
        assert_eq!(a.value(-5.0), a.node(0));
    }

    #[test]
    fn the_layer_fades_in_and_out_continuously() {
        let p = Turbulence::new(&TurbulenceConfig::default().with_sigma(1.0), 0.0).unwrap();
        assert_eq!(p.layer_weight(47_999.0), 0.0);
        assert_eq!(p.layer_weight(48e3), 0.0);
        assert!((p.layer_weight(48_125.0) - 0.5).abs() < 1e-12);
        assert_eq!(p.layer_weight(48_250.0), 1.0);
        assert_eq!(p.layer_weight(51e3), 1.0);
        assert!((p.layer_weight(54_875.0) - 0.5).abs() < 1e-12);
        assert_eq!(p.layer_weight(55e3), 0.0);
    }

    impl TurbulenceConfig {
        fn with_sigma(self, sigma_m_s: f64) -> Self {
            TurbulenceConfig { sigma_m_s, ..self }
        }
    }
}
