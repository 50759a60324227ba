//! Heating and thermal response of a ChipSat (silicon chip with an optional aerogel shield)
//! entering a planetary atmosphere. Pure physics, per unit face area, integrated with the
//! one-step Rosenbrock method of `aem_solver::rosenbrock` (no restart when the inputs change).
//!
//! See `README.md` in this crate for the model, equations, parameters and choices.
#![forbid(unsafe_code)]
#![allow(non_snake_case)]

pub mod aerogel;
pub mod gas;
pub mod heating;
pub mod silicon;

use aem_solver::budget::{all_or_nothing, StepBudget, StepBudgetExceeded};
use aem_solver::rosenbrock::rtol_rule;
pub use aem_solver::rosenbrock::MIN_RTOL;
use aem_solver::rosenbrock::{
    first_time, hermite, OneStepSystem, Ros3, Ros3Error, Ros3Options, Ros3Stats,
};
use serde::{Deserialize, Serialize};

pub use aerogel::{AerogelConductivityModel, KnudsenFit};
pub use gas::{CustomGas, Gas, GasModel, GasProperties, UnknownKeyword};
pub use heating::{Attitude, FlowRegime};

/// Stefan-Boltzmann constant, W/(m^2 K^4) (CODATA 2018, exact).
pub const STEFAN_BOLTZMANN: f64 = 5.670374419e-8;

/// Knudsen number used for "vacuum" (no gas) inputs.
pub const VACUUM_KNUDSEN: f64 = 1e12;

/// Radiative sink temperature choice.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum SinkMode {
    /// The sink is the ambient gas temperature input (inside an atmosphere).
    #[default]
    Ambient,
    /// The sink is the fixed `sink_temperature_K` parameter.
    Fixed,
}

impl std::str::FromStr for SinkMode {
    type Err = UnknownKeyword;
    /// "ambient" or "fixed" (case-insensitive); the error says what is allowed.
    fn from_str(s: &str) -> Result<SinkMode, UnknownKeyword> {
        match s.trim().to_ascii_lowercase().as_str() {
            "ambient" => Ok(SinkMode::Ambient),
            "fixed" => Ok(SinkMode::Fixed),
            _ => Err(UnknownKeyword {
                allowed: r#""ambient" or "fixed""#,
            }),
        }
    }
}

impl std::fmt::Display for SinkMode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            SinkMode::Ambient => "ambient",
            SinkMode::Fixed => "fixed",
        })
    }
}

/// Parameters of the thermal model. Every field has a default (see [`Default`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ThermalConfig {
    /// Planet / gas: Venus CO2 or Earth air.
    pub gas: Gas,
    /// Free-molecular energy accommodation coefficient alpha, -. Default 1.
    pub energy_accommodation: f64,
    /// Effective nose radius for Sutton-Graves, m. Default 0.01 (the chip side length).
    pub nose_radius_m: f64,
    /// Flat-plate length for the convective correlation, m. Default 0.01.
    pub plate_length_m: f64,
    /// Still-gas conduction floor of the Nusselt number, -. Default 8/pi (thin disc in an
    /// infinite medium, per face).
    pub min_nusselt: f64,
    /// Blend the transitional bridge into the pure limits near Kn = 0.1 and 10 so that the flux
    /// is continuous in Kn. Default true.
    pub smooth_regime_edges: bool,
    /// Silicon chip thickness, m. Default 25e-6.
    pub chip_thickness_m: f64,
    /// Silicon density, kg/m^3. Default 2330.
    pub chip_density_kg_m3: f64,
    /// Aerogel shield thickness on the windward face, m (0 = bare chip). Default 0.
    pub aerogel_thickness_m: f64,
    /// Number of conduction elements through the aerogel thickness (N = 1 lumped). Default 8.
    pub aerogel_nodes: usize,
    /// Aerogel density, kg/m^3. Default 100.
    pub aerogel_density_kg_m3: f64,
    /// Aerogel specific heat, J/(kg K). Default 900.
    pub aerogel_specific_heat_J_kgK: f64,
    /// Aerogel solid + gas conductivity, W/(m K). Default 9.3e-3 (1 atm).
    pub aerogel_conductivity_W_mK: f64,
    /// Aerogel Rosseland extinction coefficient E, 1/m (radiative k = 16 sigma T^3 / (3 E)).
    /// Default 2400.
    pub aerogel_extinction_1_m: f64,
    /// Total hemispherical emissivity of both faces, -. Default 0.8.
    pub emissivity: f64,
    /// Radiative sink: ambient gas temperature or fixed. Default ambient.
    pub sink_mode: SinkMode,
    /// Fixed sink temperature (sink_mode = fixed), K. Default 2.725.
    pub sink_temperature_K: f64,
    /// Initial temperature of every node, K. Default 300.
    pub initial_temperature_K: f64,
    /// Electronics temperature limit, K. Default 398.15 (125 C).
    pub temperature_limit_K: f64,
    /// Silicon melting point, K. Default 1687.
    pub melting_temperature_K: f64,
    /// Integrator relative tolerance. Default 1e-8.
    pub rtol: f64,
    /// Integrator absolute tolerance on temperatures, K. Default 1e-6.
    pub atol_temperature_K: f64,
    /// Integrator absolute tolerance on energy accumulators, J/m^2. Default 1e-3.
    pub atol_energy_J_m2: f64,
    /// gas = custom: molar mass M, kg/mol (> 0; 0 = unset). See [`CustomGas`].
    pub gas_molar_mass_kg_mol: f64,
    /// gas = custom: ratio of specific heats gamma, in (1, 5/3] (0 = unset).
    pub gas_heat_capacity_ratio: f64,
    /// gas = custom: Sutherland reference viscosity, Pa s (> 0; 0 = unset).
    pub gas_viscosity_ref_Pa_s: f64,
    /// gas = custom: temperature of the reference viscosity, K (> 0; 0 = unset).
    pub gas_viscosity_ref_temperature_K: f64,
    /// gas = custom: Sutherland constant, K (> 0; 0 = unset).
    pub gas_sutherland_constant_K: f64,
    /// gas = custom: Sutton-Graves constant k of q_c = k sqrt(rho/R_n) v^3, kg^0.5/m (> 0;
    /// 0 = unset). CO2 (Mars): 1.898e-4 (Sutton and Graves 1971).
    pub sutton_graves_k: f64,
    /// Angle between the flow and the plate, rad, in [0, pi/2]; pi/2 = broadside (default).
    /// The aerodynamic flux per unit plate area scales with its sine (attitude = broadside).
    pub angle_of_attack_rad: f64,
    /// Broadside at `angle_of_attack_rad` (default) or tumbling (orientation-averaged
    /// projected area A/2, on both faces).
    pub attitude: Attitude,
    /// Solar irradiance at the chip, W/m^2 (normal to the sun). Default 0 (night side).
    pub solar_flux_W_m2: f64,
    /// Solar absorptivity of the sunlit face, -. Default 0.7 (see the README).
    pub solar_absorptivity: f64,
    /// Angle between the sun and the normal of the sunlit (leeward, chip) face, rad, in
    /// [0, pi/2]. Default 0 (the sun normal to the face).
    pub solar_zenith_angle_rad: f64,
    /// Aerogel solid + gas conductivity: the constant `aerogel_conductivity_W_mK` (default)
    /// or the pressure-dependent (Knudsen) fit to the published points at the pressure input.
    pub aerogel_conductivity_model: AerogelConductivityModel,
}

impl Default for ThermalConfig {
    fn default() -> Self {
        ThermalConfig {
            gas: Gas::Venus,
            energy_accommodation: 1.0,
            nose_radius_m: 0.01,
            plate_length_m: 0.01,
            min_nusselt: 8.0 / std::f64::consts::PI,
            smooth_regime_edges: true,
            chip_thickness_m: 25e-6,
            chip_density_kg_m3: 2330.0,
            aerogel_thickness_m: 0.0,
            aerogel_nodes: 8,
            aerogel_density_kg_m3: 100.0,
            aerogel_specific_heat_J_kgK: 900.0,
            aerogel_conductivity_W_mK: 9.3e-3,
            aerogel_extinction_1_m: 2400.0,
            emissivity: 0.8,
            sink_mode: SinkMode::Ambient,
            sink_temperature_K: 2.725,
            initial_temperature_K: 300.0,
            temperature_limit_K: 398.15,
            melting_temperature_K: silicon::MELTING_POINT_K,
            rtol: 1e-8,
            atol_temperature_K: 1e-6,
            atol_energy_J_m2: 1e-3,
            gas_molar_mass_kg_mol: 0.0,
            gas_heat_capacity_ratio: 0.0,
            gas_viscosity_ref_Pa_s: 0.0,
            gas_viscosity_ref_temperature_K: 0.0,
            gas_sutherland_constant_K: 0.0,
            sutton_graves_k: 0.0,
            angle_of_attack_rad: std::f64::consts::FRAC_PI_2,
            attitude: Attitude::Broadside,
            solar_flux_W_m2: 0.0,
            solar_absorptivity: 0.7,
            solar_zenith_angle_rad: 0.0,
            aerogel_conductivity_model: AerogelConductivityModel::Constant,
        }
    }
}

/// The largest `solar_flux_W_m2`, W/m^2: ten times the solar constant at Mercury's perihelion
/// (about 14,500 W/m^2); a bare chip absorbing it at the default absorptivity equilibrates
/// near 1,660 K, below the melting point.
pub const MAX_SOLAR_FLUX_W_M2: f64 = 1e5;

/// The thinnest aerogel shield, m: 1 µm (the mean pore size of a silica aerogel is 10-100 nm,
/// so a thinner layer is no longer a continuum; its elements' time constants, ~1e-13 s, are
/// what f64 time steps can still resolve).
pub const MIN_AEROGEL_THICKNESS_M: f64 = 1e-6;
/// The most conduction elements through the aerogel: the Jacobian is dense (n right-hand-side
/// evaluations and an O(n^3) factorization per step), so a step with 50 elements costs about
/// 40 times one with the default 8; 50 elements of 20 µm resolve a 1 mm shield far beyond the
/// heating's penetration depth.
pub const MAX_AEROGEL_NODES: usize = 50;

/// Errors of the thermal model.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ThermalError {
    /// A parameter is out of range; `parameter` is the config field name.
    #[error("parameter '{parameter}' {message}")]
    InvalidParameter {
        parameter: &'static str,
        message: String,
    },
    /// An input is out of range; `input` is the input field name.
    #[error("input '{input}' {message}")]
    InvalidInput {
        input: &'static str,
        message: String,
    },
    /// advance_to was asked to go back in time.
    #[error("advance_to({requested_s}) is before the current time {current_s}")]
    TimeBackwards { requested_s: f64, current_s: f64 },
    /// A snapshot does not fit this model.
    #[error("restore: {0}")]
    Restore(String),
    /// The integrator failed.
    #[error("thermal integrator: {0}")]
    Solver(#[from] Ros3Error),
    /// One [`ThermalModel::advance_to`] needed more than [`MAX_STEPS_PER_CALL`] internal steps.
    #[error("thermal integrator: {0}")]
    Budget(#[from] StepBudgetExceeded),
    /// The right-hand side is not defined at the current state (a temperature <= 0 or NaN).
    #[error("thermal model: the state is outside the model's domain: {0}")]
    Domain(String),
}

fn param_err(parameter: &'static str, message: String) -> ThermalError {
    ThermalError::InvalidParameter { parameter, message }
}

fn require(name: &'static str, v: f64, ok: bool, what: &str) -> Result<(), ThermalError> {
    if !v.is_finite() || !ok {
        return Err(param_err(name, format!("must be {what}, got {v}")));
    }
    Ok(())
}

impl ThermalConfig {
    /// Checks every parameter; the error names the first offending one and why.
    pub fn validate(&self) -> Result<(), ThermalError> {
        let c = self;
        require(
            "energy_accommodation",
            c.energy_accommodation,
            (0.0..=1.0).contains(&c.energy_accommodation),
            "in [0, 1]",
        )?;
        require(
            "nose_radius_m",
            c.nose_radius_m,
            c.nose_radius_m > 0.0,
            "> 0",
        )?;
        require(
            "plate_length_m",
            c.plate_length_m,
            c.plate_length_m > 0.0,
            "> 0",
        )?;
        require("min_nusselt", c.min_nusselt, c.min_nusselt >= 0.0, ">= 0")?;
        require(
            "chip_thickness_m",
            c.chip_thickness_m,
            c.chip_thickness_m > 0.0,
            "> 0",
        )?;
        require(
            "chip_density_kg_m3",
            c.chip_density_kg_m3,
            c.chip_density_kg_m3 > 0.0,
            "> 0",
        )?;
        require(
            "aerogel_thickness_m",
            c.aerogel_thickness_m,
            c.aerogel_thickness_m == 0.0 || c.aerogel_thickness_m >= MIN_AEROGEL_THICKNESS_M,
            "0 (a bare chip) or >= 1e-6 (a shield thinner than a micrometre is not a continuum)",
        )?;
        if c.aerogel_thickness_m > 0.0 && !(1..=MAX_AEROGEL_NODES).contains(&c.aerogel_nodes) {
            return Err(param_err(
                "aerogel_nodes",
                format!(
                    "must be in 1..={MAX_AEROGEL_NODES}, got {}",
                    c.aerogel_nodes
                ),
            ));
        }
        require(
            "aerogel_density_kg_m3",
            c.aerogel_density_kg_m3,
            c.aerogel_density_kg_m3 > 0.0,
            "> 0",
        )?;
        require(
            "aerogel_specific_heat_J_kgK",
            c.aerogel_specific_heat_J_kgK,
            c.aerogel_specific_heat_J_kgK > 0.0,
            "> 0",
        )?;
        require(
            "aerogel_conductivity_W_mK",
            c.aerogel_conductivity_W_mK,
            c.aerogel_conductivity_W_mK > 0.0,
            "> 0",
        )?;
        require(
            "aerogel_extinction_1_m",
            c.aerogel_extinction_1_m,
            c.aerogel_extinction_1_m > 0.0,
            "> 0",
        )?;
        require(
            "emissivity",
            c.emissivity,
            c.emissivity > 0.0 && c.emissivity <= 1.0,
            "in (0, 1]",
        )?;
        require(
            "sink_temperature_K",
            c.sink_temperature_K,
            c.sink_temperature_K >= 0.0,
            ">= 0",
        )?;
        require(
            "melting_temperature_K",
            c.melting_temperature_K,
            c.melting_temperature_K > 0.0,
            "> 0",
        )?;
        require(
            "initial_temperature_K",
            c.initial_temperature_K,
            c.initial_temperature_K > 0.0 && c.initial_temperature_K < c.melting_temperature_K,
            "> 0 and below melting_temperature_K",
        )?;
        require(
            "temperature_limit_K",
            c.temperature_limit_K,
            c.temperature_limit_K > 0.0,
            "> 0",
        )?;
        let (rtol_ok, rtol_rule) = rtol_rule(c.rtol);
        require("rtol", c.rtol, rtol_ok, rtol_rule)?;
        require(
            "atol_temperature_K",
            c.atol_temperature_K,
            c.atol_temperature_K > 0.0,
            "> 0",
        )?;
        require(
            "atol_energy_J_m2",
            c.atol_energy_J_m2,
            c.atol_energy_J_m2 > 0.0,
            "> 0",
        )?;
        // Derived quantities: the masses per area must be finite and > 0 (two tiny but
        // positive factors give 0, two huge ones inf: no heat capacity, NaN temperatures).
        let chip_mass = c.chip_density_kg_m3 * c.chip_thickness_m;
        require(
            "chip_thickness_m",
            c.chip_thickness_m,
            chip_mass.is_finite() && chip_mass > 0.0,
            &format!(
                "such that the chip mass per area (chip_density_kg_m3 * chip_thickness_m = {chip_mass} kg/m2) is finite and > 0"
            ),
        )?;
        let aerogel_mass = c.aerogel_density_kg_m3 * c.aerogel_thickness_m;
        require(
            "aerogel_thickness_m",
            c.aerogel_thickness_m,
            c.aerogel_thickness_m == 0.0 || (aerogel_mass.is_finite() && aerogel_mass > 0.0),
            &format!(
                "0 or such that the aerogel mass per area (aerogel_density_kg_m3 * aerogel_thickness_m = {aerogel_mass} kg/m2) is finite and > 0"
            ),
        )?;
        self.validate_environment()?;
        self.validate_custom_gas()
    }

    /// Incidence, attitude, sunlight and the aerogel conductivity model.
    fn validate_environment(&self) -> Result<(), ThermalError> {
        use std::f64::consts::FRAC_PI_2;
        let c = self;
        require(
            "angle_of_attack_rad",
            c.angle_of_attack_rad,
            (0.0..=FRAC_PI_2).contains(&c.angle_of_attack_rad),
            "in [0, pi/2] rad ([0, 90] deg; pi/2 = broadside)",
        )?;
        if c.attitude == Attitude::Tumbling && c.angle_of_attack_rad != FRAC_PI_2 {
            return Err(param_err(
                "angle_of_attack_rad",
                format!(
                    "applies only to attitude = broadside (a tumbling plate averages over every orientation), got {} rad with attitude = tumbling",
                    c.angle_of_attack_rad
                ),
            ));
        }
        require(
            "solar_flux_W_m2",
            c.solar_flux_W_m2,
            (0.0..=MAX_SOLAR_FLUX_W_M2).contains(&c.solar_flux_W_m2),
            "in [0, 1e5] W/m2 (Venus above the clouds: about 2600)",
        )?;
        require(
            "solar_absorptivity",
            c.solar_absorptivity,
            (0.0..=1.0).contains(&c.solar_absorptivity),
            "in [0, 1]",
        )?;
        require(
            "solar_zenith_angle_rad",
            c.solar_zenith_angle_rad,
            (0.0..=FRAC_PI_2).contains(&c.solar_zenith_angle_rad),
            "in [0, pi/2] rad ([0, 90] deg; 0 = sun normal to the face)",
        )?;
        if c.aerogel_conductivity_model == AerogelConductivityModel::Pressure
            && c.aerogel_conductivity_W_mK != ThermalConfig::default().aerogel_conductivity_W_mK
        {
            return Err(param_err(
                "aerogel_conductivity_W_mK",
                format!(
                    "applies only to aerogel_conductivity_model = constant (the pressure model is the fit to the published points), got {} W/(m K)",
                    c.aerogel_conductivity_W_mK
                ),
            ));
        }
        Ok(())
    }

    /// Absorbed solar flux on the sunlit face, W/m^2: alpha_s S cos(zenith) (0 exactly when
    /// solar_flux = 0).
    pub fn solar_flux_absorbed_W_m2(&self) -> f64 {
        if self.solar_flux_W_m2 == 0.0 {
            return 0.0;
        }
        self.solar_absorptivity * self.solar_flux_W_m2 * self.solar_zenith_angle_rad.cos()
    }

    /// The custom-gas fields: (name, value, valid, rule) in the order they are checked.
    fn custom_gas_fields(&self) -> [(&'static str, f64, bool, &'static str); 6] {
        let c = self;
        let gamma = c.gas_heat_capacity_ratio;
        [
            (
                "gas_molar_mass_kg_mol",
                c.gas_molar_mass_kg_mol,
                c.gas_molar_mass_kg_mol > 0.0,
                "> 0",
            ),
            (
                "gas_heat_capacity_ratio",
                gamma,
                // ideal gases: 1 < gamma <= 5/3 (a little room for a rounded 1.667)
                gamma > 1.0 && gamma <= 1.67,
                "in (1, 5/3]",
            ),
            (
                "gas_viscosity_ref_Pa_s",
                c.gas_viscosity_ref_Pa_s,
                c.gas_viscosity_ref_Pa_s > 0.0,
                "> 0",
            ),
            (
                "gas_viscosity_ref_temperature_K",
                c.gas_viscosity_ref_temperature_K,
                c.gas_viscosity_ref_temperature_K > 0.0,
                "> 0",
            ),
            (
                "gas_sutherland_constant_K",
                c.gas_sutherland_constant_K,
                c.gas_sutherland_constant_K > 0.0,
                "> 0",
            ),
            (
                "sutton_graves_k",
                c.sutton_graves_k,
                c.sutton_graves_k > 0.0,
                "> 0",
            ),
        ]
    }

    /// gas = custom needs every custom-gas field; the built-in gases take none (a value there
    /// would be silently ignored).
    fn validate_custom_gas(&self) -> Result<(), ThermalError> {
        for (name, v, ok, rule) in self.custom_gas_fields() {
            if self.gas == Gas::Custom {
                if v == 0.0 {
                    return Err(param_err(
                        name,
                        format!("must be set ({rule}) for gas = custom (0 = unset)"),
                    ));
                }
                require(name, v, ok, rule)?;
            } else if v != 0.0 {
                return Err(param_err(
                    name,
                    format!(
                        "applies only to gas = custom (the built-in gas {:?} has its own properties), got {v}",
                        self.gas
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The custom gas of the `gas_*` fields (meaningful when gas = custom).
    pub fn custom_gas(&self) -> CustomGas {
        CustomGas {
            molar_mass_kg_mol: self.gas_molar_mass_kg_mol,
            heat_capacity_ratio: self.gas_heat_capacity_ratio,
            viscosity_ref_Pa_s: self.gas_viscosity_ref_Pa_s,
            viscosity_ref_temperature_K: self.gas_viscosity_ref_temperature_K,
            sutherland_constant_K: self.gas_sutherland_constant_K,
        }
    }

    /// The gas-property model: the built-in gas's, or the custom gas of the `gas_*` fields.
    pub fn gas_model(&self) -> GasModel {
        match self.gas {
            Gas::Custom => GasModel::Custom(self.custom_gas()),
            builtin => GasModel::new(builtin),
        }
    }

    /// The Sutton-Graves constant in use, kg^0.5/m: the built-in gas's or `sutton_graves_k`.
    pub fn sutton_graves_k(&self) -> f64 {
        self.gas.sutton_graves_k().unwrap_or(self.sutton_graves_k)
    }
}

/// Inputs from the entry model, held constant over a communication step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ThermalInputs {
    /// Ambient gas density, kg/m^3.
    pub density_kg_m3: f64,
    /// Speed relative to the gas, m/s.
    pub velocity_m_s: f64,
    /// Ambient gas temperature, K.
    pub temperature_K: f64,
    /// Ambient pressure, Pa: the pore gas of the aerogel with aerogel_conductivity_model =
    /// pressure (else validated and recorded only).
    pub pressure_Pa: f64,
    /// Knudsen number, -.
    pub knudsen: f64,
}

/// The outputs of the thermal model at one time ([`ThermalModel::outputs`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThermalOutputs {
    /// [`ThermalModel::heat_flux_W_m2`].
    pub heat_flux_W_m2: f64,
    /// [`ThermalModel::surface_temperature_K`].
    pub surface_temperature_K: f64,
    /// [`ThermalModel::chip_temperature_K`].
    pub chip_temperature_K: f64,
    /// [`ThermalModel::heat_load_J_m2`].
    pub heat_load_J_m2: f64,
    /// [`ThermalModel::peak_chip_temperature_K`].
    pub peak_chip_temperature_K: f64,
    /// [`ThermalModel::chip_over_limit`].
    pub chip_over_limit: bool,
    /// [`ThermalModel::melted`].
    pub melted: bool,
    /// [`ThermalModel::absorbed_energy_J_m2`].
    pub absorbed_energy_J_m2: f64,
    /// [`ThermalModel::radiated_energy_J_m2`].
    pub radiated_energy_J_m2: f64,
    /// [`ThermalModel::convected_energy_J_m2`].
    pub convected_energy_J_m2: f64,
    /// [`ThermalModel::stored_energy_J_m2`].
    pub stored_energy_J_m2: f64,
    /// [`ThermalModel::energy_balance_residual_J_m2`].
    pub energy_balance_residual_J_m2: f64,
    /// [`ThermalModel::radiated_flux_W_m2`].
    pub radiated_flux_W_m2: f64,
    /// [`ThermalModel::convective_flux_W_m2`].
    pub convective_flux_W_m2: f64,
    /// [`ThermalModel::heat_transfer_coefficient_W_m2K`].
    pub heat_transfer_coefficient_W_m2K: f64,
    /// [`ThermalModel::flow_regime`] as its [`FlowRegime::code`].
    pub flow_regime: i32,
    /// [`ThermalModel::solar_flux_absorbed_W_m2`].
    pub solar_flux_absorbed_W_m2: f64,
    /// [`ThermalModel::aerogel_solid_gas_conductivity_W_mK`].
    pub aerogel_solid_gas_conductivity_W_mK: f64,
}

/// Input rates must be finite.
fn check_rates(r: &ThermalInputs) -> Result<(), ThermalError> {
    let fields = [
        ("density_kg_m3", r.density_kg_m3),
        ("velocity_m_s", r.velocity_m_s),
        ("temperature_K", r.temperature_K),
        ("pressure_Pa", r.pressure_Pa),
        ("knudsen", r.knudsen),
    ];
    match fields.iter().find(|(_, v)| !v.is_finite()) {
        Some((input, v)) => Err(ThermalError::InvalidInput {
            input,
            message: format!("time derivative must be finite, got {v}"),
        }),
        None => Ok(()),
    }
}

impl ThermalInputs {
    /// All zero (no rates of change).
    pub const ZERO: ThermalInputs = ThermalInputs {
        density_kg_m3: 0.0,
        velocity_m_s: 0.0,
        temperature_K: 0.0,
        pressure_Pa: 0.0,
        knudsen: 0.0,
    };

    /// No gas (density 0, Kn = [`VACUUM_KNUDSEN`]) at gas temperature `temperature_K`.
    pub fn vacuum(temperature_K: f64) -> Self {
        ThermalInputs {
            density_kg_m3: 0.0,
            velocity_m_s: 0.0,
            temperature_K,
            pressure_Pa: 0.0,
            knudsen: VACUUM_KNUDSEN,
        }
    }

    fn validate(&self) -> Result<(), ThermalError> {
        let bad = |input: &'static str, v: f64, what: &str| ThermalError::InvalidInput {
            input,
            message: format!("must be {what}, got {v}"),
        };
        if !(self.density_kg_m3.is_finite() && self.density_kg_m3 >= 0.0) {
            return Err(bad("density_kg_m3", self.density_kg_m3, "finite and >= 0"));
        }
        if !self.velocity_m_s.is_finite() {
            return Err(bad("velocity_m_s", self.velocity_m_s, "finite"));
        }
        if !(self.temperature_K.is_finite() && self.temperature_K > 0.0) {
            return Err(bad("temperature_K", self.temperature_K, "finite and > 0"));
        }
        if !(self.pressure_Pa.is_finite() && self.pressure_Pa >= 0.0) {
            return Err(bad("pressure_Pa", self.pressure_Pa, "finite and >= 0"));
        }
        if self.knudsen.is_nan() || self.knudsen <= 0.0 {
            return Err(bad("knudsen", self.knudsen, "> 0"));
        }
        Ok(())
    }
}

/// Boundary drive derived from the inputs (constant over a step).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Drive {
    /// Absorbed aerodynamic flux per unit plate area (both faces together), W/m^2.
    q_aero_W_m2: f64,
    /// The share of `q_aero_W_m2` on the windward face (1 broadside, 1/2 tumbling).
    windward_share: f64,
    /// Absorbed solar flux on the leeward (chip) face, W/m^2.
    solar_W_m2: f64,
    /// Aerogel solid + gas conductivity, W/(m K).
    k_sg_W_mK: f64,
    h_W_m2K: f64,
    gas_temperature_K: f64,
    sink_temperature_K: f64,
    regime: FlowRegime,
}

/// Per-area thermal network: nodes 0..M-2 are aerogel vertices (node 0 on the windward
/// surface), node M-1 is the chip (which also carries the last aerogel half cell).
#[derive(Debug, Clone)]
struct Network {
    n_nodes: usize,
    /// Constant (aerogel) heat capacity of each node, J/(m^2 K).
    cap_const: Vec<f64>,
    /// Chip mass per area, kg/m^2.
    chip_mass_area: f64,
    /// Aerogel element length, m (0 for a bare chip).
    dx: f64,
    extinction: f64,
    eps_sigma: f64,
}

impl Network {
    fn new(c: &ThermalConfig) -> Network {
        let chip_mass_area = c.chip_density_kg_m3 * c.chip_thickness_m;
        if c.aerogel_thickness_m > 0.0 {
            let n = c.aerogel_nodes;
            let dx = c.aerogel_thickness_m / n as f64;
            let cell = c.aerogel_density_kg_m3 * c.aerogel_specific_heat_J_kgK * dx;
            let mut cap = vec![cell; n + 1];
            cap[0] = 0.5 * cell;
            cap[n] = 0.5 * cell;
            Network {
                n_nodes: n + 1,
                cap_const: cap,
                chip_mass_area,
                dx,
                extinction: c.aerogel_extinction_1_m,
                eps_sigma: c.emissivity * STEFAN_BOLTZMANN,
            }
        } else {
            Network {
                n_nodes: 1,
                cap_const: vec![0.0],
                chip_mass_area,
                dx: 0.0,
                extinction: c.aerogel_extinction_1_m,
                eps_sigma: c.emissivity * STEFAN_BOLTZMANN,
            }
        }
    }

    /// Solid + gas (`k_sg`) plus radiative conductivity at temperature t, W/(m K).
    fn aerogel_conductivity(&self, k_sg: f64, t: f64) -> f64 {
        k_sg + 16.0 * STEFAN_BOLTZMANN * t * t * t / (3.0 * self.extinction)
    }

    /// Heat content of node j at temperature t relative to 0 K (aerogel) / 298.15 K (silicon), J/m^2.
    fn enthalpy(&self, j: usize, t: f64) -> f64 {
        let mut h = self.cap_const[j] * t;
        if j == self.n_nodes - 1 {
            h += self.chip_mass_area * silicon::enthalpy_J_kg(t);
        }
        h
    }

    fn total_enthalpy(&self, temps: &[f64]) -> f64 {
        temps
            .iter()
            .enumerate()
            .map(|(j, &t)| self.enthalpy(j, t))
            .sum()
    }
}

/// The ODE system: M node temperatures, then radiated and convected energy per area.
struct ThermalSystem {
    net: Network,
    config: ThermalConfig,
    gas: GasModel,
    /// The drive at the current time.
    drive: Drive,
    /// Inputs that vary over the step (the system is then not autonomous).
    ramp: Option<InputRamp>,
}

/// Inputs extrapolated from a communication point with their first derivatives (see
/// [`ThermalInputs::extrapolated`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct InputRamp {
    /// Model time of the inputs, s.
    pub start_s: f64,
    /// The inputs there.
    pub inputs: ThermalInputs,
    /// Their time derivatives (per second; the fields of an inputs record).
    pub rates: ThermalInputs,
}

impl ThermalInputs {
    /// The inputs `dt` after these, extrapolated with the first derivatives `rates`: density,
    /// temperature, pressure and Knudsen number geometrically (`u exp(dt u'/u)`: the same
    /// derivative, exact through an exponential atmosphere, never <= 0), the speed linearly;
    /// bounded as in [`aem_solver::extrapolate`].
    pub fn extrapolated(&self, rates: &ThermalInputs, dt: f64) -> ThermalInputs {
        use aem_solver::extrapolate::{positive, signed};
        ThermalInputs {
            density_kg_m3: positive(self.density_kg_m3, rates.density_kg_m3, dt),
            velocity_m_s: signed(self.velocity_m_s, rates.velocity_m_s, dt),
            temperature_K: positive(self.temperature_K, rates.temperature_K, dt),
            pressure_Pa: positive(self.pressure_Pa, rates.pressure_Pa, dt),
            knudsen: positive(self.knudsen, rates.knudsen, dt),
        }
    }
}

impl ThermalSystem {
    /// The drive at model time `t` (the current one unless the inputs vary).
    fn drive_at(&self, t: f64) -> Drive {
        match &self.ramp {
            None => self.drive,
            Some(r) => compute_drive(
                &self.config,
                &self.gas,
                &r.inputs.extrapolated(&r.rates, t - r.start_s),
            ),
        }
    }

    /// Radiated (outward) and convected (outward, to the gas) flux of the current state, W/m^2.
    fn surface_losses(&self, y: &[f64]) -> (f64, f64) {
        self.surface_losses_with(&self.drive, y)
    }

    fn surface_losses_with(&self, d: &Drive, y: &[f64]) -> (f64, f64) {
        let m = self.net.n_nodes;
        let ts4 = d.sink_temperature_K.powi(4);
        let (t0, tc) = (y[0], y[m - 1]);
        let rad = self.net.eps_sigma * ((t0.powi(4) - ts4) + (tc.powi(4) - ts4));
        let conv = d.h_W_m2K * ((t0 - d.gas_temperature_K) + (tc - d.gas_temperature_K));
        (rad, conv)
    }

    fn derivatives(&self, y: &[f64], ydot: &mut [f64]) -> bool {
        self.derivatives_with(&self.drive, y, ydot)
    }

    fn derivatives_with(&self, d: &Drive, y: &[f64], ydot: &mut [f64]) -> bool {
        let m = self.net.n_nodes;
        if y[..m].iter().any(|t| !(t.is_finite() && *t > 0.0)) {
            return false;
        }
        let net = &self.net;
        let ts4 = d.sink_temperature_K.powi(4);
        let face =
            |t: f64| d.h_W_m2K * (d.gas_temperature_K - t) - net.eps_sigma * (t.powi(4) - ts4);
        for v in ydot[..m].iter_mut() {
            *v = 0.0;
        }
        // Windward face (aerogel surface or bare chip) and leeward face (chip). A tumbling
        // plate shares the flux between its faces; sunlight falls on the leeward face.
        if d.windward_share == 1.0 {
            ydot[0] += d.q_aero_W_m2 + face(y[0]);
            ydot[m - 1] += face(y[m - 1]);
        } else {
            let q_windward = d.windward_share * d.q_aero_W_m2;
            ydot[0] += q_windward + face(y[0]);
            ydot[m - 1] += (d.q_aero_W_m2 - q_windward) + face(y[m - 1]);
        }
        if d.solar_W_m2 != 0.0 {
            ydot[m - 1] += d.solar_W_m2;
        }
        // Conduction through the aerogel, k at the element's mean temperature.
        for j in 0..m - 1 {
            let k = net.aerogel_conductivity(d.k_sg_W_mK, 0.5 * (y[j] + y[j + 1]));
            let f = k * (y[j] - y[j + 1]) / net.dx;
            ydot[j] -= f;
            ydot[j + 1] += f;
        }
        for j in 0..m {
            let mut cap = net.cap_const[j];
            if j == m - 1 {
                cap += net.chip_mass_area * silicon::specific_heat_J_kgK(y[j]);
            }
            ydot[j] /= cap;
        }
        let (rad, conv) = self.surface_losses_with(d, y);
        ydot[m] = rad;
        ydot[m + 1] = conv;
        ydot.iter().all(|v| v.is_finite())
    }
}

impl OneStepSystem for ThermalSystem {
    fn rhs(&mut self, y: &[f64], ydot: &mut [f64]) -> bool {
        self.derivatives(y, ydot)
    }

    fn rhs_at(&mut self, t: f64, y: &[f64], ydot: &mut [f64]) -> bool {
        match self.ramp {
            None => self.derivatives(y, ydot),
            Some(_) => self.derivatives_with(&self.drive_at(t), y, ydot),
        }
    }

    fn is_autonomous(&self) -> bool {
        self.ramp.is_none()
    }

    /// The radiated and convected energies are quadratures of the node temperatures.
    fn coupled_states(&self) -> usize {
        self.net.n_nodes
    }
}

/// What happened during one [`ThermalModel::advance_to`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ThermalOutcome {
    /// The time reached, s.
    pub time_s: f64,
    /// Number of crossings of the chip temperature limit (either direction) inside the step.
    pub limit_crossings: u32,
    /// The chip reached the melting point inside this step.
    pub melted_in_step: bool,
}

/// The full model state, for FMU get/set state. Serialize with a float-exact format (e.g.
/// serde_json with its `float_roundtrip` feature, or a binary format) for bit-identical restores.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ThermalSnapshot {
    pub time_s: f64,
    /// Node temperatures (windward surface first, chip last), then radiated and convected energy.
    pub states: Vec<f64>,
    pub inputs: ThermalInputs,
    pub heat_load_J_m2: f64,
    pub peak_chip_temperature_K: f64,
    pub chip_over_limit: bool,
    pub melted: bool,
    pub melt_time_s: Option<f64>,
    /// The integrator's next step size, s (0: estimate it).
    #[serde(default)]
    pub next_step_s: f64,
    /// Inputs varying over the step ([`ThermalModel::set_input_ramp`]), if any.
    #[serde(default)]
    pub input_ramp: Option<InputRamp>,
}

/// Heating and thermal response model. See the crate README.
pub struct ThermalModel {
    /// The internal-step budget of one advance_to ([`MAX_STEPS_PER_CALL`]).
    max_steps_per_call: u64,
    inputs: ThermalInputs,
    sys: ThermalSystem,
    solver: Ros3,
    time_s: f64,
    /// Node temperatures, then radiated and convected energy per area.
    y: Vec<f64>,
    /// f(y) with the current inputs.
    f: Vec<f64>,
    /// The state and rate at the start of the last internal step (for interpolation).
    y_prev: Vec<f64>,
    f_prev: Vec<f64>,
    heat_load_J_m2: f64,
    peak_chip_temperature_K: f64,
    chip_over_limit: bool,
    melted: bool,
    melt_time_s: Option<f64>,
    initial_enthalpy_J_m2: f64,
}

/// [`compute_drive`], refused when finite inputs give a heat flux or heat-transfer
/// coefficient that is not finite (e.g. a velocity of 1e200 m/s): the error names the
/// velocity (the flux grows with its cube) and the density.
fn checked_drive(
    c: &ThermalConfig,
    gas: &GasModel,
    i: &ThermalInputs,
) -> Result<Drive, ThermalError> {
    let d = compute_drive(c, gas, i);
    if d.q_aero_W_m2.is_finite() && d.h_W_m2K.is_finite() {
        return Ok(d);
    }
    Err(ThermalError::InvalidInput {
        input: "velocity_m_s",
        message: format!(
            "{:e} with density_kg_m3 = {} gives a heat flux of {} W/m2 and a heat-transfer coefficient of {} W/(m2 K): both must be finite",
            i.velocity_m_s, i.density_kg_m3, d.q_aero_W_m2, d.h_W_m2K
        ),
    })
}

fn compute_drive(c: &ThermalConfig, gas: &GasModel, i: &ThermalInputs) -> Drive {
    // Incidence: both limits scale with the projected area (1 exactly broadside), so does
    // Matting's bridge (homogeneous of degree 1 in (q_fm, q_c)) and the smooth blend.
    let f = heating::incidence_factor(c.attitude, c.angle_of_attack_rad);
    let q_fm =
        f * heating::free_molecular_flux(c.energy_accommodation, i.density_kg_m3, i.velocity_m_s);
    let q_c = f * heating::sutton_graves_flux(
        c.sutton_graves_k(),
        i.density_kg_m3,
        c.nose_radius_m,
        i.velocity_m_s,
    );
    let (q, regime) = heating::aerodynamic_flux(i.knudsen, q_fm, q_c, c.smooth_regime_edges);
    let props = gas.properties(i.temperature_K);
    let re = i.density_kg_m3 * i.velocity_m_s.abs() * c.plate_length_m / props.viscosity_Pa_s;
    let nu = heating::flat_plate_nusselt(re, props.prandtl(), c.min_nusselt);
    let h = heating::continuum_weight(i.knudsen) * nu * props.conductivity_W_mK / c.plate_length_m;
    let sink = match c.sink_mode {
        SinkMode::Ambient => i.temperature_K,
        SinkMode::Fixed => c.sink_temperature_K,
    };
    let k_sg = match c.aerogel_conductivity_model {
        AerogelConductivityModel::Constant => c.aerogel_conductivity_W_mK,
        AerogelConductivityModel::Pressure => {
            aerogel::KnudsenFit::published().conductivity_W_mK(i.pressure_Pa)
        }
    };
    Drive {
        q_aero_W_m2: q,
        windward_share: match c.attitude {
            Attitude::Broadside => 1.0,
            Attitude::Tumbling => 0.5,
        },
        solar_W_m2: c.solar_flux_absorbed_W_m2(),
        k_sg_W_mK: k_sg,
        h_W_m2K: h,
        gas_temperature_K: i.temperature_K,
        sink_temperature_K: sink,
        regime,
    }
}

/// The most internal steps one [`ThermalModel::advance_to`] takes: 7 times what a whole
/// ChipSat entry needs in one call with the default 8-node aerogel shield (about 2 700 steps,
/// most of them in the first 0.1 s of peak heating), 30 times the bare chip's. Past it the call
/// fails with [`ThermalError::Budget`] and changes nothing: every call returns after bounded
/// work (at most `aerogel_nodes` = 50, each step costs O(n^3) for the dense Jacobian).
pub const MAX_STEPS_PER_CALL: u64 = 20_000;

/// Model Exchange: the bare chip's continuous states ([`ThermalModel::me_states`]).
pub const ME_STATES: usize = 4;
/// Model Exchange: the event indicators ([`ThermalModel::me_event_indicators`]).
pub const ME_INDICATORS: usize = 5;

impl ThermalModel {
    /// Builds the model at t = 0 with every node at `initial_temperature_K` and vacuum inputs at
    /// that temperature.
    pub fn new(config: ThermalConfig) -> Result<Self, ThermalError> {
        config.validate()?;
        let gas = config.gas_model();
        let net = Network::new(&config);
        let m = net.n_nodes;
        let inputs = ThermalInputs::vacuum(config.initial_temperature_K);
        let drive = compute_drive(&config, &gas, &inputs);
        let mut y = vec![config.initial_temperature_K; m];
        y.extend_from_slice(&[0.0, 0.0]);
        let initial_enthalpy_J_m2 = net.total_enthalpy(&y[..m]);
        let mut opts = Ros3Options::new(m + 2, config.rtol, config.atol_temperature_K);
        opts.atol[m] = config.atol_energy_J_m2;
        opts.atol[m + 1] = config.atol_energy_J_m2;
        let solver = Ros3::new(m + 2, opts).map_err(|e| ThermalError::Domain(e.to_string()))?;
        let t0 = config.initial_temperature_K;
        let mut model = ThermalModel {
            chip_over_limit: t0 > config.temperature_limit_K,
            inputs,
            sys: ThermalSystem {
                net,
                config,
                gas,
                drive,
                ramp: None,
            },
            solver,
            time_s: 0.0,
            f: vec![0.0; m + 2],
            y_prev: y.clone(),
            f_prev: vec![0.0; m + 2],
            y,
            heat_load_J_m2: 0.0,
            peak_chip_temperature_K: t0,
            melted: false,
            melt_time_s: None,
            initial_enthalpy_J_m2,
            max_steps_per_call: MAX_STEPS_PER_CALL,
        };
        model.update_rate()?;
        Ok(model)
    }

    /// f(y) for the current inputs.
    fn update_rate(&mut self) -> Result<(), ThermalError> {
        if self.sys.derivatives(&self.y, &mut self.f) {
            Ok(())
        } else {
            Err(ThermalError::Domain(format!(
                "node temperatures {:?} K",
                &self.y[..self.n_nodes()]
            )))
        }
    }

    /// Sets inputs that vary from now on as `inputs.extrapolated(rates, t - now)` (until the
    /// next call of this or [`ThermalModel::set_inputs`]): a co-simulation master's first-order
    /// extrapolation of the entry model's outputs over a communication step. The integrator
    /// then sees the flux, the gas temperature and the convection change within its steps
    /// (second-order coupling), and the heat load is integrated by Simpson's rule over each
    /// internal step. With every rate 0 this is [`ThermalModel::set_inputs`].
    pub fn set_input_ramp(
        &mut self,
        inputs: ThermalInputs,
        rates: ThermalInputs,
    ) -> Result<(), ThermalError> {
        inputs.validate()?;
        check_rates(&rates)?;
        if rates == ThermalInputs::ZERO {
            return self.set_inputs(inputs);
        }
        let drive = checked_drive(&self.sys.config, &self.sys.gas, &inputs)?;
        self.inputs = inputs;
        self.sys.ramp = Some(InputRamp {
            start_s: self.time_s,
            inputs,
            rates,
        });
        self.sys.drive = drive;
        self.update_rate()
    }

    /// Sets the inputs for the next step (held until the next call). The one-step integrator
    /// carries its step size across the change: nothing restarts.
    pub fn set_inputs(&mut self, inputs: ThermalInputs) -> Result<(), ThermalError> {
        inputs.validate()?;
        let drive = checked_drive(&self.sys.config, &self.sys.gas, &inputs)?;
        // A ramp still in progress ends here, even for the same inputs.
        if self.sys.ramp.take().is_some() || inputs != self.inputs {
            self.inputs = inputs;
            self.sys.drive = drive;
            self.update_rate()?;
        }
        Ok(())
    }

    /// The chip temperature on the last internal step's interpolant, and its rate.
    fn chip_at(&self, t0: f64, t1: f64, t: f64) -> (f64, f64) {
        let c = self.n_nodes() - 1;
        hermite(
            t0,
            t1,
            self.y_prev[c],
            self.y[c],
            self.f_prev[c],
            self.f[c],
            t,
        )
    }

    /// Sets the internal-step budget of each advance_to (default [`MAX_STEPS_PER_CALL`]; at
    /// least 1).
    pub fn set_max_steps_per_call(&mut self, steps: u64) {
        self.max_steps_per_call = steps.max(1);
    }

    /// Integrates to `t_s` with the inputs held. Locates limit and melting crossings exactly and
    /// tracks the peak chip temperature (including maxima inside internal steps). At most
    /// [`MAX_STEPS_PER_CALL`] internal steps ([`ThermalError::Budget`] past them). On an error
    /// the model is as it was before the call.
    pub fn advance_to(&mut self, t_s: f64) -> Result<ThermalOutcome, ThermalError> {
        all_or_nothing(self, Self::snapshot, Self::restore, |m| m.integrate_to(t_s))
    }

    fn integrate_to(&mut self, t_s: f64) -> Result<ThermalOutcome, ThermalError> {
        let t_now = self.time_s;
        if !t_s.is_finite() || t_s < t_now {
            return Err(ThermalError::TimeBackwards {
                requested_s: t_s,
                current_s: t_now,
            });
        }
        let mut out = ThermalOutcome {
            time_s: t_now,
            limit_crossings: 0,
            melted_in_step: false,
        };
        if t_s == t_now {
            return Ok(out);
        }
        let c = self.n_nodes() - 1;
        let q = self.sys.drive.q_aero_W_m2;
        let (t_limit, t_melt) = (
            self.sys.config.temperature_limit_K,
            self.sys.config.melting_temperature_K,
        );
        let mut budget = StepBudget::new(t_now, t_s, self.max_steps_per_call);
        while self.time_s < t_s {
            budget.charge(self.time_s, self.solver.next_step())?;
            let t0 = self.time_s;
            self.y_prev.copy_from_slice(&self.y);
            self.f_prev.copy_from_slice(&self.f);
            self.solver.step(
                &mut self.sys,
                &mut self.time_s,
                &mut self.y,
                &mut self.f,
                t_s,
            )?;
            let t1 = self.time_s;
            if self.sys.ramp.is_some() {
                // The flux varies over the step: Simpson's rule, and the drive now.
                let q0 = self.sys.drive.q_aero_W_m2;
                let qm = self.sys.drive_at(0.5 * (t0 + t1)).q_aero_W_m2;
                self.sys.drive = self.sys.drive_at(t1);
                let q1 = self.sys.drive.q_aero_W_m2;
                self.heat_load_J_m2 += (t1 - t0) / 6.0 * (q0 + 4.0 * qm + q1);
            } else {
                self.heat_load_J_m2 += q * (t1 - t0);
            }
            let (tc0, tc1) = (self.y_prev[c], self.y[c]);
            self.peak_chip_temperature_K = self.peak_chip_temperature_K.max(tc1);
            if self.f_prev[c] > 0.0 && self.f[c] < 0.0 {
                self.refine_peak(t0, t1);
            }
            let over = tc1 > t_limit;
            if over != self.chip_over_limit {
                out.limit_crossings += 1;
                self.chip_over_limit = over;
            }
            if !self.melted && tc0 < t_melt && tc1 >= t_melt {
                self.melted = true;
                self.melt_time_s = Some(self.crossing(t0, t1, t_melt));
                out.melted_in_step = true;
            }
        }
        if !self.melted && self.peak_chip_temperature_K >= t_melt {
            self.melted = true;
            self.melt_time_s = Some(self.time_s);
            out.melted_in_step = true;
        }
        out.time_s = self.time_s;
        Ok(out)
    }

    /// When the chip temperature crosses `level` upwards in the last internal step
    /// (bisection on the interpolant).
    fn crossing(&self, t0: f64, t1: f64, level: f64) -> f64 {
        first_time(t0, t1, |t| self.chip_at(t0, t1, t).0 >= level)
    }

    /// Golden-section search for an interior maximum of the chip temperature in the last
    /// internal step, on its interpolant.
    fn refine_peak(&mut self, t_a: f64, t_b: f64) {
        let (mut a, mut b) = (t_a, t_b);
        let g = 0.5 * (5f64.sqrt() - 1.0);
        let f = |t: f64| self.chip_at(t_a, t_b, t).0;
        let mut x1 = b - g * (b - a);
        let mut x2 = a + g * (b - a);
        let mut f1 = f(x1);
        let mut f2 = f(x2);
        for _ in 0..80 {
            if f1 > f2 {
                b = x2;
                x2 = x1;
                f2 = f1;
                x1 = b - g * (b - a);
                f1 = f(x1);
            } else {
                a = x1;
                x1 = x2;
                f1 = f2;
                x2 = a + g * (b - a);
                f2 = f(x2);
            }
            if (b - a) <= 1e-12 * b.abs().max(1.0) {
                break;
            }
        }
        self.peak_chip_temperature_K = self.peak_chip_temperature_K.max(f1.max(f2));
    }

    // ----- Model Exchange (the bare chip) -----
    //
    // The master integrates the chip temperature, the radiated and convected energies (the ODE
    // system's right-hand side, `ThermalSystem::derivatives`, that Ros3 steps in `advance_to`)
    // and the heat load (d/dt = the absorbed flux). A shielded chip has a node per aerogel
    // vertex, a number of states that FMI 2.0's fixed state vector cannot follow: Model
    // Exchange is the bare chip's ([`ThermalModel::me_supported`]).

    /// Model Exchange: `Err` unless the model is the bare chip (one node).
    pub fn me_supported(&self) -> Result<(), ThermalError> {
        if self.n_nodes() == 1 {
            Ok(())
        } else {
            Err(ThermalError::Domain(format!(
                "Model Exchange integrates the bare chip only (aerogel_thickness_m = 0, {ME_STATES} states); this configuration has {} nodes: use Co-Simulation",
                self.n_nodes()
            )))
        }
    }

    /// Model Exchange: [chip temperature K, radiated energy J/m^2, convected energy J/m^2,
    /// heat load J/m^2] of the bare chip.
    pub fn me_states(&self) -> [f64; ME_STATES] {
        [self.y[0], self.y[1], self.y[2], self.heat_load_J_m2]
    }

    /// Model Exchange: the master's time and inputs (held as given: the master interpolates).
    pub fn me_set_time_and_inputs(
        &mut self,
        t_s: f64,
        inputs: ThermalInputs,
    ) -> Result<(), ThermalError> {
        self.me_supported()?;
        inputs.validate()?;
        if self.sys.ramp.is_some() || inputs != self.inputs {
            let drive = checked_drive(&self.sys.config, &self.sys.gas, &inputs)?;
            self.sys.ramp = None;
            self.inputs = inputs;
            self.sys.drive = drive;
        }
        self.time_s = t_s;
        Ok(())
    }

    /// Model Exchange: the states from the master; refused (the model unchanged) when one is
    /// not finite or the chip temperature is not > 0 K.
    pub fn me_set_states(&mut self, x: &[f64]) -> Result<(), ThermalError> {
        self.me_supported()?;
        if x.len() != ME_STATES || x.iter().any(|v| !v.is_finite()) {
            return Err(ThermalError::Domain(format!(
                "the {ME_STATES} states must be finite, got {x:?}"
            )));
        }
        let mut f = [0.0; 3];
        if !self.sys.derivatives(&x[..3], &mut f) {
            return Err(ThermalError::Domain(format!(
                "state chip_temperature_K = {} K is outside the model's domain (> 0 K)",
                x[0]
            )));
        }
        self.y.copy_from_slice(&x[..3]);
        self.f.copy_from_slice(&f);
        self.heat_load_J_m2 = x[3];
        Ok(())
    }

    /// Model Exchange: d/dt of [`ThermalModel::me_states`]: the ODE system's right-hand side
    /// at the current inputs, then the absorbed flux.
    pub fn me_derivatives(&self) -> Result<[f64; ME_STATES], ThermalError> {
        self.me_supported()?;
        let mut f = [0.0; 3];
        if !self.sys.derivatives(&self.y, &mut f) {
            return Err(ThermalError::Domain(format!(
                "chip temperature {} K",
                self.y[0]
            )));
        }
        Ok([f[0], f[1], f[2], self.sys.drive.q_aero_W_m2])
    }

    /// Model Exchange: the event indicators, [`ME_INDICATORS`] of them: the melt (chip
    /// temperature - melting_temperature_K until it melted, then 1), the limit (chip
    /// temperature - temperature_limit_K), the chip's heating rate (K/s; its sign change from
    /// positive to negative is a maximum, which the peak records), and the regime edges of the heating
    /// (knudsen - 10 and knudsen - 0.1, where the flux switches correlation).
    pub fn me_event_indicators(&self) -> Result<[f64; ME_INDICATORS], ThermalError> {
        let t = self.y[0];
        let c = &self.sys.config;
        let rate = self.me_derivatives()?[0];
        Ok([
            if self.melted {
                1.0
            } else {
                t - c.melting_temperature_K
            },
            t - c.temperature_limit_K,
            rate,
            self.inputs.knudsen - heating::KN_FREE_MOLECULAR,
            self.inputs.knudsen - heating::KN_CONTINUUM,
        ])
    }

    /// Model Exchange, Event Mode: the peak (the chip temperature now, exact at a maximum's
    /// event), the limit flag and the melt (latched, at this time). Returns (the limit flag
    /// changed, the chip melted now).
    ///
    /// The limit's root is often located exactly on it (CVODE's root finding stops where the
    /// indicator is 0.0): the chip temperature is then the limit to the last bit, and the flag
    /// follows the heating rate, over when the chip is heating. Otherwise the crossing would
    /// be lost, the indicator no longer changing sign after it.
    pub fn me_event(&mut self) -> (bool, bool) {
        let t = self.y[0];
        let heating = self.me_derivatives().is_ok_and(|d| d[0] > 0.0);
        let c = &self.sys.config;
        self.peak_chip_temperature_K = self.peak_chip_temperature_K.max(t);
        let over = t > c.temperature_limit_K || (t == c.temperature_limit_K && heating);
        let crossed = over != self.chip_over_limit;
        self.chip_over_limit = over;
        let melt_now = !self.melted && t >= c.melting_temperature_K * (1.0 - 1e-12);
        if melt_now {
            self.melted = true;
            self.melt_time_s = Some(self.time_s);
        }
        (crossed, melt_now)
    }

    /// Model Exchange: the highest chip temperature so far, with the present one (between two
    /// events the chip temperature is monotone, so this is exact).
    pub fn me_peak_chip_temperature_K(&self) -> f64 {
        self.peak_chip_temperature_K.max(self.y[0])
    }

    /// The full model state. The integrator is one-step: the state is the time, the states and
    /// the next step size, so continuing and restoring follow the same path.
    pub fn snapshot(&self) -> ThermalSnapshot {
        ThermalSnapshot {
            time_s: self.time_s,
            states: self.y.clone(),
            inputs: self.inputs,
            heat_load_J_m2: self.heat_load_J_m2,
            peak_chip_temperature_K: self.peak_chip_temperature_K,
            chip_over_limit: self.chip_over_limit,
            melted: self.melted,
            melt_time_s: self.melt_time_s,
            next_step_s: self.solver.next_step(),
            input_ramp: self.sys.ramp,
        }
    }

    /// Restores a state taken with [`ThermalModel::snapshot`] (of a model with the same config).
    /// On an error the model is unchanged.
    pub fn restore(&mut self, s: &ThermalSnapshot) -> Result<(), ThermalError> {
        let n = self.n_nodes() + 2;
        if s.states.len() != n {
            return Err(ThermalError::Restore(format!(
                "snapshot has {} states, this model has {n}",
                s.states.len()
            )));
        }
        if !s.time_s.is_finite()
            || s.states.iter().any(|v| !v.is_finite())
            || !(s.next_step_s.is_finite() && s.next_step_s >= 0.0)
        {
            return Err(ThermalError::Restore(
                "snapshot time, state or step size is not finite".into(),
            ));
        }
        s.inputs.validate()?;
        if let Some(r) = &s.input_ramp {
            r.inputs.validate()?;
            check_rates(&r.rates)?;
            if !r.start_s.is_finite() {
                return Err(ThermalError::Restore(
                    "snapshot input ramp start is not finite".into(),
                ));
            }
        }
        let (old_drive, old_ramp) = (self.sys.drive, self.sys.ramp);
        self.sys.ramp = s.input_ramp;
        self.sys.drive = compute_drive(&self.sys.config, &self.sys.gas, &s.inputs);
        if s.input_ramp.is_some() {
            self.sys.drive = self.sys.drive_at(s.time_s);
        }
        let mut f = vec![0.0; n];
        if !self.sys.derivatives(&s.states, &mut f) {
            (self.sys.drive, self.sys.ramp) = (old_drive, old_ramp);
            return Err(ThermalError::Restore(format!(
                "snapshot node temperatures {:?} K are outside the model's domain",
                &s.states[..n - 2]
            )));
        }
        self.inputs = s.inputs;
        self.time_s = s.time_s;
        self.y.copy_from_slice(&s.states);
        self.f = f;
        self.heat_load_J_m2 = s.heat_load_J_m2;
        self.peak_chip_temperature_K = s.peak_chip_temperature_K;
        self.chip_over_limit = s.chip_over_limit;
        self.melted = s.melted;
        self.melt_time_s = s.melt_time_s;
        self.solver.set_next_step(s.next_step_s);
        Ok(())
    }

    // ----- outputs -----

    pub fn config(&self) -> &ThermalConfig {
        &self.sys.config
    }
    pub fn inputs(&self) -> &ThermalInputs {
        &self.inputs
    }
    pub fn time_s(&self) -> f64 {
        self.time_s
    }
    /// Number of temperature nodes (aerogel vertices + chip; 1 for a bare chip).
    pub fn n_nodes(&self) -> usize {
        self.sys.net.n_nodes
    }
    /// Absorbed aerodynamic heat flux on the windward face, W/m^2 (constant over a step).
    pub fn heat_flux_W_m2(&self) -> f64 {
        self.sys.drive.q_aero_W_m2
    }
    /// Flow regime of the current inputs.
    pub fn flow_regime(&self) -> FlowRegime {
        self.sys.drive.regime
    }
    /// Convective heat-transfer coefficient on each face, W/(m^2 K).
    pub fn heat_transfer_coefficient_W_m2K(&self) -> f64 {
        self.sys.drive.h_W_m2K
    }
    /// Radiative sink temperature in use, K.
    pub fn sink_temperature_K(&self) -> f64 {
        self.sys.drive.sink_temperature_K
    }
    /// Net convective flux from the gas into the body (both faces), W/m^2 (positive = heating).
    pub fn convective_flux_W_m2(&self) -> f64 {
        -self.sys.surface_losses(&self.y).1
    }
    /// Net radiated flux from both faces, W/m^2 (positive = cooling).
    pub fn radiated_flux_W_m2(&self) -> f64 {
        self.sys.surface_losses(&self.y).0
    }
    /// Windward surface temperature, K (the chip temperature for a bare chip).
    pub fn surface_temperature_K(&self) -> f64 {
        self.y[0]
    }
    /// Chip temperature, K.
    pub fn chip_temperature_K(&self) -> f64 {
        self.y[self.n_nodes() - 1]
    }
    /// All node temperatures, windward surface first, chip last, K.
    pub fn node_temperatures_K(&self) -> &[f64] {
        &self.y[..self.n_nodes()]
    }
    /// Time integral of the absorbed heat flux, J/m^2 (exact: the flux is constant per step).
    pub fn heat_load_J_m2(&self) -> f64 {
        self.heat_load_J_m2
    }
    /// Highest chip temperature so far, K.
    pub fn peak_chip_temperature_K(&self) -> f64 {
        self.peak_chip_temperature_K
    }
    /// The chip is above `temperature_limit_K` now.
    pub fn chip_over_limit(&self) -> bool {
        self.chip_over_limit
    }
    /// The chip has reached the melting point (latched).
    pub fn melted(&self) -> bool {
        self.melted
    }
    /// When the chip reached the melting point, s.
    pub fn melt_time_s(&self) -> Option<f64> {
        self.melt_time_s
    }
    /// Absorbed aerodynamic energy per area, J/m^2 (= heat load).
    pub fn absorbed_energy_J_m2(&self) -> f64 {
        self.heat_load_J_m2
    }
    /// Energy radiated away per area (net of sink back-radiation), J/m^2.
    pub fn radiated_energy_J_m2(&self) -> f64 {
        self.y[self.n_nodes()]
    }
    /// Energy lost to the gas by convection per area, J/m^2 (negative when the gas heats the body).
    pub fn convected_energy_J_m2(&self) -> f64 {
        self.y[self.n_nodes() + 1]
    }
    /// Heat stored since t = 0 per area, J/m^2 (exact enthalpy of the node temperatures).
    pub fn stored_energy_J_m2(&self) -> f64 {
        let m = self.n_nodes();
        self.sys.net.total_enthalpy(&self.y[..m]) - self.initial_enthalpy_J_m2
    }
    /// Absorbed solar energy per area since t = 0, J/m^2 (the absorbed solar flux is constant:
    /// flux times time, exact).
    pub fn solar_energy_J_m2(&self) -> f64 {
        self.sys.drive.solar_W_m2 * self.time_s
    }
    /// Absorbed solar flux on the leeward (chip) face, W/m^2.
    pub fn solar_flux_absorbed_W_m2(&self) -> f64 {
        self.sys.drive.solar_W_m2
    }
    /// Aerogel solid + gas conductivity of the current inputs, W/(m K) (the radiative part
    /// 16 sigma T^3 / (3 E) adds at each element's temperature).
    pub fn aerogel_solid_gas_conductivity_W_mK(&self) -> f64 {
        self.sys.drive.k_sg_W_mK
    }
    /// absorbed (aerodynamic + solar) - radiated - convected - stored, J/m^2 (0 up to
    /// integration error).
    pub fn energy_balance_residual_J_m2(&self) -> f64 {
        let absorbed = if self.sys.drive.solar_W_m2 == 0.0 {
            self.absorbed_energy_J_m2()
        } else {
            self.absorbed_energy_J_m2() + self.solar_energy_J_m2()
        };
        absorbed
            - self.radiated_energy_J_m2()
            - self.convected_energy_J_m2()
            - self.stored_energy_J_m2()
    }
    /// Every output at the current time.
    pub fn outputs(&self) -> ThermalOutputs {
        ThermalOutputs {
            heat_flux_W_m2: self.heat_flux_W_m2(),
            surface_temperature_K: self.surface_temperature_K(),
            chip_temperature_K: self.chip_temperature_K(),
            heat_load_J_m2: self.heat_load_J_m2(),
            peak_chip_temperature_K: self.peak_chip_temperature_K(),
            chip_over_limit: self.chip_over_limit(),
            melted: self.melted(),
            absorbed_energy_J_m2: self.absorbed_energy_J_m2(),
            radiated_energy_J_m2: self.radiated_energy_J_m2(),
            convected_energy_J_m2: self.convected_energy_J_m2(),
            stored_energy_J_m2: self.stored_energy_J_m2(),
            energy_balance_residual_J_m2: self.energy_balance_residual_J_m2(),
            radiated_flux_W_m2: self.radiated_flux_W_m2(),
            convective_flux_W_m2: self.convective_flux_W_m2(),
            heat_transfer_coefficient_W_m2K: self.heat_transfer_coefficient_W_m2K(),
            flow_regime: self.flow_regime().code(),
            solar_flux_absorbed_W_m2: self.solar_flux_absorbed_W_m2(),
            aerogel_solid_gas_conductivity_W_mK: self.aerogel_solid_gas_conductivity_W_mK(),
        }
    }
    /// Cumulative integrator statistics.
    pub fn solver_stats(&self) -> Ros3Stats {
        self.solver.stats()
    }
}

#[cfg(test)]
mod tests;
