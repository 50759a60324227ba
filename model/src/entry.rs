//! Planar point-mass entry dynamics (paper eqs 2.3.a/b) integrated in time with CVODE, with
//! the flow-regime discrete state, root-found events and the mission metrics.
//!
//! States: altitude h [m], speed v [m/s], flight-path angle γ [rad] (positive below the
//! horizontal) and downrange x [m] (ground track at the reference radius):
//!
//! ```text
//! dh/dt = −v sin γ
//! dv/dt = −D/m + g sin γ
//! dγ/dt = (g cos γ − L/m − v² cos γ / R) / v
//! dx/dt = v cos γ · R0 / R,        R = R0 + h,  g = g0 R0² / R²
//! ```
//!
//! # Wind
//! With a wind ([`crate::wind`]: the inputs, the mean profile, turbulence; none by default)
//! the aerodynamics use the velocity relative to the air. With the ground velocity
//! (v cos γ, −v sin γ) (downrange, up) and the wind (W_h, W_v), the air-relative velocity is
//! (u_a, w_a) = (v cos γ − W_h, −v sin γ − W_v), the airspeed V_a = |(u_a, w_a)|, and drag
//! (along −(u_a, w_a)) and lift (perpendicular to it, upwards for C_L > 0) projected on the
//! ground-relative directions give, with K = ρ V_a A / (2m), p = u_a cos γ − w_a sin γ and
//! r = u_a sin γ + w_a cos γ:
//!
//! ```text
//! dv/dt = −K (C_D p + C_L r) + g sin γ
//! dγ/dt = (g cos γ + K (C_D r − C_L p)) v / (v² + ε²) − v cos γ / R,   ε = 1e-6 m/s
//! ```
//!
//! (without wind p = v, r = 0: the equations above). C_D, C_L (Storch's speed ratio), Mach,
//! the dynamic pressure ½ρV_a² and the acceleration load use the airspeed. The state stays
//! ground-relative; v may turn negative (a chip carried upwards by an updraft faster than its
//! fall, at γ near 90°, moves backwards along its own heading), and the γ equation is
//! regularized at v → 0 (the direction of a velocity smaller than ε is not followed), so a
//! hovering chip does not divide by zero. The outputs report the ground speed |v| and the
//! heading of the ground velocity in (−π, π]. Without any wind the right-hand side is
//! evaluated by the paper's formulas above, bit for bit.
//!
//! The flow regime is a discrete state switched at the Kn = 10 and Kn = 0.1 roots (so that the
//! right-hand side never switches formula inside a step); at the Kn = 10 crossing the Storch
//! coefficients are frozen for the paper's linear-in-altitude transitional rule. If the start is
//! already in transitional flow, the frozen values are Storch's at the initial state.
//!
//! Trial points below the surface (inside the step that finds the ground root) evaluate the
//! atmosphere at 0 m; the trajectory itself ends at the ground root.
//!
//! # How a run ends ([`Outcome`])
//! - `impact`: the ground root (h = 0, descending).
//! - `escaped`: the chip leaves the planet for good, detected physically when it climbs
//!   through the top of the atmosphere table (an upward root of h − top, above which it coasts
//!   on a Kepler orbit: the extrapolated drag is negligible): it escaped if its specific orbital
//!   energy E = v²/2 − g0 R0²/(R0 + h) is ≥ 0 (unbound), or if the apoapsis of that orbit lies
//!   above the escape ceiling, [`ESCAPE_CEILING_RADII`] planet radii above the surface (there the
//!   Sun's tide, which this model does not have, already matters: the Hill spheres of Venus,
//!   Earth and Mars are 150–320 planet radii). A chip that is above the top already and climbs
//!   past the ceiling (an upward root of h − ceiling) escaped too, and so did one that starts
//!   at or above the top, not descending (γ0 ≤ 0), on such an orbit (at the start). The run
//!   stops there. (After the top root fires, it is disarmed until the chip is 1 km away from
//!   the top on the side it crossed to: a grazing crossing would otherwise leave the root
//!   function exactly zero at and just after the root, which CVODE refuses.)
//! - `time_limit`: [`simulate`]'s `t_max_s` ended the run first.
//! - An error is the `Err` of the run.
//!
//! # Above the table
//! Above the top of the atmosphere table the density continues exponentially with the top
//! interval's scale height H ([`Atmosphere::top_scale_height_m`]). A start above the top is
//! a warning ([`Metrics::warnings`]) naming the table, how far above the top and H; more than
//! [`EXTRAPOLATION_LIMIT_SCALE_HEIGHTS`] scale heights above it is an error
//! ([`ModelError::Extrapolation`]): the entry would be flown in made-up air. A climb above the
//! top (a skip-out that stays bound) is a warning with the orbit's apoapsis: up there the chip
//! coasts, the air (real or extrapolated) is e^(−Δh/H) of the top's, so it is not an error.
//!
//! The density scale factor multiplies the tabulated density, and with it the pressure (at the
//! tabulated temperature) and the number density, so the mean free path is divided by it.

use std::cmp::Ordering;
use std::fmt;
use std::sync::Arc;

use aem_solver::budget::{all_or_nothing, StepBudget, StepBudgetExceeded};
use aem_solver::cvode::{
    Cvode, CvodeError, CvodeOptions, OdeSystem, RhsResult, SolverStats, StepEvent,
};
use serde::{Deserialize, Serialize};

use crate::aero::{
    sine_squared_weight, thermal_velocity_m_s, AeroOptions, FlatPlateAero, Reemission, Regime,
    TransitionalModel, KN_CONTINUUM, KN_FREE_MOLECULAR,
};
use crate::atmosphere::{AtmState, Atmosphere, AtmosphereError, Local};
use crate::attitude::{free_molecular, Attitude, MEAN_SIN};
use crate::continuum::{disc_coefficients, reynolds, ContinuumDrag, ContinuumFlow, GasViscosity};
use crate::planet::Planet;
use crate::wind::{
    Wind, WindConfig, WindModel, MAX_TURBULENCE_SIGMA_M_S, MAX_WIND_M_S, MIN_TURBULENCE_TIME_S,
};

/// The vehicle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Vehicle {
    /// A square flat plate (ChipSat): the side length is also the characteristic length of Kn;
    /// mass = (ρ_m t + m_s) L², with m_s the areal mass of a heat shield on the face (an aerogel
    /// layer: its density times its thickness; 0 for a bare chip), reference area = L² (face
    /// area). The shield's thickness is not an aerodynamic dimension.
    FlatPlate {
        side_length_m: f64,
        thickness_m: f64,
        material_density_kg_m3: f64,
        angle_of_attack_rad: f64,
        eta_n: f64,
        eta_t: f64,
        #[serde(default)]
        shield_areal_mass_kg_m2: f64,
    },
    /// A body with constant coefficients in every regime (the ARD verification case). Its
    /// characteristic length for Kn is the diameter of a disc of the reference area.
    FixedCoefficients {
        mass_kg: f64,
        reference_area_m2: f64,
        cd: f64,
        cl: f64,
    },
}

impl Vehicle {
    /// Mass [kg].
    pub fn mass_kg(&self) -> f64 {
        match self {
            Vehicle::FlatPlate {
                side_length_m,
                thickness_m,
                material_density_kg_m3,
                shield_areal_mass_kg_m2,
                ..
            } => {
                // The plate's term as it always was (a bare plate's mass is bit-identical).
                material_density_kg_m3 * side_length_m * side_length_m * thickness_m
                    + shield_areal_mass_kg_m2 * side_length_m * side_length_m
            }
            Vehicle::FixedCoefficients { mass_kg, .. } => *mass_kg,
        }
    }

    /// Reference area [m²].
    pub fn reference_area_m2(&self) -> f64 {
        match self {
            Vehicle::FlatPlate { side_length_m, .. } => side_length_m * side_length_m,
            Vehicle::FixedCoefficients {
                reference_area_m2, ..
            } => *reference_area_m2,
        }
    }

    /// Characteristic length of the Knudsen number [m].
    pub fn characteristic_length_m(&self) -> f64 {
        match self {
            Vehicle::FlatPlate { side_length_m, .. } => *side_length_m,
            Vehicle::FixedCoefficients {
                reference_area_m2, ..
            } => (4.0 * reference_area_m2 / std::f64::consts::PI).sqrt(),
        }
    }
}

/// Everything that defines one entry simulation.
#[derive(Debug, Clone)]
pub struct EntryConfig {
    pub planet: Planet,
    pub atmosphere: Arc<Atmosphere>,
    pub vehicle: Vehicle,
    /// Continuum drag coefficient (flat plates).
    pub cd_continuum: f64,
    pub transitional: TransitionalModel,
    /// Attitude, continuum drag model and re-emission temperature of a flat plate (the
    /// default: the paper's).
    pub aero_options: AeroOptions,
    pub h0_m: f64,
    pub v0_m_s: f64,
    pub gamma0_rad: f64,
    pub t0_s: f64,
    pub band_low_m: f64,
    pub band_high_m: f64,
    pub density_scale: f64,
    /// Relative tolerance of the integrator.
    pub rtol: f64,
    /// Altitudes at which to record the first downward crossing (time and speed).
    pub event_altitudes_m: Vec<f64>,
    /// Speeds at which to record the first decreasing crossing (time and altitude).
    pub event_speeds_m_s: Vec<f64>,
    /// The wind (default: none, the paper's still atmosphere).
    pub wind: WindConfig,
}

/// The density scale factors the model integrates: from 1e-30 (a vacuum, for drag-free
/// checks; the Knudsen number stays finite) to 1e3 (a thousandfold denser atmosphere; Monte
/// Carlo dispersions use tens of percent). Far beyond, the Knudsen number becomes infinite
/// (near 1e-308) or the integrator fails to converge near the ground (1e20).
pub const DENSITY_SCALE_RANGE: (f64, f64) = (1e-30, 1e3);
/// The largest planet radius, m (ten times Jupiter's): past it R0^2 overflows in the gravity
/// and the energy checks.
pub const MAX_PLANET_RADIUS_M: f64 = 1e9;
/// The largest surface gravity, m/s2 (forty times Jupiter's).
pub const MAX_SURFACE_GRAVITY_M_S2: f64 = 1e3;

/// Checks a density scale factor against [`DENSITY_SCALE_RANGE`].
pub fn check_density_scale(scale: f64) -> Result<(), ModelError> {
    let (lo, hi) = DENSITY_SCALE_RANGE;
    if scale.is_finite() && (lo..=hi).contains(&scale) {
        return Ok(());
    }
    Err(ModelError::InvalidParameter {
        name: "density_scale",
        reason: format!("must be in [{lo}, {hi}], got {scale}"),
    })
}

impl EntryConfig {
    /// The paper's Venus case (Tables 5 and 7): 25 µm × 1 cm silicon plate, face on, from
    /// 150 km at 7.237 km/s, γ0 = 0, band 47–51 km.
    pub fn chipsat_venus() -> EntryConfig {
        let planet = Planet::venus();
        EntryConfig {
            atmosphere: planet.default_atmosphere().unwrap(),
            planet,
            vehicle: Vehicle::FlatPlate {
                side_length_m: 0.01,
                thickness_m: 25e-6,
                material_density_kg_m3: 2330.0,
                angle_of_attack_rad: std::f64::consts::FRAC_PI_2,
                eta_n: 1.0,
                eta_t: 1.0,
                shield_areal_mass_kg_m2: 0.0,
            },
            cd_continuum: 1.28,
            transitional: TransitionalModel::LinearAltitude,
            aero_options: AeroOptions::default(),
            h0_m: 150e3,
            v0_m_s: 7237.0,
            gamma0_rad: 0.0,
            t0_s: 0.0,
            band_low_m: 47e3,
            band_high_m: 51e3,
            density_scale: 1.0,
            rtol: 1e-8,
            event_altitudes_m: vec![100e3],
            event_speeds_m_s: vec![1.0],
            wind: WindConfig::default(),
        }
    }

    /// The paper's Earth ChipSat case (Tables 5 and 6): from 350 km at 7.697 km/s, γ0 = 0.
    pub fn chipsat_earth() -> EntryConfig {
        let planet = Planet::earth();
        EntryConfig {
            atmosphere: planet.default_atmosphere().unwrap(),
            planet,
            h0_m: 350e3,
            v0_m_s: 7697.0,
            ..EntryConfig::chipsat_venus()
        }
    }

    /// The ARD verification case (Tables 3 and 4): 2800 kg, 2.8 m diameter, C_D = 1, C_L = 0,
    /// from 120 km at 7.5 km/s, γ0 = 1.4°.
    pub fn ard_earth() -> EntryConfig {
        EntryConfig {
            vehicle: Vehicle::FixedCoefficients {
                mass_kg: 2800.0,
                reference_area_m2: std::f64::consts::PI * 1.4 * 1.4,
                cd: 1.0,
                cl: 0.0,
            },
            h0_m: 120e3,
            v0_m_s: 7500.0,
            gamma0_rad: 1.4f64.to_radians(),
            ..EntryConfig::chipsat_earth()
        }
    }

    /// Checks every parameter; the error names the first offending one, its rule and the
    /// value, both in the parameter's SI unit ("must be > 0 m, got -2.5e-5 m").
    pub fn validate(&self) -> Result<(), ModelError> {
        /// `rule` carries its unit; `unit` is the value's ("" for a pure number).
        fn check(
            name: &'static str,
            v: f64,
            ok: bool,
            rule: &str,
            unit: &str,
        ) -> Result<(), ModelError> {
            if !v.is_finite() || !ok {
                let sep = if unit.is_empty() { "" } else { " " };
                return Err(ModelError::InvalidParameter {
                    name,
                    reason: format!("must be {rule}, got {v}{sep}{unit}"),
                });
            }
            Ok(())
        }
        let positive = |name, v: f64, unit: &str| {
            let rule = if unit.is_empty() {
                "> 0".to_string()
            } else {
                format!("> 0 {unit}")
            };
            check(name, v, v > 0.0, &rule, unit)
        };
        check(
            "planet.radius",
            self.planet.radius_m,
            self.planet.radius_m > 0.0 && self.planet.radius_m <= MAX_PLANET_RADIUS_M,
            &format!("in (0, {MAX_PLANET_RADIUS_M:e}] m"),
            "m",
        )?;
        check(
            "planet.g0",
            self.planet.g0_m_s2,
            self.planet.g0_m_s2 > 0.0 && self.planet.g0_m_s2 <= MAX_SURFACE_GRAVITY_M_S2,
            &format!("in (0, {MAX_SURFACE_GRAVITY_M_S2}] m/s2"),
            "m/s2",
        )?;
        match &self.vehicle {
            Vehicle::FlatPlate {
                side_length_m,
                thickness_m,
                material_density_kg_m3,
                angle_of_attack_rad,
                eta_n,
                eta_t,
                shield_areal_mass_kg_m2,
            } => {
                check(
                    "shield_areal_mass",
                    *shield_areal_mass_kg_m2,
                    *shield_areal_mass_kg_m2 >= 0.0,
                    ">= 0 kg/m2",
                    "kg/m2",
                )?;
                positive("side_length", *side_length_m, "m")?;
                positive("thickness", *thickness_m, "m")?;
                positive("material_density", *material_density_kg_m3, "kg/m3")?;
                check(
                    "angle_of_attack",
                    *angle_of_attack_rad,
                    *angle_of_attack_rad > 0.0
                        && *angle_of_attack_rad <= std::f64::consts::FRAC_PI_2,
                    "in (0, pi/2] rad",
                    "rad",
                )?;
                check(
                    "eta_n",
                    *eta_n,
                    (0.0..=1.0).contains(eta_n),
                    "in [0, 1]",
                    "",
                )?;
                check(
                    "eta_t",
                    *eta_t,
                    (0.0..=1.0).contains(eta_t),
                    "in [0, 1]",
                    "",
                )?;
                // Derived quantities: tiny or huge but finite dimensions must not give a zero
                // or infinite mass or area (a NaN trajectory).
                let (mass, area) = (self.vehicle.mass_kg(), self.vehicle.reference_area_m2());
                check(
                    "side_length",
                    *side_length_m,
                    mass.is_finite() && mass > 0.0 && area.is_finite() && area > 0.0,
                    &format!(
                        "such that the mass ({mass} kg) and the reference area ({area} m2) are finite and > 0"
                    ),
                    "m",
                )?;
            }
            Vehicle::FixedCoefficients {
                mass_kg,
                reference_area_m2,
                cd,
                cl,
            } => {
                positive("mass", *mass_kg, "kg")?;
                positive("reference_area", *reference_area_m2, "m2")?;
                positive("cd", *cd, "")?;
                check("cl", *cl, true, "finite", "")?;
            }
        }
        positive("cd_continuum", self.cd_continuum, "")?;
        positive(
            "wall_temperature",
            self.aero_options.wall_temperature_K,
            "K",
        )?;
        check(
            "h0",
            self.h0_m,
            self.h0_m > 0.0,
            "> 0 m (above the surface)",
            "m",
        )?;
        positive("v0", self.v0_m_s, "m/s")?;
        check(
            "gamma0",
            self.gamma0_rad,
            self.gamma0_rad.abs() <= std::f64::consts::FRAC_PI_2,
            "in [-pi/2, pi/2] rad",
            "rad",
        )?;
        check("start_time", self.t0_s, true, "finite", "s")?;
        check(
            "band_low",
            self.band_low_m,
            self.band_low_m >= 0.0,
            ">= 0 m",
            "m",
        )?;
        check(
            "band_high",
            self.band_high_m,
            self.band_high_m > self.band_low_m,
            &format!("> band_low ({} m)", self.band_low_m),
            "m",
        )?;
        check_density_scale(self.density_scale)?;
        check(
            "rtol",
            self.rtol,
            self.rtol >= 1e-14 && self.rtol <= 1e-2,
            "in [1e-14, 1e-2]",
            "",
        )?;
        for &h in &self.event_altitudes_m {
            check("event_altitudes", h, h >= 0.0, ">= 0 m", "m")?;
        }
        for &v in &self.event_speeds_m_s {
            positive("event_speeds", v, "m/s")?;
        }
        self.validate_wind(&check)
    }

    /// The wind's parameters (see [`EntryConfig::validate`]).
    fn validate_wind(&self, check: &CheckFn) -> Result<(), ModelError> {
        use std::f64::consts::{FRAC_PI_2, PI};
        let w = &self.wind;
        let speed = |name, v: f64| {
            check(
                name,
                v,
                v.abs() <= MAX_WIND_M_S,
                &format!("in [-{MAX_WIND_M_S}, {MAX_WIND_M_S}] m/s"),
                "m/s",
            )
        };
        speed("wind_horizontal", w.horizontal_m_s)?;
        speed("wind_vertical", w.vertical_m_s)?;
        check(
            "latitude",
            w.latitude_rad,
            w.latitude_rad.abs() <= FRAC_PI_2,
            "in [-pi/2, pi/2] rad",
            "rad",
        )?;
        check(
            "wind_azimuth",
            w.azimuth_rad,
            w.azimuth_rad.abs() <= PI,
            "in [-pi, pi] rad",
            "rad",
        )?;
        let t = &w.turbulence;
        check(
            "turbulence_sigma",
            t.sigma_m_s,
            (0.0..=MAX_TURBULENCE_SIGMA_M_S).contains(&t.sigma_m_s),
            &format!("in [0, {MAX_TURBULENCE_SIGMA_M_S}] m/s"),
            "m/s",
        )?;
        check(
            "turbulence_time",
            t.time_s,
            t.time_s >= MIN_TURBULENCE_TIME_S,
            &format!(">= {MIN_TURBULENCE_TIME_S} s"),
            "s",
        )?;
        check("turbulence_low", t.low_m, t.low_m >= 0.0, ">= 0 m", "m")?;
        check(
            "turbulence_high",
            t.high_m,
            t.high_m > t.low_m,
            &format!("> turbulence_low ({} m)", t.low_m),
            "m",
        )
    }
}

/// A parameter check of [`EntryConfig::validate`]: (name, value, ok, rule, unit).
type CheckFn = dyn Fn(&'static str, f64, bool, &str, &str) -> Result<(), ModelError>;

/// Planet radii above the surface beyond which a climbing chip has escaped (see the module
/// documentation).
pub const ESCAPE_CEILING_RADII: f64 = 100.0;

/// Scale heights above the table's top beyond which a start is an error, not a warning.
pub const EXTRAPOLATION_LIMIT_SCALE_HEIGHTS: f64 = 3.0;

/// How a run ended; serialized as "impact", "escaped" or "time_limit" (an error is the `Err`
/// of the run).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    /// The vehicle reached the ground.
    Impact,
    /// The vehicle left the planet (see the module documentation).
    Escaped,
    /// The time limit ended the run first.
    TimeLimit,
}

impl Outcome {
    /// "impact", "escaped" or "time_limit", as serialized.
    pub fn as_str(self) -> &'static str {
        match self {
            Outcome::Impact => "impact",
            Outcome::Escaped => "escaped",
            Outcome::TimeLimit => "time_limit",
        }
    }
}

impl fmt::Display for Outcome {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Where and why the vehicle escaped.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[allow(non_snake_case)]
pub struct Escape {
    pub time_s: f64,
    pub altitude_m: f64,
    pub speed_m_s: f64,
    /// v²/2 − g0 R0²/(R0 + h) [J/kg].
    pub specific_energy_J_kg: f64,
    /// Altitude of the apoapsis of the Kepler orbit [m]; `None` when unbound (energy ≥ 0).
    pub apoapsis_altitude_m: Option<f64>,
    /// The escape ceiling [m above the surface].
    pub ceiling_altitude_m: f64,
}

impl Escape {
    /// Why this is an escape, in words with units.
    pub fn reason(&self) -> String {
        let at = format!(
            "at t = {} s, h = {} km, v = {} m/s",
            sig(self.time_s, 6),
            sig(self.altitude_m / 1e3, 6),
            sig(self.speed_m_s, 6)
        );
        match self.apoapsis_altitude_m {
            None => format!(
                "climbing above the atmosphere with specific orbital energy {} J/kg > 0 (unbound) {at}",
                sig(self.specific_energy_J_kg, 4)
            ),
            Some(apo) if apo > self.ceiling_altitude_m => format!(
                "climbing above the atmosphere towards an apoapsis of {} km, beyond the escape ceiling of {} km ({ESCAPE_CEILING_RADII} planet radii) {at}",
                sig(apo / 1e3, 4),
                sig(self.ceiling_altitude_m / 1e3, 4)
            ),
            Some(_) => format!(
                "climbed past the escape ceiling of {} km ({ESCAPE_CEILING_RADII} planet radii) {at}",
                sig(self.ceiling_altitude_m / 1e3, 4)
            ),
        }
    }
}

/// `x` rounded to `digits` significant digits in plain notation, without trailing zeros
/// (1000, 240.2, 3225070).
fn sig(x: f64, digits: usize) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let mag = x.abs().log10().floor() as i32;
    let decimals = (digits as i32 - 1 - mag).max(0) as usize;
    let x = if mag >= digits as i32 {
        let unit = 10f64.powi(mag + 1 - digits as i32);
        (x / unit).round() * unit
    } else {
        x
    };
    let s = format!("{x:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// A run above the top of its atmosphere table: the facts of the warning (or error).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Extrapolation {
    /// The table (file path, or the built-in table's file name).
    pub table: String,
    pub top_m: f64,
    /// How far above the top [m]: the start's height, or the apoapsis's of a climb.
    pub above_top_m: f64,
    /// The density scale height of the extrapolation [m].
    pub scale_height_m: f64,
    /// A climb during the run (else the start).
    pub climbing: bool,
}

impl fmt::Display for Extrapolation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (what, apoapsis) = if self.climbing {
            ("climbs to", ", the apoapsis of its orbit")
        } else {
            ("starts", "")
        };
        write!(
            f,
            "the chip {what} {} km above the top of atmosphere table '{}' ({} km{apoapsis}): density, pressure and mean free path there are extrapolated exponentially with the top interval's scale height {} km ({} scale heights)",
            sig(self.above_top_m / 1e3, 4),
            self.table,
            sig(self.top_m / 1e3, 6),
            sig(self.scale_height_m / 1e3, 4),
            sig(self.above_top_m / self.scale_height_m, 3)
        )
    }
}

/// Errors of the entry model.
#[derive(Debug, Clone, PartialEq)]
pub enum ModelError {
    /// A parameter is out of its physical range; `name` is the parameter.
    InvalidParameter { name: &'static str, reason: String },
    /// The atmosphere could not be read or evaluated.
    Atmosphere(AtmosphereError),
    /// The integrator failed.
    Solver(CvodeError),
    /// One advance needed more than [`MAX_STEPS_PER_CALL`] internal steps.
    StepBudget(StepBudgetExceeded),
    /// A snapshot does not fit this model.
    BadSnapshot(String),
    /// The start is more than [`EXTRAPOLATION_LIMIT_SCALE_HEIGHTS`] scale heights above the
    /// top of the atmosphere table.
    Extrapolation(Extrapolation),
}

impl fmt::Display for ModelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ModelError::InvalidParameter { name, reason } => {
                write!(f, "parameter '{name}' {reason}")
            }
            ModelError::Atmosphere(e) => write!(f, "atmosphere: {e}"),
            ModelError::Solver(e) => write!(f, "integrator: {e}"),
            ModelError::StepBudget(e) => write!(f, "integrator: {e}"),
            ModelError::BadSnapshot(m) => write!(f, "state snapshot: {m}"),
            ModelError::Extrapolation(x) => write!(
                f,
                "{x}, more than the limit of {EXTRAPOLATION_LIMIT_SCALE_HEIGHTS} scale heights ({} km): extend the table upwards or start lower",
                sig(EXTRAPOLATION_LIMIT_SCALE_HEIGHTS * x.scale_height_m / 1e3, 4)
            ),
        }
    }
}

impl std::error::Error for ModelError {}

impl From<AtmosphereError> for ModelError {
    fn from(e: AtmosphereError) -> Self {
        ModelError::Atmosphere(e)
    }
}

impl From<StepBudgetExceeded> for ModelError {
    fn from(e: StepBudgetExceeded) -> Self {
        ModelError::StepBudget(e)
    }
}

impl From<CvodeError> for ModelError {
    fn from(e: CvodeError) -> Self {
        ModelError::Solver(e)
    }
}

/// Everything derived from the state at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[allow(non_snake_case)]
pub struct EntryOutputs {
    pub time_s: f64,
    pub altitude_m: f64,
    pub velocity_m_s: f64,
    pub flight_path_angle_rad: f64,
    pub downrange_m: f64,
    pub mach: f64,
    pub knudsen: f64,
    pub regime: Regime,
    pub drag_coefficient: f64,
    pub lift_coefficient: f64,
    pub ballistic_coefficient_kg_m2: f64,
    pub acceleration_load: f64,
    pub dynamic_pressure_Pa: f64,
    pub density_kg_m3: f64,
    pub temperature_K: f64,
    pub pressure_Pa: f64,
    /// Reynolds number ρ v L / μ (L: the Knudsen length; μ: Sutherland's law of the gas).
    pub reynolds: f64,
    pub time_in_band_s: f64,
    pub in_band: bool,
    pub impact: bool,
    /// Speed relative to the air (the velocity without wind) [m/s].
    #[serde(default)]
    pub airspeed_m_s: f64,
    /// The total wind applied: inputs, profile and turbulence; horizontal along the flight
    /// direction, vertical up [m/s].
    #[serde(default)]
    pub wind_horizontal_total_m_s: f64,
    #[serde(default)]
    pub wind_vertical_total_m_s: f64,
}

impl EntryOutputs {
    /// The continuous Real fields, in declaration order (time and time in band excluded).
    fn reals(&self) -> [f64; 18] {
        [
            self.altitude_m,
            self.velocity_m_s,
            self.flight_path_angle_rad,
            self.downrange_m,
            self.mach,
            self.knudsen,
            self.drag_coefficient,
            self.lift_coefficient,
            self.ballistic_coefficient_kg_m2,
            self.acceleration_load,
            self.dynamic_pressure_Pa,
            self.density_kg_m3,
            self.temperature_K,
            self.pressure_Pa,
            self.airspeed_m_s,
            self.wind_horizontal_total_m_s,
            self.wind_vertical_total_m_s,
            self.reynolds,
        ]
    }

    fn reals_mut(&mut self) -> [&mut f64; 18] {
        [
            &mut self.altitude_m,
            &mut self.velocity_m_s,
            &mut self.flight_path_angle_rad,
            &mut self.downrange_m,
            &mut self.mach,
            &mut self.knudsen,
            &mut self.drag_coefficient,
            &mut self.lift_coefficient,
            &mut self.ballistic_coefficient_kg_m2,
            &mut self.acceleration_load,
            &mut self.dynamic_pressure_Pa,
            &mut self.density_kg_m3,
            &mut self.temperature_K,
            &mut self.pressure_Pa,
            &mut self.airspeed_m_s,
            &mut self.wind_horizontal_total_m_s,
            &mut self.wind_vertical_total_m_s,
            &mut self.reynolds,
        ]
    }
}

/// Kinds of root functions, in the order of the root vector.
#[derive(Debug, Clone, Copy, PartialEq)]
enum RootKind {
    Ground,
    BandHigh,
    BandLow,
    Kn10,
    Kn01,
    Mach1,
    Altitude(usize),
    Speed(usize),
    /// The top of the atmosphere table (escape check when climbing through it).
    Top,
    /// The escape ceiling.
    Ceiling,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Aero {
    Plate(FlatPlateAero),
    Fixed { cd: f64, cl: f64 },
}

/// The ODE system seen by CVODE, with the discrete state it depends on.
struct EntryRhs {
    atm: Arc<Atmosphere>,
    r0: f64,
    g0: f64,
    mass: f64,
    area: f64,
    length: f64,
    aero: Aero,
    cd_cont: f64,
    transitional: TransitionalModel,
    attitude: Attitude,
    continuum_drag: ContinuumDrag,
    reemission: Reemission,
    /// The gas of the Reynolds number.
    viscosity: GasViscosity,
    // An input (with `Reemission::Wall`):
    wall_temperature: f64,
    band_low: f64,
    band_high: f64,
    roots: Vec<RootKind>,
    event_altitudes: Vec<f64>,
    event_speeds: Vec<f64>,
    ceiling: f64,
    /// 0: the top-of-table root is armed (h − top); ±1: it fired at this side of the top and
    /// is the constant ±1 until the chip is [`TOP_REARM_M`] away on that side (a root at a
    /// grazing crossing would otherwise be exactly zero at and just after the root, which
    /// CVODE refuses).
    top_disarmed: f64,
    // Depend on the density scale:
    density_scale: f64,
    ln_lam_kn10: f64,
    ln_lam_kn01: f64,
    h_kn10: f64,
    h_kn01: f64,
    // Discrete state:
    mode: Regime,
    frozen_cd: f64,
    frozen_cl: f64,
    /// The wind (the inputs in force are part of the discrete state).
    wind: Wind,
    /// Whether any wind can blow: false runs the paper's right-hand side.
    windy: bool,
}

/// The regularization speed ε of the γ equation with wind [m/s] (see the module
/// documentation).
const GAMMA_REGULARIZATION_M_S: f64 = 1e-6;

/// The flow relative to the air at one point.
#[derive(Debug, Clone, Copy)]
struct Air {
    /// Total wind, horizontal (along the flight direction) and vertical (up) [m/s].
    wind_h: f64,
    wind_v: f64,
    /// Air-relative velocity, horizontal and vertical [m/s].
    u: f64,
    w: f64,
    /// Airspeed [m/s].
    speed: f64,
    /// The paper's still air (the wind is zero and the speed positive).
    still: bool,
}

/// Aerodynamic evaluation at one point.
struct Aerodynamics {
    rho: f64,
    cd: f64,
    cl: f64,
}

impl EntryRhs {
    /// The flow relative to the air at time `t` and state `y`.
    #[inline]
    fn air(&self, t: f64, y: &[f64]) -> Air {
        let (h, v, gamma) = (y[0], y[1], y[2]);
        let (wind_h, wind_v) = if self.windy {
            self.wind.at(t, h)
        } else {
            (0.0, 0.0)
        };
        if wind_h == 0.0 && wind_v == 0.0 && v > 0.0 {
            return Air {
                wind_h,
                wind_v,
                u: 0.0,
                w: 0.0,
                speed: v,
                still: true,
            };
        }
        let (sg, cg) = gamma.sin_cos();
        let u = v * cg - wind_h;
        let w = -v * sg - wind_v;
        Air {
            wind_h,
            wind_v,
            u,
            w,
            speed: u.hypot(w),
            still: false,
        }
    }

    fn set_density_scale(&mut self, s: f64) {
        self.density_scale = s;
        // Kn = λ / (s L): Kn = K  ⇔  ln λ = ln(K s L).
        self.ln_lam_kn10 = (KN_FREE_MOLECULAR * s * self.length).ln();
        self.ln_lam_kn01 = (KN_CONTINUUM * s * self.length).ln();
        let top = self.atm.top_m();
        let search_top = top + 200e3;
        self.h_kn10 = self
            .atm
            .altitude_of_ln_mean_free_path(self.ln_lam_kn10, search_top)
            .unwrap_or(search_top);
        self.h_kn01 = self
            .atm
            .altitude_of_ln_mean_free_path(self.ln_lam_kn01, self.h_kn10)
            .unwrap_or(0.0);
    }

    /// The re-emission temperature for the gas temperature `gas_K`.
    #[inline]
    fn reemission_temperature(&self, gas_k: f64) -> f64 {
        match self.reemission {
            Reemission::Gas => gas_k,
            Reemission::Wall => self.wall_temperature,
        }
    }

    /// The free-molecular coefficients (Storch's, in the attitude) at speed v in `atm`.
    fn storch(&self, plate: &FlatPlateAero, v: f64, atm: &AtmState) -> (f64, f64) {
        free_molecular(
            plate,
            self.attitude,
            v,
            thermal_velocity_m_s(
                atm.gas_constant_J_kgK,
                self.reemission_temperature(atm.temperature_K),
            ),
        )
    }

    /// Whether the coefficients in the current mode depend on the wall temperature.
    fn uses_wall_temperature(&self) -> bool {
        self.reemission == Reemission::Wall
            && matches!(self.aero, Aero::Plate(_))
            && match self.mode {
                Regime::FreeMolecular => true,
                Regime::Transitional => self.transitional == TransitionalModel::SineSquaredBridge,
                Regime::Continuum => false,
            }
    }

    /// Reynolds number at (h, v) with the atmosphere `l`.
    #[inline]
    fn reynolds(&self, l: &Local<'_>, v: f64) -> f64 {
        reynolds(
            l.density_kg_m3() * self.density_scale,
            v,
            self.length,
            self.viscosity.viscosity_Pa_s(l.temperature_K()),
        )
    }

    /// The continuum (C_D, C_L) of the plate at speed v with the atmosphere `l`.
    #[inline]
    fn continuum(&self, plate: &FlatPlateAero, l: &Local<'_>, v: f64) -> (f64, f64) {
        match (self.continuum_drag, self.attitude) {
            (ContinuumDrag::Constant, Attitude::Broadside) => (self.cd_cont, 0.0),
            (ContinuumDrag::Constant, Attitude::Tumbling) => (self.cd_cont * MEAN_SIN, 0.0),
            (ContinuumDrag::Disc, attitude) => {
                let a = l.sound_speed_m_s();
                let flow = ContinuumFlow {
                    reynolds: self.reynolds(l, v),
                    mach: v / a,
                    gamma: a * a / (l.gas_constant_J_kgK() * l.temperature_K()),
                };
                disc_coefficients(&flow, attitude, plate.angle_of_attack_rad)
            }
        }
    }

    /// Density (scaled) and (C_D, C_L) at (h, v), evaluating only what the coefficients need.
    #[inline]
    fn aerodynamics(&self, h: f64, v: f64) -> Aerodynamics {
        let l = self.atm.local(h.max(0.0));
        let (cd, cl) = self.coefficients(&l, h, v);
        Aerodynamics {
            rho: l.density_kg_m3() * self.density_scale,
            cd,
            cl,
        }
    }

    /// (C_D, C_L) in the current mode, with the atmosphere `l` at altitude `h`.
    #[inline]
    fn coefficients(&self, l: &Local<'_>, h: f64, v: f64) -> (f64, f64) {
        let storch = |plate: &FlatPlateAero| {
            free_molecular(
                plate,
                self.attitude,
                v,
                thermal_velocity_m_s(
                    l.gas_constant_J_kgK(),
                    self.reemission_temperature(l.temperature_K()),
                ),
            )
        };
        match &self.aero {
            Aero::Fixed { cd, cl } => (*cd, *cl),
            Aero::Plate(plate) => match self.mode {
                Regime::FreeMolecular => storch(plate),
                Regime::Continuum => self.continuum(plate, l, v),
                Regime::Transitional => {
                    // The bridges end at the continuum value (C_L = 0 in the paper's model,
                    // where `cl_c + (x − cl_c) w` is `x w` bit for bit).
                    let (cd_c, cl_c) = self.continuum(plate, l, v);
                    match self.transitional {
                        TransitionalModel::LinearAltitude => {
                            let w =
                                ((h - self.h_kn01) / (self.h_kn10 - self.h_kn01)).clamp(0.0, 1.0);
                            (
                                cd_c + (self.frozen_cd - cd_c) * w,
                                cl_c + (self.frozen_cl - cl_c) * w,
                            )
                        }
                        TransitionalModel::SineSquaredBridge => {
                            let (cd_fm, cl_fm) = storch(plate);
                            let knudsen = l.mean_free_path_m() / (self.density_scale * self.length);
                            let w = sine_squared_weight(knudsen);
                            (cd_c + (cd_fm - cd_c) * w, cl_c + (cl_fm - cl_c) * w)
                        }
                    }
                }
            },
        }
    }

    /// Whether any part of the wind can be nonzero.
    fn wind_can_blow(&self) -> bool {
        let w = &self.wind;
        w.model != WindModel::None
            || w.turbulence.is_some()
            || w.horizontal_input_m_s != 0.0
            || w.vertical_input_m_s != 0.0
    }

    fn regime_at(&self, h: f64) -> Result<Regime, AtmosphereError> {
        let lam = self.atm.ln_mean_free_path(h)?.exp();
        Ok(Regime::from_knudsen(
            lam / (self.density_scale * self.length),
        ))
    }

    /// Sets the discrete mode for a start (or restart after a scale change) at altitude `h`
    /// and airspeed `v`.
    fn start_mode(&mut self, h: f64, v: f64) -> Result<(), AtmosphereError> {
        let new_mode = self.regime_at(h)?;
        if new_mode == Regime::Transitional && self.mode != Regime::Transitional {
            if let Aero::Plate(plate) = self.aero {
                let atm = self.atm.at(h)?;
                (self.frozen_cd, self.frozen_cl) = self.storch(&plate, v, &atm);
            }
        }
        self.mode = new_mode;
        Ok(())
    }
}

impl OdeSystem for EntryRhs {
    #[inline]
    fn rhs(&mut self, t: f64, y: &[f64], yd: &mut [f64]) -> RhsResult {
        let (h, v, gamma) = (y[0], y[1], y[2]);
        if self.windy {
            self.wind.prepare(t);
        }
        let air = self.air(t, y);
        let a = self.aerodynamics(h, air.speed);
        let r = self.r0 + h;
        let g = self.g0 * self.r0 * self.r0 / (r * r);
        let (sg, cg) = gamma.sin_cos();
        yd[0] = -v * sg;
        if air.still {
            let q_over_m = 0.5 * a.rho * v * v * self.area / self.mass;
            yd[1] = -q_over_m * a.cd + g * sg;
            yd[2] = (g * cg - q_over_m * a.cl - v * v * cg / r) / v.max(1e-9);
        } else {
            let k = 0.5 * a.rho * air.speed * self.area / self.mass;
            let p = air.u * cg - air.w * sg;
            let q = air.u * sg + air.w * cg;
            let eps = GAMMA_REGULARIZATION_M_S;
            yd[1] = -k * (a.cd * p + a.cl * q) + g * sg;
            yd[2] = (g * cg + k * (a.cd * q - a.cl * p)) * v / (v * v + eps * eps) - v * cg / r;
        }
        yd[3] = v * cg * self.r0 / r;
        if yd.iter().all(|d| d.is_finite()) {
            RhsResult::Ok
        } else {
            RhsResult::Recoverable
        }
    }

    fn n_roots(&self) -> usize {
        self.roots.len()
    }

    fn roots(&mut self, t: f64, y: &[f64], g: &mut [f64]) -> RhsResult {
        let (h, v) = (y[0], y[1]);
        if self.windy {
            self.wind.prepare(t);
        }
        let airspeed = self.air(t, y).speed;
        let l = self.atm.local(h.max(0.0));
        let ln_lam = l.ln_mean_free_path();
        for (gi, kind) in g.iter_mut().zip(&self.roots) {
            *gi = match *kind {
                RootKind::Ground => h,
                RootKind::BandHigh => h - self.band_high,
                RootKind::BandLow => h - self.band_low,
                RootKind::Kn10 => ln_lam - self.ln_lam_kn10,
                RootKind::Kn01 => ln_lam - self.ln_lam_kn01,
                RootKind::Mach1 => airspeed / l.sound_speed_m_s() - 1.0,
                RootKind::Altitude(i) => h - self.event_altitudes[i],
                RootKind::Speed(i) => v - self.event_speeds[i],
                RootKind::Top if self.top_disarmed != 0.0 => self.top_disarmed,
                RootKind::Top => h - self.atm.top_m(),
                RootKind::Ceiling => h - self.ceiling,
            };
        }
        RhsResult::Ok
    }
}

/// One crossing of a requested altitude.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AltitudeCrossing {
    pub altitude_m: f64,
    pub time_s: f64,
    pub speed_m_s: f64,
}

/// One crossing of a requested speed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SpeedCrossing {
    pub speed_m_s: f64,
    pub time_s: f64,
    pub altitude_m: f64,
}

/// Mission metrics (names are part of the product's interfaces).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// Time from the start to ground impact, if it happened.
    pub time_to_ground_s: Option<f64>,
    /// Time spent inside the altitude band (the paper's useful time).
    pub useful_time_s: f64,
    pub peak_acceleration_load: f64,
    pub peak_acceleration_altitude_m: f64,
    pub peak_acceleration_time_s: f64,
    /// Altitude of the first decreasing Mach 1 crossing.
    pub mach1_altitude_m: Option<f64>,
    /// Altitude of the first downward Kn = 10 crossing.
    pub kn10_altitude_m: Option<f64>,
    /// Altitude of the first downward Kn = 0.1 crossing.
    pub kn01_altitude_m: Option<f64>,
    /// First downward crossings of the requested altitudes (same order as requested; `None`
    /// where not reached).
    pub altitude_crossings: Vec<Option<AltitudeCrossing>>,
    /// First decreasing crossings of the requested speeds.
    pub speed_crossings: Vec<Option<SpeedCrossing>>,
    pub final_time_s: f64,
    pub final_altitude_m: f64,
    /// How the run ended; `None` while it runs.
    #[serde(default)]
    pub outcome: Option<Outcome>,
    /// Where and why the vehicle escaped (outcome `escaped`).
    #[serde(default)]
    pub escape: Option<Escape>,
    /// Time of the first entry into the altitude band; `None`: the band was never reached.
    #[serde(default)]
    pub band_entry_time_s: Option<f64>,
    /// Warnings of the run (the atmosphere table extrapolated above its top), each once.
    #[serde(default)]
    pub warnings: Vec<String>,
}

/// Tracks the peak acceleration load over the integrator's step ends, refined by a parabola
/// through the three samples around a local maximum.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
struct PeakTracker {
    prev: [(f64, f64, f64); 2], // (t, load, h) of the last two samples, oldest first
    count: u32,
    best: (f64, f64, f64),
}

impl PeakTracker {
    fn new() -> Self {
        PeakTracker {
            prev: [(0.0, 0.0, 0.0); 2],
            count: 0,
            best: (0.0, -1.0, 0.0),
        }
    }

    fn add(&mut self, s: (f64, f64, f64)) {
        if s.1 > self.best.1 {
            self.best = s;
        }
        if self.count >= 2 {
            let [a, b] = self.prev;
            if b.1 >= a.1 && b.1 > s.1 && b.1 >= self.best.1 && a.0 < b.0 && b.0 < s.0 {
                self.best = parabola_peak(a, b, s);
            }
        }
        self.prev = [self.prev[1], s];
        self.count = self.count.saturating_add(1);
    }
}

/// Vertex of the parabola through three (t, f, h) samples; h is interpolated on the same
/// parabola in t.
fn parabola_peak(a: (f64, f64, f64), b: (f64, f64, f64), c: (f64, f64, f64)) -> (f64, f64, f64) {
    let (t0, f0, _) = a;
    let (t1, f1, _) = b;
    let (t2, f2, _) = c;
    let num = (t1 - t0).powi(2) * (f1 - f2) - (t1 - t2).powi(2) * (f1 - f0);
    let den = (t1 - t0) * (f1 - f2) - (t1 - t2) * (f1 - f0);
    if den == 0.0 {
        return b;
    }
    let t = (t1 - 0.5 * num / den).clamp(t0, t2);
    let lagrange = |y0: f64, y1: f64, y2: f64| {
        y0 * (t - t1) * (t - t2) / ((t0 - t1) * (t0 - t2))
            + y1 * (t - t0) * (t - t2) / ((t1 - t0) * (t1 - t2))
            + y2 * (t - t0) * (t - t1) / ((t2 - t0) * (t2 - t1))
    };
    (t, lagrange(f0, f1, f2).max(f1), lagrange(a.2, b.2, c.2))
}

/// Discrete state and accumulators of a simulation (everything an FMU state must hold besides
/// time, continuous state and parameters).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[allow(non_snake_case)]
pub struct EntrySnapshot {
    pub t_s: f64,
    pub y: [f64; 4],
    pub mode: Regime,
    pub frozen_cd: f64,
    pub frozen_cl: f64,
    pub density_scale: f64,
    /// The wall temperature input [K] (see [`EntrySim::set_wall_temperature`]).
    #[serde(default = "default_wall_temperature")]
    pub wall_temperature_K: f64,
    pub in_band: bool,
    pub band_entry_time_s: f64,
    pub band_time_accumulated_s: f64,
    pub impact: bool,
    #[serde(default)]
    pub escaped: bool,
    #[serde(default)]
    pub climbed_above_top: bool,
    #[serde(default)]
    top_disarmed: f64,
    peak: PeakTracker,
    pub metrics: Metrics,
    /// The wind inputs in force [m/s] (the turbulence is a function of the parameters and
    /// the time: nothing of it to save).
    #[serde(default)]
    pub wind_horizontal_input_m_s: f64,
    #[serde(default)]
    pub wind_vertical_input_m_s: f64,
}

fn default_wall_temperature() -> f64 {
    crate::aero::DEFAULT_WALL_TEMPERATURE_K
}

/// Result of advancing the simulation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Advance {
    /// The requested time was reached.
    Reached,
    /// The vehicle hit the ground at this time, before (or at) the requested time.
    Impact(f64),
    /// The vehicle escaped at this time ([`Metrics::escape`] says why).
    Escaped(f64),
}

/// How far from the table's top (on the side it crossed to) the top root is armed again [m].
const TOP_REARM_M: f64 = 1000.0;

/// How far CVODE is told to aim in one-step mode (only used for its first-step estimate).
const STEP_HORIZON_S: f64 = 1e6;

/// The most CVODE steps one [`EntrySim::advance_to`] (one FMU doStep) takes: 25 times what
/// the whole default Venus entry needs in one call (about 4 000 steps). Past it the call fails
/// with [`ModelError::StepBudget`]: a huge communication step (1e15 s in orbit) returns after
/// bounded work instead of never.
pub const MAX_STEPS_PER_CALL: u64 = 100_000;

/// A running entry simulation: advance it to any time, read its outputs, save and restore it.
pub struct EntrySim {
    cv: Cvode<EntryRhs>,
    /// Start time of the simulation.
    t0: f64,
    t: f64,
    y: [f64; 4],
    in_band: bool,
    band_entry_time: f64,
    band_time_acc: f64,
    impact: bool,
    escaped: bool,
    /// A climb above the table's top was warned about.
    climbed_above_top: bool,
    peak: PeakTracker,
    metrics: Metrics,
    pending_root: Option<f64>,
    pending_sample: Option<(f64, f64, f64)>,
    stats_before_reinit: SolverStats,
    /// Model Exchange: the event indicators at the last event (or the first evaluation after a
    /// start or restore); a sign change since is a root.
    me_last_indicators: Option<Vec<f64>>,
}

impl EntrySim {
    /// Builds the simulation at its initial state.
    pub fn new(cfg: &EntryConfig) -> Result<EntrySim, ModelError> {
        cfg.validate()?;
        cfg.atmosphere.at(cfg.h0_m)?;
        let mut warnings = Vec::new();
        let top = cfg.atmosphere.top_m();
        if cfg.h0_m > top {
            let x = Extrapolation {
                table: cfg.atmosphere.name().to_string(),
                top_m: top,
                above_top_m: cfg.h0_m - top,
                scale_height_m: cfg.atmosphere.top_scale_height_m(),
                climbing: false,
            };
            if x.above_top_m > EXTRAPOLATION_LIMIT_SCALE_HEIGHTS * x.scale_height_m {
                return Err(ModelError::Extrapolation(x));
            }
            warnings.push(x.to_string());
        }
        let vehicle = &cfg.vehicle;
        let aero = match vehicle {
            Vehicle::FlatPlate {
                angle_of_attack_rad,
                eta_n,
                eta_t,
                ..
            } => Aero::Plate(FlatPlateAero {
                angle_of_attack_rad: *angle_of_attack_rad,
                eta_n: *eta_n,
                eta_t: *eta_t,
            }),
            Vehicle::FixedCoefficients { cd, cl, .. } => Aero::Fixed { cd: *cd, cl: *cl },
        };
        let mut roots = vec![
            RootKind::Ground,
            RootKind::BandHigh,
            RootKind::BandLow,
            RootKind::Kn10,
            RootKind::Kn01,
            RootKind::Mach1,
            RootKind::Top,
            RootKind::Ceiling,
        ];
        roots.extend((0..cfg.event_altitudes_m.len()).map(RootKind::Altitude));
        roots.extend((0..cfg.event_speeds_m_s.len()).map(RootKind::Speed));
        let mut rhs = EntryRhs {
            atm: cfg.atmosphere.clone(),
            r0: cfg.planet.radius_m,
            g0: cfg.planet.g0_m_s2,
            mass: vehicle.mass_kg(),
            area: vehicle.reference_area_m2(),
            length: vehicle.characteristic_length_m(),
            aero,
            cd_cont: cfg.cd_continuum,
            transitional: cfg.transitional,
            attitude: cfg.aero_options.attitude,
            continuum_drag: cfg.aero_options.continuum_drag,
            reemission: cfg.aero_options.reemission,
            viscosity: GasViscosity::of_planet(
                &cfg.planet.name,
                cfg.atmosphere.at(cfg.h0_m)?.gas_constant_J_kgK,
            ),
            wall_temperature: cfg.aero_options.wall_temperature_K,
            band_low: cfg.band_low_m,
            band_high: cfg.band_high_m,
            roots,
            event_altitudes: cfg.event_altitudes_m.clone(),
            event_speeds: cfg.event_speeds_m_s.clone(),
            ceiling: ESCAPE_CEILING_RADII * cfg.planet.radius_m,
            top_disarmed: 0.0,
            density_scale: 1.0,
            ln_lam_kn10: 0.0,
            ln_lam_kn01: 0.0,
            h_kn10: 0.0,
            h_kn01: 0.0,
            mode: Regime::FreeMolecular,
            frozen_cd: 0.0,
            frozen_cl: 0.0,
            wind: Wind::new(&cfg.wind, cfg.t0_s),
            windy: false,
        };
        rhs.windy = rhs.wind_can_blow();
        rhs.set_density_scale(cfg.density_scale);
        let y0 = [cfg.h0_m, cfg.v0_m_s, cfg.gamma0_rad, 0.0];
        rhs.wind.prepare(cfg.t0_s);
        let airspeed0 = rhs.air(cfg.t0_s, &y0).speed;
        rhs.start_mode(cfg.h0_m, airspeed0)?;
        let mut opts = CvodeOptions::new(4, cfg.rtol, 0.0);
        // Absolute tolerances: 1 m of altitude and downrange, 1 mm/s of speed, 1 µrad of angle,
        // each times rtol.
        opts.atol = vec![cfg.rtol, cfg.rtol * 1e-3, cfg.rtol * 1e-6, cfg.rtol];
        let n_roots = rhs.roots.len();
        let cv = Cvode::new(rhs, cfg.t0_s, &y0, &opts)?;
        let in_band = cfg.h0_m >= cfg.band_low_m && cfg.h0_m <= cfg.band_high_m;
        let band_entry_time_s = in_band.then_some(cfg.t0_s);
        let mut sim = EntrySim {
            cv,
            t0: cfg.t0_s,
            t: cfg.t0_s,
            y: y0,
            in_band,
            band_entry_time: cfg.t0_s,
            band_time_acc: 0.0,
            impact: false,
            escaped: false,
            climbed_above_top: false,
            peak: PeakTracker::new(),
            metrics: Metrics {
                time_to_ground_s: None,
                useful_time_s: 0.0,
                peak_acceleration_load: 0.0,
                peak_acceleration_altitude_m: cfg.h0_m,
                peak_acceleration_time_s: cfg.t0_s,
                mach1_altitude_m: None,
                kn10_altitude_m: None,
                kn01_altitude_m: None,
                altitude_crossings: vec![None; cfg.event_altitudes_m.len()],
                speed_crossings: vec![None; cfg.event_speeds_m_s.len()],
                final_time_s: cfg.t0_s,
                final_altitude_m: cfg.h0_m,
                outcome: None,
                escape: None,
                band_entry_time_s,
                warnings,
            },
            pending_root: None,
            pending_sample: None,
            stats_before_reinit: SolverStats::default(),
            me_last_indicators: None,
        };
        debug_assert_eq!(n_roots, sim.cv.system().roots.len());
        let s = sim.sample(cfg.t0_s, &y0);
        sim.peak.add(s);
        // A start at or above the top, not descending, that escapes: no root would see it.
        if cfg.h0_m >= top && cfg.gamma0_rad <= 0.0 {
            if let (Some(e), _) = sim.escape_at(cfg.t0_s, &y0, false) {
                sim.escaped = true;
                sim.metrics.escape = Some(e);
                sim.metrics.outcome = Some(Outcome::Escaped);
            }
        }
        sim.update_metrics();
        Ok(sim)
    }

    fn sample(&self, t: f64, y: &[f64]) -> (f64, f64, f64) {
        (t, self.load(t, y), y[0])
    }

    fn load(&self, t: f64, y: &[f64]) -> f64 {
        let rhs = self.cv.system();
        let airspeed = rhs.air(t, y).speed;
        let a = rhs.aerodynamics(y[0], airspeed);
        let q = 0.5 * a.rho * airspeed * airspeed;
        q * rhs.area * a.cd.hypot(a.cl) / (rhs.mass * rhs.g0)
    }

    /// Current (communication) time [s].
    pub fn time_s(&self) -> f64 {
        self.t
    }

    /// Continuous state (h, v, γ, x) at [`EntrySim::time_s`].
    pub fn state(&self) -> [f64; 4] {
        self.y
    }

    /// True once the ground was hit.
    pub fn impacted(&self) -> bool {
        self.impact
    }

    /// True once the vehicle escaped ([`Metrics::escape`] says why).
    pub fn escaped(&self) -> bool {
        self.escaped
    }

    /// How the run ended: impact or escape; `None` while it runs.
    pub fn outcome(&self) -> Option<Outcome> {
        self.metrics.outcome
    }

    /// Time spent in the altitude band up to now [s].
    pub fn time_in_band_s(&self) -> f64 {
        self.band_time_acc
            + if self.in_band {
                self.t - self.band_entry_time
            } else {
                0.0
            }
    }

    /// The current density scale factor.
    pub fn density_scale(&self) -> f64 {
        self.cv.system().density_scale
    }

    /// The integrator's warnings since the last call (messages SUNDIALS would have printed),
    /// for the caller's log.
    pub fn take_warnings(&mut self) -> Vec<String> {
        self.cv.take_warnings()
    }

    /// Cumulative integrator statistics.
    pub fn stats(&self) -> SolverStats {
        self.stats_before_reinit + self.cv.stats()
    }

    /// Advances the simulation to `t_s` (or to ground impact). The integrator steps at its own
    /// pace and may run ahead; the state at `t_s` comes from its interpolant, so the
    /// communication grid does not change the solution.
    ///
    /// All or nothing: a call that fails (its internal-step budget spent, an integrator or
    /// right-hand-side failure) puts the simulation back where it was (at the cost of an
    /// integrator restart there), so that the caller may retry with a shorter interval.
    pub fn advance_to(&mut self, t_s: f64) -> Result<Advance, ModelError> {
        all_or_nothing(self, Self::capture, Self::restore, |sim| {
            sim.run(t_s, false)
        })
    }

    /// Advances to the end of the integrator's next internal step (or event), but not beyond
    /// `t_max_s`. Used to record a trajectory at the solver's own points.
    pub fn advance_one_step(&mut self, t_max_s: f64) -> Result<Advance, ModelError> {
        self.run(t_max_s, true)
    }

    fn run(&mut self, t_target: f64, single: bool) -> Result<Advance, ModelError> {
        if self.impact {
            return Ok(Advance::Impact(self.t));
        }
        if self.escaped {
            return Ok(Advance::Escaped(self.t));
        }
        // Not before the current time, NaN included.
        if t_target.partial_cmp(&self.t).is_none_or(Ordering::is_lt) {
            return Err(ModelError::InvalidParameter {
                name: "time",
                reason: format!(
                    "must not go backwards: requested {t_target} s at {} s",
                    self.t
                ),
            });
        }
        let mut target = t_target;
        let mut budget = StepBudget::new(self.t, t_target, MAX_STEPS_PER_CALL);
        loop {
            if let Some(s) = self.pending_sample {
                if s.0 <= target {
                    self.peak.add(s);
                    self.pending_sample = None;
                }
            }
            if let Some(tr) = self.pending_root {
                if tr <= target {
                    self.pending_root = None;
                    self.handle_root(tr)?;
                    if self.impact {
                        self.update_metrics();
                        return Ok(Advance::Impact(tr));
                    }
                    if self.escaped {
                        self.update_metrics();
                        return Ok(Advance::Escaped(tr));
                    }
                    if single {
                        target = tr;
                        break;
                    }
                    continue;
                }
                break;
            }
            if self.cv.reached(target) {
                break;
            }
            budget.charge(self.cv.time(), self.cv.last_step())?;
            let ev = self.cv.step(self.cv.time() + STEP_HORIZON_S)?;
            let te = ev.time();
            let rhs = self.cv.system();
            if rhs.top_disarmed != 0.0
                && (self.cv.state()[0] - rhs.atm.top_m()) * rhs.top_disarmed > TOP_REARM_M
            {
                self.cv.system_mut().top_disarmed = 0.0;
            }
            let s = self.sample(te, self.cv.state());
            if te <= target {
                self.peak.add(s);
            } else {
                self.pending_sample = Some(s);
            }
            if let StepEvent::Root(tr) = ev {
                self.pending_root = Some(tr);
            }
            if single && te <= target {
                target = te;
                if self.pending_root.is_none() {
                    break;
                }
            }
        }
        if self.cv.is_at(target) {
            self.y.copy_from_slice(self.cv.state());
        } else {
            self.cv.dky(target, 0, &mut self.y)?;
        }
        self.t = target;
        self.update_metrics();
        Ok(Advance::Reached)
    }

    fn handle_root(&mut self, tr: f64) -> Result<(), ModelError> {
        let info: Vec<i32> = self.cv.root_info().to_vec();
        let y: [f64; 4] = self.cv.state().try_into().expect("4 states");
        let reinit = self.apply_roots(tr, y, &info)?;
        if reinit && !self.impact && !self.escaped {
            self.restart_integrator(false)?;
        }
        Ok(())
    }

    /// The discrete changes of the roots `info` (CVODE's root directions, in the order of the
    /// root vector: -1 decreasing, +1 increasing, 0 none) at (tr, y): regime switches (with
    /// the Kn = 10 freeze of the coefficients), band flags and band time, crossings, impact,
    /// escape. Returns whether the right-hand side changed (the regime). Shared by the
    /// Co-Simulation driver ([`EntrySim::advance_to`]) and Model Exchange
    /// ([`EntrySim::me_event`]).
    fn apply_roots(&mut self, tr: f64, y: [f64; 4], info: &[i32]) -> Result<bool, ModelError> {
        let (h, v) = (y[0], y[1]);
        let airspeed = self.cv.system().air(tr, &y).speed;
        let mut escape = None;
        let mut reinit = false;
        for (i, dir) in info.iter().enumerate() {
            if *dir == 0 {
                continue;
            }
            let down = *dir < 0;
            let kind = self.cv.system().roots[i];
            match kind {
                RootKind::Ground => {
                    if down {
                        self.impact = true;
                        self.metrics.time_to_ground_s = Some(tr - self.t0);
                        self.metrics.outcome = Some(Outcome::Impact);
                    }
                }
                RootKind::BandHigh | RootKind::BandLow => {
                    let entering = (kind == RootKind::BandHigh) == down;
                    if entering && !self.in_band {
                        self.in_band = true;
                        self.band_entry_time = tr;
                        self.metrics.band_entry_time_s.get_or_insert(tr);
                    } else if !entering && self.in_band {
                        self.band_time_acc += tr - self.band_entry_time;
                        self.in_band = false;
                    }
                }
                RootKind::Kn10 => {
                    let rhs = self.cv.system_mut();
                    if down && rhs.mode == Regime::FreeMolecular {
                        if let Aero::Plate(plate) = rhs.aero {
                            let atm = rhs.atm.at(h.max(0.0))?;
                            (rhs.frozen_cd, rhs.frozen_cl) = rhs.storch(&plate, airspeed, &atm);
                        }
                        rhs.mode = Regime::Transitional;
                        reinit = true;
                        self.metrics.kn10_altitude_m.get_or_insert(h);
                    } else if !down && rhs.mode == Regime::Transitional {
                        rhs.mode = Regime::FreeMolecular;
                        reinit = true;
                    }
                }
                RootKind::Kn01 => {
                    let rhs = self.cv.system_mut();
                    if down && rhs.mode == Regime::Transitional {
                        rhs.mode = Regime::Continuum;
                        reinit = true;
                        self.metrics.kn01_altitude_m.get_or_insert(h);
                    } else if !down && rhs.mode == Regime::Continuum {
                        rhs.mode = Regime::Transitional;
                        reinit = true;
                    }
                }
                RootKind::Mach1 => {
                    if down {
                        self.metrics.mach1_altitude_m.get_or_insert(h);
                    }
                }
                RootKind::Altitude(k) => {
                    if down && self.metrics.altitude_crossings[k].is_none() {
                        let altitude_m = self.cv.system().event_altitudes[k];
                        self.metrics.altitude_crossings[k] = Some(AltitudeCrossing {
                            altitude_m,
                            time_s: tr,
                            speed_m_s: v,
                        });
                    }
                }
                RootKind::Speed(k) => {
                    if down && self.metrics.speed_crossings[k].is_none() {
                        let speed_m_s = self.cv.system().event_speeds[k];
                        self.metrics.speed_crossings[k] = Some(SpeedCrossing {
                            speed_m_s,
                            time_s: tr,
                            altitude_m: h,
                        });
                    }
                }
                RootKind::Top => {
                    self.cv.system_mut().top_disarmed = if down { -1.0 } else { 1.0 };
                    if !down {
                        escape = self.climb(tr, &y, false);
                    }
                }
                RootKind::Ceiling if !down => escape = self.climb(tr, &y, true),
                RootKind::Ceiling => {}
            }
        }
        self.t = tr;
        self.y = y;
        if let Some(e) = escape {
            if !self.impact {
                self.escaped = true;
                self.metrics.escape = Some(e);
                self.metrics.outcome = Some(Outcome::Escaped);
            }
        }
        Ok(reinit)
    }

    /// The escape at (tr, y), if the chip, climbing there above the table's top, escapes
    /// (see the module documentation; `ceiling_crossed`: it climbed past the ceiling), and
    /// the altitude of its Kepler apoapsis (`None`: unbound).
    fn escape_at(
        &self,
        tr: f64,
        y: &[f64; 4],
        ceiling_crossed: bool,
    ) -> (Option<Escape>, Option<f64>) {
        let rhs = self.cv.system();
        let (h, v, gamma) = (y[0], y[1], y[2]);
        let mu = rhs.g0 * rhs.r0 * rhs.r0;
        let r = rhs.r0 + h;
        let energy = 0.5 * v * v - mu / r;
        let apoapsis_altitude_m = (energy < 0.0).then(|| {
            // a = −μ/(2E), e² = 1 + 2 E (r v cos γ)² / μ², r_a = a (1 + e).
            let a = -mu / (2.0 * energy);
            let l = r * v * gamma.cos();
            let e = (1.0 + 2.0 * energy * l * l / (mu * mu)).max(0.0).sqrt();
            a * (1.0 + e) - rhs.r0
        });
        let escaped = ceiling_crossed || apoapsis_altitude_m.is_none_or(|apo| apo > rhs.ceiling);
        let escape = escaped.then_some(Escape {
            time_s: tr,
            altitude_m: h,
            speed_m_s: v,
            specific_energy_J_kg: energy,
            apoapsis_altitude_m,
            ceiling_altitude_m: rhs.ceiling,
        });
        (escape, apoapsis_altitude_m)
    }

    /// A climb through the table's top (or the ceiling) at (tr, y): the escape, if it is one;
    /// otherwise the warning of a climb above the top, once.
    fn climb(&mut self, tr: f64, y: &[f64; 4], ceiling_crossed: bool) -> Option<Escape> {
        let (escape, apoapsis_altitude_m) = self.escape_at(tr, y, ceiling_crossed);
        if escape.is_some() {
            return escape;
        }
        if !self.climbed_above_top {
            self.climbed_above_top = true;
            let atm = &self.cv.system().atm;
            let top = atm.top_m();
            let x = Extrapolation {
                table: atm.name().to_string(),
                top_m: top,
                above_top_m: apoapsis_altitude_m.unwrap_or(y[0]) - top,
                scale_height_m: atm.top_scale_height_m(),
                climbing: true,
            };
            self.metrics.warnings.push(x.to_string());
        }
        None
    }

    /// Restarts CVODE at the communication point (t, y), discarding any look-ahead. With
    /// `fresh`, the SUNDIALS objects are rebuilt, so that no step history survives (snapshots:
    /// the live instance and a restored one then continue identically).
    fn restart_integrator(&mut self, fresh: bool) -> Result<(), ModelError> {
        self.stats_before_reinit = self.stats_before_reinit + self.cv.stats();
        self.pending_root = None;
        self.pending_sample = None;
        let y = self.y;
        if fresh {
            self.cv.recreate(self.t, &y)?;
        } else {
            self.cv.reinit(self.t, &y)?;
        }
        Ok(())
    }

    fn update_metrics(&mut self) {
        self.metrics.useful_time_s = self.time_in_band_s();
        let (t, load, h) = self.peak.best;
        self.metrics.peak_acceleration_load = load.max(0.0);
        self.metrics.peak_acceleration_time_s = t;
        self.metrics.peak_acceleration_altitude_m = h;
        self.metrics.final_time_s = self.t;
        self.metrics.final_altitude_m = self.y[0];
    }

    /// Mission metrics up to now.
    pub fn metrics(&self) -> &Metrics {
        &self.metrics
    }

    /// Changes the density scale factor at the current time. The integrator restarts from the
    /// current state, and the flow regime is re-evaluated for the new Knudsen number.
    pub fn set_density_scale(&mut self, scale: f64) -> Result<(), ModelError> {
        check_density_scale(scale)?;
        if scale == self.density_scale() || self.impact || self.escaped {
            return Ok(());
        }
        let (t, y) = (self.t, self.y);
        let rhs = self.cv.system_mut();
        rhs.set_density_scale(scale);
        let airspeed = rhs.air(t, &y).speed;
        rhs.start_mode(y[0], airspeed)?;
        self.restart_integrator(false)
    }

    /// The wind inputs in force (horizontal along the flight direction, vertical up) [m/s].
    pub fn wind_inputs(&self) -> (f64, f64) {
        let w = &self.cv.system().wind;
        (w.horizontal_input_m_s, w.vertical_input_m_s)
    }

    /// Changes the wind inputs at the current time (held until the next change). The
    /// integrator restarts from the current state (its history belongs to the old wind).
    pub fn set_wind_inputs(
        &mut self,
        horizontal_m_s: f64,
        vertical_m_s: f64,
    ) -> Result<(), ModelError> {
        for (name, x) in [
            ("wind_horizontal", horizontal_m_s),
            ("wind_vertical", vertical_m_s),
        ] {
            if !(x.is_finite() && x.abs() <= MAX_WIND_M_S) {
                return Err(ModelError::InvalidParameter {
                    name,
                    reason: format!(
                        "must be in [-{MAX_WIND_M_S}, {MAX_WIND_M_S}] m/s, got {x} m/s"
                    ),
                });
            }
        }
        if (horizontal_m_s, vertical_m_s) == self.wind_inputs() || self.impact || self.escaped {
            return Ok(());
        }
        let rhs = self.cv.system_mut();
        rhs.wind.horizontal_input_m_s = horizontal_m_s;
        rhs.wind.vertical_input_m_s = vertical_m_s;
        rhs.windy = rhs.wind_can_blow();
        self.restart_integrator(false)
    }

    /// The current wall temperature input [K].
    #[allow(non_snake_case)]
    pub fn wall_temperature_K(&self) -> f64 {
        self.cv.system().wall_temperature
    }

    /// Changes the wall temperature (the input of [`Reemission::Wall`]) at the current time;
    /// it holds until the next change. The integrator restarts from the current state when the
    /// value changes and the coefficients of the current flow regime depend on it (free
    /// molecular flow, and the transitional sine-squared bridge; the paper's linear rule uses
    /// only the value frozen at the Kn = 10 crossing); otherwise nothing else changes.
    #[allow(non_snake_case)]
    pub fn set_wall_temperature(&mut self, temperature_K: f64) -> Result<(), ModelError> {
        if !(temperature_K.is_finite() && temperature_K > 0.0) {
            return Err(ModelError::InvalidParameter {
                name: "wall_temperature",
                reason: format!("must be > 0 K, got {temperature_K} K"),
            });
        }
        let rhs = self.cv.system_mut();
        if temperature_K == rhs.wall_temperature {
            return Ok(());
        }
        rhs.wall_temperature = temperature_K;
        if rhs.uses_wall_temperature() && !self.impact && !self.escaped {
            self.restart_integrator(false)?;
        }
        Ok(())
    }

    /// The outputs at the current time.
    pub fn outputs(&self) -> EntryOutputs {
        self.outputs_at(self.t, &self.y)
    }

    /// The time derivative of the state (h, v, gamma, downrange) at the current time, from the
    /// integrator's interpolant (CVodeGetDky, k = 1); the right-hand side itself before the
    /// integrator's first step since its last (re)start, when there is no interpolant yet.
    pub fn state_rate(&mut self) -> [f64; 4] {
        let mut d = [0.0; 4];
        if self.impact || self.cv.stats().steps == 0 || self.cv.dky(self.t, 1, &mut d).is_err() {
            let y = self.y;
            // The right-hand side is finite wherever the integrator has been.
            let _ = self.cv.system_mut().rhs(self.t, &y, &mut d);
        }
        d
    }

    /// The time derivatives of the outputs at the current time, in an [`EntryOutputs`]: the
    /// state's rates from [`EntrySim::state_rate`], and those of the derived outputs (Mach, Kn,
    /// C_D, load, density, ...) along the trajectory's tangent by a central difference in the
    /// state (the flow regime held, as in the integrator). `time_s` is 1, `time_in_band_s` 1 in
    /// the band and 0 outside; the discrete fields are those of [`EntrySim::outputs`].
    pub fn output_rates(&mut self) -> EntryOutputs {
        let yd = self.state_rate();
        let (t, y) = (self.t, self.y);
        let mut now = self.outputs_at(t, &y);
        if self.impact {
            // At rest on the ground.
            let mut z = now;
            for f in z.reals_mut() {
                *f = 0.0;
            }
            z.time_s = 1.0;
            return z;
        }
        // A step along the tangent that changes the fastest-moving state by 1e-5 of its scale.
        const SCALE: [f64; 4] = [1.0, 1e-3, 1e-6, 1.0];
        let speed = (0..4)
            .map(|i| yd[i].abs() / y[i].abs().max(SCALE[i]))
            .fold(0.0, f64::max);
        let tau = if speed > 0.0 { 1e-5 / speed } else { 1.0 };
        let at = |k: f64| {
            let mut z = y;
            for i in 0..4 {
                z[i] += k * tau * yd[i];
            }
            z
        };
        let (plus, minus) = (
            self.outputs_at(t + tau, &at(1.0)),
            self.outputs_at(t - tau, &at(-1.0)),
        );
        let (p, m) = (plus.reals(), minus.reals());
        for (f, (a, b)) in now.reals_mut().into_iter().zip(p.iter().zip(&m)) {
            *f = (a - b) / (2.0 * tau);
        }
        now.altitude_m = yd[0];
        // The ground speed |v| (v < 0: carried backwards along the heading, see the module
        // documentation).
        now.velocity_m_s = if y[1] < 0.0 { -yd[1] } else { yd[1] };
        if self.cv.system().air(t, &y).still {
            // In still air the airspeed is the speed: the same rate, from the interpolant.
            now.airspeed_m_s = now.velocity_m_s;
        }
        now.flight_path_angle_rad = yd[2];
        now.downrange_m = yd[3];
        now.time_s = 1.0;
        now.time_in_band_s = if self.in_band { 1.0 } else { 0.0 };
        now
    }

    /// The outputs at time `t` and the current discrete state with the continuous state `y`.
    fn outputs_at(&self, t: f64, y: &[f64; 4]) -> EntryOutputs {
        let rhs = self.cv.system();
        // One table lookup for every derived quantity (this runs once per communication step).
        let l = rhs.atm.local(y[0].max(0.0));
        let air = rhs.air(t, y);
        let (cd, cl) = rhs.coefficients(&l, y[0], air.speed);
        let rho = l.density_kg_m3() * rhs.density_scale;
        let q = 0.5 * rho * air.speed * air.speed;
        // The ground velocity as a speed >= 0 and its heading in (-pi, pi] (the state's v may
        // be negative with wind; without it this is the state itself).
        let (speed, heading) = if y[1] < 0.0 || y[2].abs() > std::f64::consts::PI {
            let (u, w) = (y[1] * y[2].cos(), -y[1] * y[2].sin());
            (y[1].abs(), (-w).atan2(u))
        } else {
            (y[1], y[2])
        };
        EntryOutputs {
            time_s: t,
            altitude_m: y[0],
            velocity_m_s: speed,
            flight_path_angle_rad: heading,
            downrange_m: y[3],
            mach: air.speed / l.sound_speed_m_s(),
            knudsen: l.mean_free_path_m() / (rhs.density_scale * rhs.length),
            regime: rhs.mode,
            drag_coefficient: cd,
            lift_coefficient: cl,
            ballistic_coefficient_kg_m2: rhs.mass / (cd * rhs.area),
            acceleration_load: q * rhs.area * cd.hypot(cl) / (rhs.mass * rhs.g0),
            dynamic_pressure_Pa: q,
            density_kg_m3: rho,
            temperature_K: l.temperature_K(),
            pressure_Pa: l.pressure_Pa() * rhs.density_scale,
            reynolds: rhs.reynolds(&l, air.speed),
            time_in_band_s: self.time_in_band_s(),
            in_band: self.in_band,
            impact: self.impact,
            airspeed_m_s: air.speed,
            wind_horizontal_total_m_s: air.wind_h,
            wind_vertical_total_m_s: air.wind_v,
        }
    }

    /// Takes a snapshot of the whole model state and restarts the live integrator from it, so
    /// that continuing here and restoring the snapshot elsewhere follow identical paths.
    pub fn snapshot(&mut self) -> Result<EntrySnapshot, ModelError> {
        if !self.impact {
            self.restart_integrator(true)?;
        }
        Ok(self.capture())
    }

    /// The model state as it is, without restarting the integrator: what
    /// [`EntrySim::restore`] needs to put the simulation back here (with a restart).
    fn capture(&self) -> EntrySnapshot {
        let rhs = self.cv.system();
        EntrySnapshot {
            t_s: self.t,
            y: self.y,
            mode: rhs.mode,
            frozen_cd: rhs.frozen_cd,
            frozen_cl: rhs.frozen_cl,
            density_scale: rhs.density_scale,
            wall_temperature_K: rhs.wall_temperature,
            in_band: self.in_band,
            band_entry_time_s: self.band_entry_time,
            band_time_accumulated_s: self.band_time_acc,
            impact: self.impact,
            escaped: self.escaped,
            climbed_above_top: self.climbed_above_top,
            top_disarmed: rhs.top_disarmed,
            peak: self.peak,
            metrics: self.metrics.clone(),
            wind_horizontal_input_m_s: rhs.wind.horizontal_input_m_s,
            wind_vertical_input_m_s: rhs.wind.vertical_input_m_s,
        }
    }

    /// Restores a snapshot taken from a simulation with the same configuration.
    pub fn restore(&mut self, s: &EntrySnapshot) -> Result<(), ModelError> {
        if !s.t_s.is_finite()
            || s.y.iter().any(|v| !v.is_finite())
            || s.density_scale.is_nan()
            || s.density_scale <= 0.0
            || [s.wind_horizontal_input_m_s, s.wind_vertical_input_m_s]
                .iter()
                .any(|w| !w.is_finite() || w.abs() > MAX_WIND_M_S)
            || !(s.wall_temperature_K.is_finite() && s.wall_temperature_K > 0.0)
        {
            return Err(ModelError::BadSnapshot(
                "non-finite time, state, density scale, wind input or wall temperature".into(),
            ));
        }
        if s.metrics.altitude_crossings.len() != self.metrics.altitude_crossings.len()
            || s.metrics.speed_crossings.len() != self.metrics.speed_crossings.len()
        {
            return Err(ModelError::BadSnapshot(
                "taken with different event lists".into(),
            ));
        }
        let rhs = self.cv.system_mut();
        rhs.set_density_scale(s.density_scale);
        rhs.wall_temperature = s.wall_temperature_K;
        rhs.mode = s.mode;
        rhs.frozen_cd = s.frozen_cd;
        rhs.frozen_cl = s.frozen_cl;
        rhs.top_disarmed = s.top_disarmed;
        rhs.wind.horizontal_input_m_s = s.wind_horizontal_input_m_s;
        rhs.wind.vertical_input_m_s = s.wind_vertical_input_m_s;
        rhs.windy = rhs.wind_can_blow();
        rhs.wind.prepare(s.t_s);
        self.t = s.t_s;
        self.y = s.y;
        self.in_band = s.in_band;
        self.band_entry_time = s.band_entry_time_s;
        self.band_time_acc = s.band_time_accumulated_s;
        self.impact = s.impact;
        self.escaped = s.escaped;
        self.climbed_above_top = s.climbed_above_top;
        self.peak = s.peak;
        self.metrics = s.metrics.clone();
        self.me_last_indicators = None;
        self.restart_integrator(true)
    }
}

/// Model Exchange: the number of continuous states (h, v, γ, downrange).
pub const ME_STATES: usize = 4;

/// Model Exchange: the lowest altitude a state vector may have [m]. The ground is at 0, but a
/// master's integrator steps a little past the impact before it locates it (as CVODE does in
/// Co-Simulation), so a small overshoot is evaluated (the atmosphere at 0 m); below this a
/// state vector is refused.
pub const ME_MIN_ALTITUDE_M: f64 = -10e3;

/// What an event of Model Exchange did ([`EntrySim::me_event`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MeEvent {
    /// The vehicle hit the ground (the simulation ends).
    pub impact: bool,
    /// The vehicle escaped (the simulation ends).
    pub escaped: bool,
    /// The flow regime switched (the right-hand side changed).
    pub regime_switched: bool,
}

/// Model Exchange: the master integrates the state (h, v, γ, downrange) with the right-hand
/// side CVODE integrates in [`EntrySim::advance_to`] ([`OdeSystem::rhs`] of the same
/// `EntryRhs`), the roots of Co-Simulation are the event indicators, and the discrete changes
/// at a root are those of Co-Simulation (the same code). The internal CVODE instance is not
/// stepped.
impl EntrySim {
    /// The number of event indicators: the roots of Co-Simulation (ground, band high and low,
    /// Kn = 10 and 0.1, Mach 1, the table's top, the escape ceiling, then the event altitudes
    /// and speeds).
    pub fn me_indicator_count(&self) -> usize {
        self.cv.system().roots.len() + 1
    }

    /// The time derivative of the acceleration load along the trajectory at (t, y), the flow
    /// regime held: a central difference along the right-hand side's tangent (the step
    /// changes the fastest-moving state by 1e-6 of its scale). Its decreasing zero is a peak.
    fn load_rate(&mut self, t: f64, y: &[f64; 4]) -> f64 {
        let mut d = [0.0; 4];
        if self.cv.system_mut().rhs(t, y, &mut d) != RhsResult::Ok {
            return 0.0;
        }
        const SCALE: [f64; 4] = [1.0, 1e-3, 1e-6, 1.0];
        let speed = (0..4)
            .map(|i| d[i].abs() / y[i].abs().max(SCALE[i]))
            .fold(0.0, f64::max);
        if speed == 0.0 {
            return 0.0;
        }
        let tau = 1e-6 / speed;
        let at = |k: f64| {
            let mut z = *y;
            for i in 0..4 {
                z[i] += k * tau * d[i];
            }
            z
        };
        let (p, m) = (at(1.0), at(-1.0));
        let rhs = self.cv.system_mut();
        if rhs.windy {
            rhs.wind.prepare(t + tau);
        }
        let lp = self.load(t + tau, &p);
        let rhs = self.cv.system_mut();
        if rhs.windy {
            rhs.wind.prepare(t - tau);
        }
        let lm = self.load(t - tau, &m);
        let rhs = self.cv.system_mut();
        if rhs.windy {
            rhs.wind.prepare(t);
        }
        (lp - lm) / (2.0 * tau)
    }

    /// Sets the time (`fmi2SetTime`); it may go backwards (a master's step rejected).
    pub fn me_set_time(&mut self, t_s: f64) -> Result<(), ModelError> {
        if !t_s.is_finite() {
            return Err(ModelError::InvalidParameter {
                name: "time",
                reason: format!("must be finite, got {t_s} s"),
            });
        }
        self.t = t_s;
        Ok(())
    }

    /// Sets the inputs (density scale, wind inputs, wall temperature) without an integrator
    /// restart (the master integrates). A new density scale re-evaluates the flow regime at the
    /// current state, as [`EntrySim::set_density_scale`] does.
    #[allow(non_snake_case)]
    pub fn me_set_inputs(
        &mut self,
        density_scale: f64,
        wind_horizontal_m_s: f64,
        wind_vertical_m_s: f64,
        wall_temperature_K: f64,
    ) -> Result<(), ModelError> {
        check_density_scale(density_scale)?;
        for (name, x) in [
            ("wind_horizontal", wind_horizontal_m_s),
            ("wind_vertical", wind_vertical_m_s),
        ] {
            if !(x.is_finite() && x.abs() <= MAX_WIND_M_S) {
                return Err(ModelError::InvalidParameter {
                    name,
                    reason: format!(
                        "must be in [-{MAX_WIND_M_S}, {MAX_WIND_M_S}] m/s, got {x} m/s"
                    ),
                });
            }
        }
        if !(wall_temperature_K.is_finite() && wall_temperature_K > 0.0) {
            return Err(ModelError::InvalidParameter {
                name: "wall_temperature",
                reason: format!("must be > 0 K, got {wall_temperature_K} K"),
            });
        }
        let (t, y) = (self.t, self.y);
        let rhs = self.cv.system_mut();
        rhs.wall_temperature = wall_temperature_K;
        if (wind_horizontal_m_s, wind_vertical_m_s)
            != (rhs.wind.horizontal_input_m_s, rhs.wind.vertical_input_m_s)
        {
            rhs.wind.horizontal_input_m_s = wind_horizontal_m_s;
            rhs.wind.vertical_input_m_s = wind_vertical_m_s;
            rhs.windy = rhs.wind_can_blow();
        }
        if density_scale != rhs.density_scale && !self.impact && !self.escaped {
            rhs.set_density_scale(density_scale);
            if rhs.windy {
                rhs.wind.prepare(t);
            }
            let airspeed = rhs.air(t, &y).speed;
            rhs.start_mode(y[0].max(0.0), airspeed)?;
            self.me_last_indicators = None;
        }
        Ok(())
    }

    /// Sets the continuous state (`fmi2SetContinuousStates`): 4 finite values with the
    /// altitude at or above [`ME_MIN_ALTITUDE_M`]; otherwise an error naming the culprit and
    /// nothing changes.
    pub fn me_set_states(&mut self, x: &[f64]) -> Result<(), ModelError> {
        const NAMES: [&str; 4] = ["altitude", "velocity", "flight_path_angle", "downrange"];
        const UNITS: [&str; 4] = ["m", "m/s", "rad", "m"];
        if x.len() != ME_STATES {
            return Err(ModelError::InvalidParameter {
                name: "state vector",
                reason: format!(
                    "must have {ME_STATES} values (altitude, velocity, flight_path_angle, downrange), got {}",
                    x.len()
                ),
            });
        }
        for i in 0..ME_STATES {
            if !x[i].is_finite() {
                return Err(ModelError::InvalidParameter {
                    name: NAMES[i],
                    reason: format!("state must be finite, got {} {}", x[i], UNITS[i]),
                });
            }
        }
        if x[0] < ME_MIN_ALTITUDE_M {
            return Err(ModelError::InvalidParameter {
                name: "altitude",
                reason: format!(
                    "state must be >= {ME_MIN_ALTITUDE_M} m (the ground is at 0 m; a small overshoot before the impact is located is allowed), got {} m",
                    x[0]
                ),
            });
        }
        self.y.copy_from_slice(x);
        Ok(())
    }

    /// The right-hand side at the current time and state: `EntryRhs::rhs`, the function CVODE
    /// calls in Co-Simulation. On the ground after impact the state is at rest (0).
    pub fn me_derivatives(&mut self) -> Result<[f64; 4], ModelError> {
        let mut d = [0.0; 4];
        if self.impact || self.escaped {
            return Ok(d);
        }
        let (t, y) = (self.t, self.y);
        match self.cv.system_mut().rhs(t, &y, &mut d) {
            RhsResult::Ok => Ok(d),
            _ => Err(ModelError::InvalidParameter {
                name: "state vector",
                reason: format!(
                    "the right-hand side is not finite at t = {t} s, (h, v, gamma, x) = {y:?}"
                ),
            }),
        }
    }

    /// The event indicators at the current time and state, into `z`
    /// ([`EntrySim::me_indicator_count`] values): the root functions of Co-Simulation.
    pub fn me_event_indicators(&mut self, z: &mut [f64]) -> Result<(), ModelError> {
        let n = self.me_indicator_count();
        if z.len() != n {
            return Err(ModelError::InvalidParameter {
                name: "event indicators",
                reason: format!("{n} of them, asked for {}", z.len()),
            });
        }
        let (t, y) = (self.t, self.y);
        let (roots, peak) = z.split_at_mut(n - 1);
        self.cv.system_mut().roots(t, &y, roots);
        // Armed while the load is above half the peak so far (a new peak must rise above the
        // old one): in the slow terminal descent, where the load stays near 1 g0 and its rate
        // is at the level of the difference's noise, it is the constant -1.
        peak[0] = if self.impact || self.escaped || self.load(t, &y) < 0.5 * self.peak.best.1 {
            -1.0
        } else {
            self.load_rate(t, &y)
        };
        if self.me_last_indicators.is_none() {
            self.me_last_indicators = Some(z.to_vec());
        }
        Ok(())
    }

    /// The outputs at the current time and state (the wind prepared at that time).
    pub fn me_outputs(&mut self) -> EntryOutputs {
        let t = self.t;
        let rhs = self.cv.system_mut();
        if rhs.windy {
            rhs.wind.prepare(t);
        }
        self.outputs_at(self.t, &self.y)
    }

    /// An integrator step was accepted at the current time and state: the acceleration load
    /// is sampled there for its peak (as at CVODE's steps in Co-Simulation) and the table-top
    /// root re-armed far enough from the top.
    pub fn me_completed_step(&mut self) {
        if self.impact || self.escaped {
            return;
        }
        let (t, y) = (self.t, self.y);
        let rhs = self.cv.system_mut();
        if rhs.windy {
            rhs.wind.prepare(t);
        }
        if rhs.top_disarmed != 0.0 && (y[0] - rhs.atm.top_m()) * rhs.top_disarmed > TOP_REARM_M {
            rhs.top_disarmed = 0.0;
        }
        // The largest sample (no parabola: the samples are the master's, maybe far apart; the
        // load-rate indicator locates a peak between them exactly).
        let s = self.sample(t, &y);
        if s.1 > self.peak.best.1 {
            self.peak.best = s;
        }
        self.update_metrics();
    }

    /// Event Mode (`fmi2NewDiscreteStates`) at the current time and state: every indicator
    /// whose sign changed since the last event is a root of that direction, and its discrete
    /// change is the one of Co-Simulation (regime switch with the Kn = 10 freeze, band flags
    /// and band time, the crossing metrics, impact, escape).
    pub fn me_event(&mut self) -> Result<MeEvent, ModelError> {
        let mut z = vec![0.0; self.me_indicator_count()];
        self.me_event_indicators(&mut z)?;
        let last = self.me_last_indicators.take().unwrap_or_else(|| z.clone());
        let info: Vec<i32> = last.iter().zip(&z).map(|(&a, &b)| crossing(a, b)).collect();
        let mut ev = MeEvent::default();
        if info.iter().any(|&d| d != 0) && !self.impact && !self.escaped {
            let (t, y) = (self.t, self.y);
            let rhs = self.cv.system_mut();
            if rhs.windy {
                rhs.wind.prepare(t);
            }
            let n = info.len() - 1;
            if info[n] < 0 {
                // A peak of the acceleration load: the exact maximum there.
                let s = self.sample(t, &y);
                if s.1 > self.peak.best.1 {
                    self.peak.best = s;
                }
            }
            ev.regime_switched = self.apply_roots(t, y, &info[..n])?;
            ev.impact = self.impact;
            ev.escaped = self.escaped;
        }
        if ev.regime_switched || info.iter().any(|&d| d != 0) {
            // The indicators after the change (the top root disarmed, a regime switched).
            self.me_last_indicators = None;
            self.me_event_indicators(&mut z)?;
        }
        // An indicator that reached exactly zero from below has crossed: it is kept on the
        // positive side, so that its move on to z > 0 is not a second crossing.
        for (zi, (&a, &d)) in z.iter_mut().zip(last.iter().zip(&info)) {
            if *zi == 0.0 && a < 0.0 && d > 0 {
                *zi = f64::MIN_POSITIVE;
            }
        }
        self.me_last_indicators = Some(z);
        self.update_metrics();
        Ok(ev)
    }
}

/// The direction an event indicator crossed in between `a`, its value after the last event,
/// and `b`, its value now: FMI's domains z > 0 and z ≤ 0, except that an exact zero reached
/// from below counts as crossed upwards. A master's root finder (CVODE's) can stop exactly on
/// z = 0, and after its restart there the move on to z > 0 is no longer a root.
fn crossing(a: f64, b: f64) -> i32 {
    match (a > 0.0, b > 0.0 || (b == 0.0 && a < 0.0)) {
        (true, false) => -1,
        (false, true) => 1,
        _ => 0,
    }
}

/// Runs a whole entry until impact, escape or `t_max_s` ([`Metrics::outcome`] says which),
/// calling `sink` at the start, at every internal
/// step and event of the integrator (`output_step_s` = None), or on a fixed grid
/// t0 + n·Δt (`Some(Δt)`), and at the end.
pub fn simulate(
    cfg: &EntryConfig,
    t_max_s: f64,
    output_step_s: Option<f64>,
    mut sink: impl FnMut(&EntryOutputs),
) -> Result<(Metrics, SolverStats), ModelError> {
    if !(t_max_s.is_finite() && t_max_s > cfg.t0_s) {
        return Err(ModelError::InvalidParameter {
            name: "t_max",
            reason: format!("must be > the start time ({} s), got {t_max_s} s", cfg.t0_s),
        });
    }
    if let Some(dt) = output_step_s {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(ModelError::InvalidParameter {
                name: "output_step",
                reason: format!("must be > 0 s, got {dt} s"),
            });
        }
    }
    let mut sim = EntrySim::new(cfg)?;
    sink(&sim.outputs());
    let mut n: u64 = 0;
    while !sim.escaped() {
        let outcome = match output_step_s {
            None => sim.advance_one_step(t_max_s)?,
            Some(dt) => {
                n += 1;
                sim.advance_to((cfg.t0_s + n as f64 * dt).min(t_max_s))?
            }
        };
        sink(&sim.outputs());
        if matches!(outcome, Advance::Impact(_) | Advance::Escaped(_)) || sim.time_s() >= t_max_s {
            break;
        }
    }
    let mut metrics = sim.metrics().clone();
    metrics.outcome.get_or_insert(Outcome::TimeLimit);
    Ok((metrics, sim.stats()))
}

#[cfg(test)]
mod crossing_tests {
    use super::crossing;

    /// FMI's domains z > 0 and z <= 0, and the root finder's exact zero from below.
    #[test]
    fn an_exact_zero_from_below_is_an_upward_crossing_and_from_above_a_downward_one() {
        assert_eq!(crossing(-1.0, 2.0), 1);
        assert_eq!(crossing(2.0, -1.0), -1);
        assert_eq!(crossing(-1.0, 0.0), 1);
        assert_eq!(crossing(1.0, 0.0), -1);
        assert_eq!(crossing(-1.0, -0.5), 0);
        assert_eq!(crossing(1.0, 0.5), 0);
        // After an upward crossing onto zero, me_event keeps the indicator on the positive
        // side (f64::MIN_POSITIVE): moving on is no second crossing.
        assert_eq!(crossing(f64::MIN_POSITIVE, 3.0), 0);
        assert_eq!(crossing(0.0, 0.0), 0);
    }
}
