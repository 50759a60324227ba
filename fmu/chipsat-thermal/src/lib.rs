//! `ChipSatThermal`: FMI 2.0 Co-Simulation FMU of the ChipSat heating and
//! thermal response, a thin wrapper of [`aem_thermal`] on the `aem-fmu` layer.
//!
//! Inputs are the entry model's ambient gas state (`density`, `velocity`,
//! `temperature`, `pressure`, `knudsen`), held constant over a communication
//! step. Everything is per unit face area. See `README.md` in this crate for
//! the variable table and the behaviours.
//!
//! The bare chip is a Model Exchange FMU too ([`aem_fmu::ModelExchange`] on [`Sim`]): four
//! continuous states (chip temperature, radiated and convected energy, heat load) on the
//! right-hand side the Co-Simulation integrator steps, five event indicators (melt, the
//! temperature limit, the chip's heating rate for the peak, the two regime edges of the
//! heating). A shielded chip (aerogel_thickness > 0) has a parameter-dependent number of nodes
//! and is Co-Simulation only: its Model Exchange functions refuse with a message.

use std::sync::LazyLock;

use aem_fmu::{
    BaseUnit, DefaultExperiment, Logger, ModelError, ModelInfo, OneStep, OneStepPhysics, Setup,
    StepOutcome, UnitDef, Values,
};
use aem_thermal::{
    ThermalConfig, ThermalError, ThermalInputs, ThermalModel, ThermalOutputs, ThermalSnapshot,
};
use serde::{Deserialize, Serialize};

const fn unit(name: &'static str, base: BaseUnit) -> UnitDef {
    UnitDef::new(name, base)
}
const ONE: BaseUnit = BaseUnit::ONE;

static UNITS: &[UnitDef] = &[
    unit("1", ONE),
    unit("s", BaseUnit { s: 1, ..ONE }),
    unit("m", BaseUnit { m: 1, ..ONE }).display(&[aem_fmu::KM, aem_fmu::MM, aem_fmu::UM]),
    unit("1/m", BaseUnit { m: -1, ..ONE }),
    unit("rad", BaseUnit { rad: 1, ..ONE }).display(&[aem_fmu::DEG]),
    unit("K", BaseUnit { k: 1, ..ONE }).display(&[aem_fmu::DEG_C]),
    unit("K/s", BaseUnit { k: 1, s: -1, ..ONE }),
    unit(
        "kg/m3",
        BaseUnit {
            kg: 1,
            m: -3,
            ..ONE
        },
    ),
    unit("m/s", BaseUnit { m: 1, s: -1, ..ONE }),
    unit(
        "Pa",
        BaseUnit {
            kg: 1,
            m: -1,
            s: -2,
            ..ONE
        },
    ),
    unit(
        "W/m2",
        BaseUnit {
            kg: 1,
            s: -3,
            ..ONE
        },
    ),
    unit(
        "J/m2",
        BaseUnit {
            kg: 1,
            s: -2,
            ..ONE
        },
    ),
    unit(
        "W/(m2.K)",
        BaseUnit {
            kg: 1,
            s: -3,
            k: -1,
            ..ONE
        },
    ),
    unit(
        "W/(m.K)",
        BaseUnit {
            kg: 1,
            m: 1,
            s: -3,
            k: -1,
            ..ONE
        },
    ),
    unit(
        "J/(kg.K)",
        BaseUnit {
            m: 2,
            s: -2,
            k: -1,
            ..ONE
        },
    ),
    unit(
        "kg/mol",
        BaseUnit {
            kg: 1,
            mol: -1,
            ..ONE
        },
    ),
    unit(
        "Pa.s",
        BaseUnit {
            kg: 1,
            m: -1,
            s: -1,
            ..ONE
        },
    ),
    // kg^0.5/m: FMI 2.0 base-unit exponents are integers, so no BaseUnit.
    UnitDef {
        name: "kg0.5/m",
        base: None,
        display: &[],
    },
];

// The default Venus entry (ChipSatEntry's defaults) at its peak heat flux, 9.58 kW/m2 free
// molecular: t = 396 s, altitude 122.76 km. The start values of the inputs.
const PEAK_DENSITY: f64 = 2.6303071723057904e-7;
const PEAK_VELOCITY: f64 = 4176.1451016167275;
const PEAK_TEMPERATURE: f64 = 193.9633451793007;
const PEAK_PRESSURE: f64 = 0.0100050492974617;
const PEAK_KNUDSEN: f64 = 55.55695415856577;

/// `ModelStructure` dependencies (checked by perturbing every known in `tests/interop.rs`).
mod deps {
    use super::vr::*;
    /// The aerodynamic flux and the convective coefficient: inputs and correlations.
    pub const FLUX: &[u32] = &[
        DENSITY,
        VELOCITY,
        TEMPERATURE,
        KNUDSEN,
        GAS,
        ENERGY_ACCOMMODATION,
        NOSE_RADIUS,
        PLATE_LENGTH,
        MIN_NUSSELT,
        SMOOTH_REGIME_EDGES,
        ANGLE_OF_ATTACK,
        ATTITUDE,
        GAS_MOLAR_MASS,
        GAS_HEAT_CAPACITY_RATIO,
        GAS_VISCOSITY_REF,
        GAS_VISCOSITY_REF_TEMPERATURE,
        GAS_SUTHERLAND_CONSTANT,
        SUTTON_GRAVES_K,
    ];
    /// The convective flux h (T_gas - T) on both faces.
    pub const CONVECTION: &[u32] = &[
        DENSITY,
        VELOCITY,
        TEMPERATURE,
        KNUDSEN,
        GAS,
        PLATE_LENGTH,
        MIN_NUSSELT,
        INITIAL_TEMPERATURE,
        GAS_MOLAR_MASS,
        GAS_HEAT_CAPACITY_RATIO,
        GAS_VISCOSITY_REF,
        GAS_VISCOSITY_REF_TEMPERATURE,
        GAS_SUTHERLAND_CONSTANT,
    ];
    /// The radiated flux to the sink.
    pub const RADIATION: &[u32] = &[
        TEMPERATURE,
        EMISSIVITY,
        SINK_MODE,
        SINK_TEMPERATURE,
        INITIAL_TEMPERATURE,
    ];
    /// The absorbed sunlight.
    pub const SOLAR: &[u32] = &[SOLAR_FLUX, SOLAR_ABSORPTIVITY, SOLAR_ZENITH_ANGLE];
    /// The aerogel's solid + gas conductivity.
    pub const AEROGEL_K: &[u32] = &[PRESSURE, AEROGEL_CONDUCTIVITY, AEROGEL_CONDUCTIVITY_MODEL];
    pub const PRESSURE_ONLY: &[u32] = &[PRESSURE];
    /// The inputs that act on the outputs at once (fmi2SetReal in step mode).
    pub const INPUTS: &[u32] = &[DENSITY, VELOCITY, TEMPERATURE, KNUDSEN];
    /// The absorbed aerodynamic flux: the flow and its regime (not the gas temperature).
    pub const FLUX_INPUTS: &[u32] = &[DENSITY, VELOCITY, KNUDSEN];
    pub const T0: &[u32] = &[INITIAL_TEMPERATURE];
    pub const OVER_LIMIT: &[u32] = &[INITIAL_TEMPERATURE, TEMPERATURE_LIMIT];
    pub const KN: &[u32] = &[KNUDSEN];
    pub const NONE: &[u32] = &[];
    /// Model Exchange: the chip temperature state (a bare chip's surface is its chip).
    pub const CHIP: &[u32] = &[CHIP_TEMPERATURE];
    /// The inputs and the chip temperature state.
    pub const INPUTS_AND_CHIP: &[u32] =
        &[DENSITY, VELOCITY, TEMPERATURE, KNUDSEN, CHIP_TEMPERATURE];
    /// The radiated flux: the chip and the sink (the ambient temperature with sink_mode =
    /// "ambient").
    pub const RADIATIVE: &[u32] = &[TEMPERATURE, CHIP_TEMPERATURE];
    /// Every continuous state.
    pub const STATES: &[u32] = &[
        CHIP_TEMPERATURE,
        HEAT_LOAD,
        RADIATED_ENERGY,
        CONVECTED_ENERGY,
    ];
}

/// Model Exchange: the time derivatives of the bare chip's continuous states.
#[allow(non_snake_case)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rates {
    pub chip_temperature_K_s: f64,
    pub radiated_energy_W_m2: f64,
    pub convected_energy_W_m2: f64,
    pub heat_load_W_m2: f64,
}

/// Model Exchange: the event indicators (see `ThermalModel::me_event_indicators`).
#[allow(non_snake_case)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Indicators {
    pub melt_margin_K: f64,
    pub limit_margin_K: f64,
    pub heating_rate_K_s: f64,
    pub free_molecular_edge: f64,
    pub continuum_edge: f64,
}

/// The inputs' start values: the Venus entry at its peak heating.
fn peak_heating() -> ThermalInputs {
    ThermalInputs {
        density_kg_m3: PEAK_DENSITY,
        velocity_m_s: PEAK_VELOCITY,
        temperature_K: PEAK_TEMPERATURE,
        pressure_Pa: PEAK_PRESSURE,
        knudsen: PEAK_KNUDSEN,
    }
}

/// What the FMU records over the steps, besides the physics outputs.
#[allow(non_snake_case)]
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Record {
    /// The peak heat flux so far: over the steps taken (recorded at each doStep with the
    /// inputs it holds) and the current inputs, W/m2.
    pub peak_heat_flux_W_m2: f64,
    /// Crossings of temperature_limit by the chip.
    pub limit_crossings: u64,
    /// FMU time the chip reached melting_temperature, 0 while not melted, s.
    pub melt_time_s: f64,
}

// The binding: each physics field and its FMU variable, once. Start values of the parameters
// are `ThermalConfig::default()`, of the inputs the peak heating above.
aem_fmu::bind! {
    parameters config: ThermalConfig = { ThermalConfig::default() } {
        gas => gas = 10 as keyword: .describe("Planet / gas: \"venus\" (CO2, VIRA), \"earth\" (air) or \"custom\" (gas_molar_mass, gas_heat_capacity_ratio, gas_viscosity_ref, gas_viscosity_ref_temperature, gas_sutherland_constant, sutton_graves_k)"),
        energy_accommodation => energy_accommodation = 11: .unit("1").range(0.0, 1.0)
            .describe("Free-molecular energy accommodation coefficient"),
        nose_radius_m => nose_radius = 12: .unit("m").min(0.0).declared_type("Length")
            .describe("Effective nose radius for Sutton-Graves (> 0)"),
        plate_length_m => plate_length = 13: .unit("m").min(0.0).declared_type("Length")
            .describe("Flat-plate length of the convective correlation (> 0)"),
        min_nusselt => min_nusselt = 14: .unit("1").min(0.0)
            .describe("Still-gas conduction floor of the Nusselt number (8/pi: thin disc)"),
        smooth_regime_edges => smooth_regime_edges = 15:
            .describe("Blend the transitional bridge into the limits so that the flux is continuous in Kn"),
        chip_thickness_m => chip_thickness = 16: .unit("m").min(0.0).declared_type("Thickness")
            .describe("Silicon chip thickness (> 0)"),
        chip_density_kg_m3 => chip_density = 17: .unit("kg/m3").min(0.0)
            .describe("Silicon density (> 0)"),
        aerogel_thickness_m => aerogel_thickness = 18: .unit("m").min(0.0).declared_type("Thickness")
            .describe("Aerogel shield thickness on the windward face (0 = bare chip, else >= 1e-6; set ChipSatEntry's shield_thickness to the same value for the shield's mass)"),
        aerogel_nodes => aerogel_nodes = 19: .range(1.0, 50.0)
            .describe("Conduction elements through the aerogel (1 = lumped)"),
        aerogel_density_kg_m3 => aerogel_density = 20: .unit("kg/m3").min(0.0)
            .describe("Aerogel density (> 0)"),
        aerogel_specific_heat_J_kgK => aerogel_specific_heat = 21: .unit("J/(kg.K)").min(0.0)
            .describe("Aerogel specific heat (> 0)"),
        aerogel_conductivity_W_mK => aerogel_conductivity = 22: .unit("W/(m.K)").min(0.0)
            .describe("Aerogel solid + gas conductivity (> 0)"),
        aerogel_extinction_1_m => aerogel_extinction = 23: .unit("1/m").min(0.0)
            .describe("Aerogel Rosseland extinction coefficient (> 0)"),
        emissivity => emissivity = 24: .unit("1").range(0.0, 1.0)
            .describe("Total hemispherical emissivity of both faces, in (0, 1]"),
        sink_mode => sink_mode = 25 as keyword:
            .describe("Radiative sink: \"ambient\" (input temperature) or \"fixed\" (sink_temperature)"),
        sink_temperature_K => sink_temperature = 26: .unit("K").min(0.0).declared_type("Temperature")
            .describe("Fixed radiative sink temperature (sink_mode = \"fixed\")"),
        initial_temperature_K => initial_temperature = 27: .unit("K").min(0.0).declared_type("Temperature")
            .describe("Initial temperature of every node (> 0, below melting_temperature)"),
        temperature_limit_K => temperature_limit = 28: .unit("K").min(0.0).declared_type("Temperature")
            .describe("Electronics temperature limit (125 C)"),
        melting_temperature_K => melting_temperature = 29: .unit("K").min(0.0).declared_type("Temperature")
            .describe("Silicon melting point"),
        rtol => rtol = 30: .unit("1").range(1e-12, 0.1)
            .describe("Integrator relative tolerance, in [1e-12, 0.1)"),
        atol_temperature_K => atol_temperature = 31: .unit("K").min(0.0)
            .describe("Integrator absolute tolerance on temperatures (> 0)"),
        atol_energy_J_m2 => atol_energy = 32: .unit("J/m2").min(0.0)
            .describe("Integrator absolute tolerance on the energy accumulators (> 0)"),
        // gas = "custom" (0 = unset; required for custom, refused for venus/earth)
        gas_molar_mass_kg_mol => gas_molar_mass = 70: .unit("kg/mol").min(0.0)
            .describe("gas = \"custom\": molar mass M (> 0; CO2 0.04401); c_p = gamma/(gamma-1) R*/M"),
        gas_heat_capacity_ratio => gas_heat_capacity_ratio = 71: .unit("1").min(0.0)
            .describe("gas = \"custom\": ratio of specific heats gamma, in (1, 5/3] (CO2 1.29 at 300 K, 1.33 at 210 K); conductivity by Eucken, k = mu (c_p + 5/4 R*/M)"),
        gas_viscosity_ref_Pa_s => gas_viscosity_ref = 72: .unit("Pa.s").min(0.0)
            .describe("gas = \"custom\": Sutherland reference viscosity mu_ref (> 0; CO2 1.370e-5), mu = mu_ref (T/T_ref)^1.5 (T_ref + S)/(T + S)"),
        gas_viscosity_ref_temperature_K => gas_viscosity_ref_temperature = 73: .unit("K").min(0.0)
            .describe("gas = \"custom\": temperature T_ref of gas_viscosity_ref (> 0; CO2 273)"),
        gas_sutherland_constant_K => gas_sutherland_constant = 74: .unit("K").min(0.0)
            .describe("gas = \"custom\": Sutherland constant S (> 0; CO2 222)"),
        sutton_graves_k => sutton_graves_k = 75: .unit("kg0.5/m").min(0.0)
            .describe("gas = \"custom\": Sutton-Graves k of the continuum heating k sqrt(rho/nose_radius) v^3 (> 0; CO2 1.898e-4)"),
        // Incidence, sunlight and the aerogel's pressure dependence (issue 15, section 5)
        angle_of_attack_rad => angle_of_attack = 80: .unit("rad").range(0.0, std::f64::consts::FRAC_PI_2).declared_type("Angle")
            .describe("Angle between the flow and the plate, in [0, pi/2] (pi/2 = broadside); the aerodynamic flux per plate area scales with its sine (set it as ChipSatEntry's angle_of_attack; attitude = \"broadside\" only)"),
        attitude => attitude = 81 as keyword: .describe("\"broadside\" (at angle_of_attack, the flux on the windward face) or \"tumbling\" (orientation-averaged projected area: half the broadside flux, shared by both faces)"),
        solar_flux_W_m2 => solar_flux = 82: .unit("W/m2").range(0.0, aem_thermal::MAX_SOLAR_FLUX_W_M2)
            .describe("Solar irradiance at the chip, normal to the sun (0 = night; Venus above the clouds about 2600; held at all altitudes)"),
        solar_absorptivity => solar_absorptivity = 83: .unit("1").range(0.0, 1.0)
            .describe("Solar absorptivity of the sunlit face (no effect while solar_flux = 0)"),
        solar_zenith_angle_rad => solar_zenith_angle = 84: .unit("rad").range(0.0, std::f64::consts::FRAC_PI_2).declared_type("Angle")
            .describe("Angle between the sun and the normal of the sunlit (leeward, chip) face, in [0, pi/2]; absorbed = solar_absorptivity solar_flux cos(solar_zenith_angle)"),
        aerogel_conductivity_model => aerogel_conductivity_model = 85 as keyword: .describe("Aerogel solid + gas conductivity: \"constant\" (aerogel_conductivity) or \"pressure\" (rarefied pore gas at the pressure input, fitted to 9.3 mW/(m K) at 1 atm and 3.2 at 0.1 atm; aerogel_conductivity must stay at its start value)"),
    }
    // The start values are the Venus entry's conditions at its peak heating, so that a
    // stand-alone run shows the chip heating towards radiative equilibrium.
    inputs inputs: ThermalInputs = { peak_heating() } {
        density_kg_m3 => density = 1: .unit("kg/m3").min(0.0)
            .describe("Ambient gas density"),
        velocity_m_s => velocity = 2: .unit("m/s")
            .describe("Speed relative to the gas (sign ignored)"),
        temperature_K => temperature = 3: .unit("K").min(0.0).declared_type("Temperature")
            .describe("Ambient gas temperature (> 0); the radiative sink when sink_mode = \"ambient\""),
        pressure_Pa => pressure = 4: .unit("Pa").min(0.0)
            .describe("Ambient pressure: the gas in the aerogel's pores with aerogel_conductivity_model = \"pressure\" (else validated only)"),
        knudsen => knudsen = 5: .unit("1").min(0.0)
            .describe("Knudsen number (> 0): free molecular above 10, continuum below 0.1"),
    }
    outputs outputs: ThermalOutputs {
        heat_flux_W_m2 => heat_flux = 40: .unit("W/m2").initial_deps(deps::FLUX).output_deps(deps::FLUX_INPUTS)
            .describe("Absorbed aerodynamic heat flux per unit plate area: on the windward face (broadside) or shared by both faces (tumbling); held over a step, or following the inputs extrapolated with their derivatives"),
        surface_temperature_K => surface_temperature = 41: .unit("K").declared_type("Temperature").initial_deps(deps::T0).output_deps(deps::CHIP)
            .describe("Windward surface temperature (= chip temperature for a bare chip)"),
        chip_temperature_K => chip_temperature = 42: .unit("K").declared_type("Temperature").initial_deps(deps::T0).output_deps(deps::CHIP).nominal(500.0)
            .describe("Chip temperature"),
        heat_load_J_m2 => heat_load = 43: .unit("J/m2").initial_deps(deps::NONE).output_deps(&[vr::HEAT_LOAD]).nominal(1e5)
            .describe("Time integral of heat_flux (exact)"),
        peak_chip_temperature_K => peak_chip_temperature = 44: .unit("K").declared_type("Temperature").initial_deps(deps::T0).output_deps(deps::CHIP)
            .describe("Highest chip temperature so far (internal steps and interior maxima included)"),
        chip_over_limit => chip_over_limit = 45: .initial_deps(deps::OVER_LIMIT).output_deps(deps::NONE)
            .describe("The chip is above temperature_limit now"),
        melted => melted = 46: .initial_deps(deps::NONE).output_deps(deps::NONE)
            .describe("The chip has reached melting_temperature (latched; latent heat not modelled)"),
        absorbed_energy_J_m2 => absorbed_energy = 47: .unit("J/m2").initial_deps(deps::NONE).output_deps(&[vr::HEAT_LOAD])
            .describe("Absorbed aerodynamic energy (= heat_load)"),
        radiated_energy_J_m2 => radiated_energy = 48: .unit("J/m2").initial_deps(deps::NONE).output_deps(&[vr::RADIATED_ENERGY]).nominal(1e5)
            .describe("Energy radiated away (net of sink back-radiation)"),
        convected_energy_J_m2 => convected_energy = 49: .unit("J/m2").initial_deps(deps::NONE).output_deps(&[vr::CONVECTED_ENERGY]).nominal(1e5)
            .describe("Energy lost to the gas by convection (negative when the gas heats the chip)"),
        stored_energy_J_m2 => stored_energy = 50: .unit("J/m2").initial_deps(deps::NONE).output_deps(deps::CHIP)
            .describe("Heat stored since the start (exact enthalpy change)"),
        energy_balance_residual_J_m2 => energy_balance_residual = 51: .unit("J/m2").initial_deps(deps::NONE).output_deps(deps::STATES)
            .describe("absorbed - radiated - convected - stored (0 up to integration error)"),
        radiated_flux_W_m2 => radiated_flux = 53: .unit("W/m2").initial_deps(deps::RADIATION).output_deps(deps::RADIATIVE)
            .describe("Net radiated flux from both faces (positive = cooling)"),
        convective_flux_W_m2 => convective_flux = 54: .unit("W/m2").initial_deps(deps::CONVECTION).output_deps(deps::INPUTS_AND_CHIP)
            .describe("Net convective flux from the gas into the body, both faces (positive = heating)"),
        heat_transfer_coefficient_W_m2K => heat_transfer_coefficient = 55: .unit("W/(m2.K)").initial_deps(deps::FLUX).output_deps(deps::INPUTS)
            .describe("Convective heat-transfer coefficient on each face"),
        flow_regime => flow_regime = 56: .initial_deps(deps::KN).output_deps(deps::KN)
            .describe("Flow regime of the inputs: 0 free molecular, 1 transitional, 2 continuum"),
        solar_flux_absorbed_W_m2 => solar_flux_absorbed = 60: .unit("W/m2").initial_deps(deps::SOLAR).output_deps(deps::NONE)
            .describe("Absorbed solar flux on the sunlit (leeward, chip) face"),
        aerogel_solid_gas_conductivity_W_mK => aerogel_solid_gas_conductivity = 61: .unit("W/(m.K)").initial_deps(deps::AEROGEL_K).output_deps(deps::PRESSURE_ONLY)
            .describe("Aerogel solid + gas conductivity at the current pressure (the radiative part 16 sigma T^3/(3 extinction) adds at each element's temperature)"),
    }
    outputs record: Record {
        peak_heat_flux_W_m2 => peak_heat_flux = 52: .unit("W/m2").initial_deps(deps::FLUX).output_deps(deps::FLUX_INPUTS)
            .describe("Maximum of heat_flux over the run (exact: heat_flux is constant over each step)"),
        limit_crossings => limit_crossings = 57: .initial_deps(deps::NONE).output_deps(deps::NONE)
            .describe("Number of crossings of temperature_limit by the chip (either direction)"),
        melt_time_s => melt_time = 58: .unit("s").initial_deps(deps::NONE).output_deps(deps::NONE)
            .describe("Time the chip reached melting_temperature; 0 while melted is false"),
    }
    // Model Exchange (the bare chip): the derivatives of the continuous states (the outputs
    // chip_temperature, radiated_energy, convected_energy and heat_load) and the event
    // indicators; in Co-Simulation they hold their values at the communication point.
    locals rates: Rates {
        chip_temperature_K_s => der_chip_temperature = 90: .unit("K/s").derivative_of(vr::CHIP_TEMPERATURE).output_deps(deps::INPUTS_AND_CHIP)
            .describe("d chip_temperature/dt: absorbed + convected - radiated flux over the chip's heat capacity"),
        radiated_energy_W_m2 => der_radiated_energy = 91: .unit("W/m2").derivative_of(vr::RADIATED_ENERGY).output_deps(deps::RADIATIVE)
            .describe("d radiated_energy/dt = radiated_flux"),
        convected_energy_W_m2 => der_convected_energy = 92: .unit("W/m2").derivative_of(vr::CONVECTED_ENERGY).output_deps(deps::INPUTS_AND_CHIP)
            .describe("d convected_energy/dt = -convective_flux"),
        heat_load_W_m2 => der_heat_load = 93: .unit("W/m2").derivative_of(vr::HEAT_LOAD).output_deps(deps::FLUX_INPUTS)
            .describe("d heat_load/dt = heat_flux"),
    }
    locals indicators: Indicators {
        melt_margin_K => melt_margin = 94: .unit("K").event_indicator()
            .describe("Event indicator: chip_temperature - melting_temperature until melted (then 1)"),
        limit_margin_K => limit_margin = 95: .unit("K").event_indicator()
            .describe("Event indicator: chip_temperature - temperature_limit"),
        heating_rate_K_s => heating_rate = 96: .unit("K/s").event_indicator()
            .describe("Event indicator: d chip_temperature/dt (from + to -: a peak of the chip temperature)"),
        free_molecular_edge => free_molecular_edge = 97: .unit("1").event_indicator()
            .describe("Event indicator: knudsen - 10 (the free-molecular edge of the heating)"),
        continuum_edge => continuum_edge = 98: .unit("1").event_indicator()
            .describe("Event indicator: knudsen - 0.1 (the continuum edge of the heating)"),
    }
}

/// The model description, built once from the binding.
pub static INFO: LazyLock<ModelInfo> = LazyLock::new(|| ModelInfo {
    model_name: "ChipSatThermal",
    model_identifier: "ChipSatThermal",
    description: "ChipSat heating (free molecular / Matting / Sutton-Graves), radiation, \
                  convection and conduction through an optional aerogel shield, per unit area",
    author: "AEM",
    version: env!("CARGO_PKG_VERSION"),
    copyright: aem_fmu::COPYRIGHT,
    license: aem_fmu::LICENSE,
    units: UNITS,
    types: &[
        aem_fmu::types::LENGTH,
        aem_fmu::types::THICKNESS,
        aem_fmu::types::TEMPERATURE,
        aem_fmu::types::ANGLE,
    ],
    capabilities: aem_fmu::Capabilities {
        can_interpolate_inputs: true,
        max_output_derivative_order: 0,
    },
    variables: variables().leak(),
    // The default inputs (peak heating) heat the bare chip to radiative equilibrium
    // (about 570 K) within a few seconds; 0.1 s steps resolve the rise.
    default_experiment: Some(DefaultExperiment {
        start_time: Some(0.0),
        stop_time: Some(100.0),
        tolerance: None,
        step_size: Some(0.1),
    }),
});

/// A physics error as an FMU error naming the FMU variables.
pub fn model_error(e: ThermalError) -> ModelError {
    let mut m = aem_fmu::binding::named_error(&e.to_string(), &NAMES);
    // A step that ran out of its internal-step budget changed nothing: fmi2Discard (the
    // master may restore a state and retry with shorter steps).
    if matches!(e, ThermalError::Budget(_)) {
        m.severity = aem_fmu::Severity::Discard;
    }
    m
}

/// The running simulation (exists from fmi2ExitInitializationMode on).
pub struct Sim {
    phys: ThermalModel,
    /// FMU time of physics time 0.
    start_time: f64,
    peak_heat_flux: f64,
    limit_crossings: u64,
}

impl Sim {
    /// The physics model from the parameters in the store.
    fn physics(s: &Values) -> Result<ThermalModel, ModelError> {
        ThermalModel::new(config::read(s)?).map_err(model_error)
    }

    /// The peak heat flux so far: over the steps taken (`peak_heat_flux`, recorded at each
    /// doStep with the inputs it holds) and the current inputs. Not recorded at each
    /// fmi2SetReal: a master that sets the inputs one at a time passes through mixtures of old
    /// and new inputs (say, the new density with the old speed) that never act on the chip.
    fn peak_flux(&self) -> f64 {
        self.peak_heat_flux.max(self.phys.heat_flux_W_m2())
    }

    /// The outputs and the record (not the Model Exchange rates and indicators: in Model
    /// Exchange the layer writes those when a master asks for them).
    fn write_outputs_and_record(&self, s: &mut Values) {
        outputs::write(&self.phys.outputs(), s);
        let record = Record {
            peak_heat_flux_W_m2: self.peak_flux(),
            limit_crossings: self.limit_crossings,
            melt_time_s: self.phys.melt_time_s().map_or(0.0, |t| self.start_time + t),
        };
        record::write(&record, s);
    }
}

/// What a saved state holds.
#[derive(Serialize, Deserialize)]
pub struct Saved {
    start_time: f64,
    peak_heat_flux: f64,
    limit_crossings: u64,
    snapshot: ThermalSnapshot,
}

impl OneStepPhysics for Sim {
    fn info() -> &'static ModelInfo {
        &INFO
    }

    type Saved = Saved;
    const STATE_VERSION: u32 = 1;

    fn build(setup: &Setup, s: &Values, log: &mut Logger) -> Result<Self, ModelError> {
        let mut sim = Sim {
            phys: Self::physics(s)?,
            start_time: setup.start_time,
            peak_heat_flux: 0.0,
            limit_crossings: 0,
        };
        sim.set_inputs(s, log)?;
        log.event(&format!(
            "ChipSatThermal: {} nodes, gas {:?}, T0 = {} K, heat flux {} W/m2 at t = {}",
            sim.phys.n_nodes(),
            sim.phys.config().gas,
            sim.phys.chip_temperature_K(),
            sim.phys.heat_flux_W_m2(),
            setup.start_time
        ));
        Ok(sim)
    }

    fn set_inputs(&mut self, s: &Values, _log: &mut Logger) -> Result<(), ModelError> {
        self.phys.set_inputs(inputs::read(s)?).map_err(model_error)
    }

    fn step(
        &mut self,
        t: f64,
        h: f64,
        s: &Values,
        log: &mut Logger,
    ) -> Result<StepOutcome, ModelError> {
        // The inputs over the step: the values at the communication point, extrapolated
        // with the derivatives the master gave (second-order coupling), else held.
        self.phys
            .set_input_ramp(inputs::read(s)?, inputs::rates(s))
            .map_err(model_error)?;
        self.peak_heat_flux = self.peak_flux();
        let target = (t + h - self.start_time).max(self.phys.time_s());
        let was_over = self.phys.chip_over_limit();
        let out = self.phys.advance_to(target).map_err(model_error)?;
        self.limit_crossings += out.limit_crossings as u64;
        if out.limit_crossings > 0 {
            log.event(&format!(
                "ChipSatThermal: chip temperature crossed temperature_limit = {} K {} time(s) in the step [{t}, {}] (over the limit: {} -> {})",
                self.phys.config().temperature_limit_K,
                out.limit_crossings,
                t + h,
                was_over,
                self.phys.chip_over_limit()
            ));
        }
        if out.melted_in_step {
            log.event(&format!(
                "ChipSatThermal: the chip reached melting_temperature = {} K at t = {} (latent heat is not modelled; the simulation continues)",
                self.phys.config().melting_temperature_K,
                self.start_time + self.phys.melt_time_s().unwrap_or(out.time_s)
            ));
        }
        Ok(StepOutcome::Complete)
    }

    fn write_outputs(&self, s: &mut Values) {
        self.write_outputs_and_record(s);
        // the Model Exchange variables at the communication point (the bare chip's)
        if let (Ok(d), Ok(z)) = (self.phys.me_derivatives(), self.phys.me_event_indicators()) {
            rates::write(&Rates::from(d), s);
            indicators::write(&Indicators::from(z), s);
        }
    }

    fn model_exchange(&mut self) -> Option<&mut dyn aem_fmu::ModelExchange> {
        Some(self)
    }

    fn save(&self) -> Saved {
        Saved {
            start_time: self.start_time,
            peak_heat_flux: self.peak_heat_flux,
            limit_crossings: self.limit_crossings,
            snapshot: self.phys.snapshot(),
        }
    }

    fn restore(s: &Values, saved: Saved) -> Result<Self, ModelError> {
        let mut phys = Self::physics(s)?;
        phys.restore(&saved.snapshot).map_err(model_error)?;
        Ok(Sim {
            phys,
            start_time: saved.start_time,
            peak_heat_flux: saved.peak_heat_flux,
            limit_crossings: saved.limit_crossings,
        })
    }
}

impl From<[f64; aem_thermal::ME_STATES]> for Rates {
    fn from(d: [f64; aem_thermal::ME_STATES]) -> Self {
        Rates {
            chip_temperature_K_s: d[0],
            radiated_energy_W_m2: d[1],
            convected_energy_W_m2: d[2],
            heat_load_W_m2: d[3],
        }
    }
}

impl From<[f64; aem_thermal::ME_INDICATORS]> for Indicators {
    fn from(z: [f64; aem_thermal::ME_INDICATORS]) -> Self {
        Indicators {
            melt_margin_K: z[0],
            limit_margin_K: z[1],
            heating_rate_K_s: z[2],
            free_molecular_edge: z[3],
            continuum_edge: z[4],
        }
    }
}

impl Sim {
    /// Model Exchange: the master's time and the inputs in the store, into the physics.
    fn me_sync(&mut self, t: f64, s: &Values) -> Result<(), ModelError> {
        self.phys
            .me_set_time_and_inputs(t - self.start_time, inputs::read(s)?)
            .map_err(model_error)
    }
}

/// Model Exchange of the bare chip: the master integrates `ThermalModel::me_states` with
/// `ThermalModel::me_derivatives` (the ODE system the Co-Simulation Ros3 integrator steps);
/// the peak, the limit flag and the melt are updated in Event Mode, the peak heat flux at the
/// master's accepted points.
impl aem_fmu::ModelExchange for Sim {
    fn get_states(&self, x: &mut [f64]) -> Result<(), ModelError> {
        self.phys.me_supported().map_err(model_error)?;
        x.copy_from_slice(&self.phys.me_states());
        Ok(())
    }

    fn set_states(&mut self, x: &[f64], _s: &Values) -> Result<(), ModelError> {
        self.phys.me_set_states(x).map_err(model_error)
    }

    fn derivatives(&mut self, t: f64, s: &Values, dx: &mut [f64]) -> Result<(), ModelError> {
        self.me_sync(t, s)?;
        dx.copy_from_slice(&self.phys.me_derivatives().map_err(model_error)?);
        Ok(())
    }

    fn event_indicators(&mut self, t: f64, s: &Values, z: &mut [f64]) -> Result<(), ModelError> {
        self.me_sync(t, s)?;
        z.copy_from_slice(&self.phys.me_event_indicators().map_err(model_error)?);
        Ok(())
    }

    fn write_outputs(&mut self, t: f64, s: &mut Values) -> Result<(), ModelError> {
        self.me_sync(t, s)?;
        self.write_outputs_and_record(s);
        s.set_real(
            vr::PEAK_CHIP_TEMPERATURE,
            self.phys.me_peak_chip_temperature_K(),
        );
        Ok(())
    }

    fn event_update(
        &mut self,
        t: f64,
        s: &mut Values,
        log: &mut Logger,
    ) -> Result<aem_fmu::EventUpdate, ModelError> {
        self.me_sync(t, s)?;
        self.peak_heat_flux = self.peak_flux();
        let (crossed, melted) = self.phys.me_event();
        if crossed {
            self.limit_crossings += 1;
            log.event(&format!(
                "ChipSatThermal: chip temperature crossed temperature_limit = {} K at t = {t} (over the limit: {})",
                self.phys.config().temperature_limit_K,
                self.phys.chip_over_limit()
            ));
        }
        if melted {
            log.event(&format!(
                "ChipSatThermal: the chip reached melting_temperature = {} K at t = {t} (latent heat is not modelled; the simulation continues)",
                self.phys.config().melting_temperature_K
            ));
        }
        Ok(aem_fmu::EventUpdate::default())
    }

    fn completed_integrator_step(
        &mut self,
        t: f64,
        s: &mut Values,
        _log: &mut Logger,
    ) -> Result<bool, ModelError> {
        self.me_sync(t, s)?;
        self.peak_heat_flux = self.peak_flux();
        Ok(false)
    }
}

/// The ChipSatThermal FMU model.
pub type ChipSatThermal = OneStep<Sim>;

aem_fmu::export_fmu!(ChipSatThermal);
