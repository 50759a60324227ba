//! `ChipSatThermal`: FMI 2.0 Co-Simulation FMU of the ChipSat heating and
//! thermal response, a thin wrapper of [`aem_thermal`] on the `aem-fmu` layer.
//!
//! Inputs are the entry model's ambient gas state (`density`, `velocity`,
//! `temperature`, `pressure`, `knudsen`), held constant over a communication
//! step. Everything is per unit face area. See `README.md` in this crate for
//! the variable table and the behaviours.

use aem_fmu::{
    BaseUnit, DefaultExperiment, Logger, Model, ModelError, ModelInfo, Setup, StepOutcome, UnitDef,
    Values, Variable,
};
use aem_thermal::{
    FlowRegime, Gas, SinkMode, ThermalConfig, ThermalError, ThermalInputs, ThermalModel,
    ThermalSnapshot,
};
use serde::{Deserialize, Serialize};

/// Pinned value references. Never renumber or reuse one.
pub mod vr {
    pub const TIME: u32 = 0;
    // inputs
    pub const DENSITY: u32 = 1;
    pub const VELOCITY: u32 = 2;
    pub const TEMPERATURE: u32 = 3;
    pub const PRESSURE: u32 = 4;
    pub const KNUDSEN: u32 = 5;
    // parameters (fixed)
    pub const GAS: u32 = 10;
    pub const ENERGY_ACCOMMODATION: u32 = 11;
    pub const NOSE_RADIUS: u32 = 12;
    pub const PLATE_LENGTH: u32 = 13;
    pub const MIN_NUSSELT: u32 = 14;
    pub const SMOOTH_REGIME_EDGES: u32 = 15;
    pub const CHIP_THICKNESS: u32 = 16;
    pub const CHIP_DENSITY: u32 = 17;
    pub const AEROGEL_THICKNESS: u32 = 18;
    pub const AEROGEL_NODES: u32 = 19;
    pub const AEROGEL_DENSITY: u32 = 20;
    pub const AEROGEL_SPECIFIC_HEAT: u32 = 21;
    pub const AEROGEL_CONDUCTIVITY: u32 = 22;
    pub const AEROGEL_EXTINCTION: u32 = 23;
    pub const EMISSIVITY: u32 = 24;
    pub const SINK_MODE: u32 = 25;
    pub const SINK_TEMPERATURE: u32 = 26;
    pub const INITIAL_TEMPERATURE: u32 = 27;
    pub const TEMPERATURE_LIMIT: u32 = 28;
    pub const MELTING_TEMPERATURE: u32 = 29;
    pub const RTOL: u32 = 30;
    pub const ATOL_TEMPERATURE: u32 = 31;
    pub const ATOL_ENERGY: u32 = 32;
    // outputs
    pub const HEAT_FLUX: u32 = 40;
    pub const SURFACE_TEMPERATURE: u32 = 41;
    pub const CHIP_TEMPERATURE: u32 = 42;
    pub const HEAT_LOAD: u32 = 43;
    pub const PEAK_CHIP_TEMPERATURE: u32 = 44;
    pub const CHIP_OVER_LIMIT: u32 = 45;
    pub const MELTED: u32 = 46;
    pub const ABSORBED_ENERGY: u32 = 47;
    pub const RADIATED_ENERGY: u32 = 48;
    pub const CONVECTED_ENERGY: u32 = 49;
    pub const STORED_ENERGY: u32 = 50;
    pub const ENERGY_BALANCE_RESIDUAL: u32 = 51;
    pub const PEAK_HEAT_FLUX: u32 = 52;
    pub const RADIATED_FLUX: u32 = 53;
    pub const CONVECTIVE_FLUX: u32 = 54;
    pub const HEAT_TRANSFER_COEFFICIENT: u32 = 55;
    pub const FLOW_REGIME: u32 = 56;
    pub const LIMIT_CROSSINGS: u32 = 57;
    pub const MELT_TIME: u32 = 58;
    // parameters of gas = "custom" (fixed)
    pub const GAS_MOLAR_MASS: u32 = 70;
    pub const GAS_HEAT_CAPACITY_RATIO: u32 = 71;
    pub const GAS_VISCOSITY_REF: u32 = 72;
    pub const GAS_VISCOSITY_REF_TEMPERATURE: u32 = 73;
    pub const GAS_SUTHERLAND_CONSTANT: u32 = 74;
    pub const SUTTON_GRAVES_K: u32 = 75;
}

const fn unit(name: &'static str, base: BaseUnit) -> UnitDef {
    UnitDef::new(name, base)
}
const ONE: BaseUnit = BaseUnit::ONE;

static UNITS: &[UnitDef] = &[
    unit("1", ONE),
    unit("s", BaseUnit { s: 1, ..ONE }),
    unit("m", BaseUnit { m: 1, ..ONE }).display(&[aem_fmu::KM, aem_fmu::MM, aem_fmu::UM]),
    unit("1/m", BaseUnit { m: -1, ..ONE }),
    unit("K", BaseUnit { k: 1, ..ONE }).display(&[aem_fmu::DEG_C]),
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
    /// The inputs that act on the outputs at once (fmi2SetReal in step mode).
    pub const INPUTS: &[u32] = &[DENSITY, VELOCITY, TEMPERATURE, KNUDSEN];
    pub const T0: &[u32] = &[INITIAL_TEMPERATURE];
    pub const NONE: &[u32] = &[];
}

/// The variable table: the single source of the XML, the store, the GUID.
/// Start values equal `ThermalConfig::default()` (tested).
static VARIABLES: &[Variable] = &[
    Variable::real("time", vr::TIME)
        .independent()
        .unit("s")
        .describe("Simulation time"),
    // ----- inputs (from ChipSatEntry) -----
    // The start values are the Venus entry's conditions at its peak heating (PEAK_*), so
    // that a stand-alone run shows the chip heating towards radiative equilibrium.
    Variable::real_input("density", vr::DENSITY, "kg/m3", PEAK_DENSITY)
        .min(0.0)
        .describe("Ambient gas density"),
    Variable::real_input("velocity", vr::VELOCITY, "m/s", PEAK_VELOCITY)
        .describe("Speed relative to the gas (sign ignored)"),
    Variable::real_input("temperature", vr::TEMPERATURE, "K", PEAK_TEMPERATURE)
        .min(0.0)
        .declared_type("Temperature")
        .describe("Ambient gas temperature (> 0); the radiative sink when sink_mode = \"ambient\""),
    Variable::real_input("pressure", vr::PRESSURE, "Pa", PEAK_PRESSURE)
        .min(0.0)
        .describe("Ambient pressure (validated; not used by the present correlations)"),
    Variable::real_input("knudsen", vr::KNUDSEN, "1", PEAK_KNUDSEN)
        .min(0.0)
        .describe("Knudsen number (> 0): free molecular above 10, continuum below 0.1"),
    // ----- parameters -----
    Variable::string("gas", vr::GAS)
        .parameter()
        .fixed()
        .start_string("venus")
        .describe("Planet / gas: \"venus\" (CO2, VIRA), \"earth\" (air) or \"custom\" (gas_molar_mass, gas_heat_capacity_ratio, gas_viscosity_ref, gas_viscosity_ref_temperature, gas_sutherland_constant, sutton_graves_k)"),
    Variable::fixed_real("energy_accommodation", vr::ENERGY_ACCOMMODATION, "1", 1.0)
        .min(0.0)
        .max(1.0)
        .describe("Free-molecular energy accommodation coefficient"),
    Variable::fixed_real("nose_radius", vr::NOSE_RADIUS, "m", 0.01)
        .min(0.0)
        .declared_type("Length")
        .describe("Effective nose radius for Sutton-Graves (> 0)"),
    Variable::fixed_real("plate_length", vr::PLATE_LENGTH, "m", 0.01)
        .min(0.0)
        .declared_type("Length")
        .describe("Flat-plate length of the convective correlation (> 0)"),
    Variable::fixed_real(
        "min_nusselt",
        vr::MIN_NUSSELT,
        "1",
        8.0 / std::f64::consts::PI,
    )
    .min(0.0)
    .describe("Still-gas conduction floor of the Nusselt number (8/pi: thin disc)"),
    Variable::boolean("smooth_regime_edges", vr::SMOOTH_REGIME_EDGES)
        .parameter()
        .fixed()
        .start_boolean(true)
        .describe(
            "Blend the transitional bridge into the limits so that the flux is continuous in Kn",
        ),
    Variable::fixed_real("chip_thickness", vr::CHIP_THICKNESS, "m", 25e-6)
        .min(0.0)
        .declared_type("Thickness")
        .describe("Silicon chip thickness (> 0)"),
    Variable::fixed_real("chip_density", vr::CHIP_DENSITY, "kg/m3", 2330.0)
        .min(0.0)
        .describe("Silicon density (> 0)"),
    Variable::fixed_real("aerogel_thickness", vr::AEROGEL_THICKNESS, "m", 0.0)
        .min(0.0)
        .declared_type("Thickness")
        .describe("Aerogel shield thickness on the windward face (0 = bare chip; set ChipSatEntry's shield_thickness to the same value for the shield's mass)"),
    Variable::integer("aerogel_nodes", vr::AEROGEL_NODES)
        .parameter()
        .fixed()
        .start_integer(8)
        .min(1.0)
        .max(1000.0)
        .describe("Conduction elements through the aerogel (1 = lumped)"),
    Variable::fixed_real("aerogel_density", vr::AEROGEL_DENSITY, "kg/m3", 100.0)
        .min(0.0)
        .describe("Aerogel density (> 0)"),
    Variable::fixed_real(
        "aerogel_specific_heat",
        vr::AEROGEL_SPECIFIC_HEAT,
        "J/(kg.K)",
        900.0,
    )
    .min(0.0)
    .describe("Aerogel specific heat (> 0)"),
    Variable::fixed_real(
        "aerogel_conductivity",
        vr::AEROGEL_CONDUCTIVITY,
        "W/(m.K)",
        9.3e-3,
    )
    .min(0.0)
    .describe("Aerogel solid + gas conductivity (> 0)"),
    Variable::fixed_real("aerogel_extinction", vr::AEROGEL_EXTINCTION, "1/m", 2400.0)
        .min(0.0)
        .describe("Aerogel Rosseland extinction coefficient (> 0)"),
    Variable::fixed_real("emissivity", vr::EMISSIVITY, "1", 0.8)
        .min(0.0)
        .max(1.0)
        .describe("Total hemispherical emissivity of both faces, in (0, 1]"),
    Variable::string("sink_mode", vr::SINK_MODE)
        .parameter()
        .fixed()
        .start_string("ambient")
        .describe(
            "Radiative sink: \"ambient\" (input temperature) or \"fixed\" (sink_temperature)",
        ),
    Variable::fixed_real("sink_temperature", vr::SINK_TEMPERATURE, "K", 2.725)
        .min(0.0)
        .declared_type("Temperature")
        .describe("Fixed radiative sink temperature (sink_mode = \"fixed\")"),
    Variable::fixed_real("initial_temperature", vr::INITIAL_TEMPERATURE, "K", 300.0)
        .min(0.0)
        .declared_type("Temperature")
        .describe("Initial temperature of every node (> 0, below melting_temperature)"),
    Variable::fixed_real("temperature_limit", vr::TEMPERATURE_LIMIT, "K", 398.15)
        .min(0.0)
        .declared_type("Temperature")
        .describe("Electronics temperature limit (125 C)"),
    Variable::fixed_real("melting_temperature", vr::MELTING_TEMPERATURE, "K", 1687.0)
        .min(0.0)
        .declared_type("Temperature")
        .describe("Silicon melting point"),
    Variable::fixed_real("rtol", vr::RTOL, "1", 1e-8)
        .range(0.0, 0.1)
        .describe("Integrator relative tolerance, in (0, 0.1)"),
    Variable::fixed_real("atol_temperature", vr::ATOL_TEMPERATURE, "K", 1e-6)
        .min(0.0)
        .describe("Integrator absolute tolerance on temperatures (> 0)"),
    Variable::fixed_real("atol_energy", vr::ATOL_ENERGY, "J/m2", 1e-3)
        .min(0.0)
        .describe("Integrator absolute tolerance on the energy accumulators (> 0)"),
    // ----- gas = "custom" (0 = unset; required for custom, refused for venus/earth) -----
    Variable::fixed_real("gas_molar_mass", vr::GAS_MOLAR_MASS, "kg/mol", 0.0)
        .min(0.0)
        .describe("gas = \"custom\": molar mass M (> 0; CO2 0.04401); c_p = gamma/(gamma-1) R*/M"),
    Variable::fixed_real("gas_heat_capacity_ratio", vr::GAS_HEAT_CAPACITY_RATIO, "1", 0.0)
        .min(0.0)
        .describe("gas = \"custom\": ratio of specific heats gamma, in (1, 5/3] (CO2 1.29 at 300 K, 1.33 at 210 K); conductivity by Eucken, k = mu (c_p + 5/4 R*/M)"),
    Variable::fixed_real("gas_viscosity_ref", vr::GAS_VISCOSITY_REF, "Pa.s", 0.0)
        .min(0.0)
        .describe("gas = \"custom\": Sutherland reference viscosity mu_ref (> 0; CO2 1.370e-5), mu = mu_ref (T/T_ref)^1.5 (T_ref + S)/(T + S)"),
    Variable::fixed_real(
        "gas_viscosity_ref_temperature",
        vr::GAS_VISCOSITY_REF_TEMPERATURE,
        "K",
        0.0,
    )
    .min(0.0)
    .describe("gas = \"custom\": temperature T_ref of gas_viscosity_ref (> 0; CO2 273)"),
    Variable::fixed_real("gas_sutherland_constant", vr::GAS_SUTHERLAND_CONSTANT, "K", 0.0)
        .min(0.0)
        .describe("gas = \"custom\": Sutherland constant S (> 0; CO2 222)"),
    Variable::fixed_real("sutton_graves_k", vr::SUTTON_GRAVES_K, "kg0.5/m", 0.0)
        .min(0.0)
        .describe("gas = \"custom\": Sutton-Graves k of the continuum heating k sqrt(rho/nose_radius) v^3 (> 0; CO2 1.898e-4)"),
    // ----- outputs -----
    Variable::real_output("heat_flux", vr::HEAT_FLUX, "W/m2")
        .initial_deps(deps::FLUX)
        .output_deps(deps::INPUTS)
        .describe("Absorbed aerodynamic heat flux on the windward face (held over a step, or following the inputs extrapolated with their derivatives)"),
    Variable::real_output("surface_temperature", vr::SURFACE_TEMPERATURE, "K")
        .declared_type("Temperature")
        .initial_deps(deps::T0)
        .output_deps(deps::NONE)
        .describe("Windward surface temperature (= chip temperature for a bare chip)"),
    Variable::real_output("chip_temperature", vr::CHIP_TEMPERATURE, "K")
        .declared_type("Temperature")
        .initial_deps(deps::T0)
        .output_deps(deps::NONE)
        .describe("Chip temperature"),
    Variable::real_output("heat_load", vr::HEAT_LOAD, "J/m2")
        .initial_deps(deps::NONE)
        .output_deps(deps::NONE)
        .describe("Time integral of heat_flux (exact)"),
    Variable::real_output("peak_chip_temperature", vr::PEAK_CHIP_TEMPERATURE, "K")
        .declared_type("Temperature")
        .initial_deps(deps::T0)
        .output_deps(deps::NONE)
        .describe("Highest chip temperature so far (internal steps and interior maxima included)"),
    Variable::boolean("chip_over_limit", vr::CHIP_OVER_LIMIT)
        .output()
        .discrete()
        .initial_deps(&[vr::INITIAL_TEMPERATURE, vr::TEMPERATURE_LIMIT])
        .output_deps(deps::NONE)
        .describe("The chip is above temperature_limit now"),
    Variable::boolean("melted", vr::MELTED)
        .output()
        .discrete()
        .initial_deps(deps::NONE)
        .output_deps(deps::NONE)
        .describe("The chip has reached melting_temperature (latched; latent heat not modelled)"),
    Variable::real_output("absorbed_energy", vr::ABSORBED_ENERGY, "J/m2")
        .initial_deps(deps::NONE)
        .output_deps(deps::NONE)
        .describe("Absorbed aerodynamic energy (= heat_load)"),
    Variable::real_output("radiated_energy", vr::RADIATED_ENERGY, "J/m2")
        .initial_deps(deps::NONE)
        .output_deps(deps::NONE)
        .describe("Energy radiated away (net of sink back-radiation)"),
    Variable::real_output("convected_energy", vr::CONVECTED_ENERGY, "J/m2")
        .initial_deps(deps::NONE)
        .output_deps(deps::NONE)
        .describe("Energy lost to the gas by convection (negative when the gas heats the chip)"),
    Variable::real_output("stored_energy", vr::STORED_ENERGY, "J/m2")
        .initial_deps(deps::NONE)
        .output_deps(deps::NONE)
        .describe("Heat stored since the start (exact enthalpy change)"),
    Variable::real_output(
        "energy_balance_residual",
        vr::ENERGY_BALANCE_RESIDUAL,
        "J/m2",
    )
    .initial_deps(deps::NONE)
    .output_deps(deps::NONE)
    .describe("absorbed - radiated - convected - stored (0 up to integration error)"),
    Variable::real_output("peak_heat_flux", vr::PEAK_HEAT_FLUX, "W/m2").initial_deps(deps::FLUX)
    .output_deps(deps::INPUTS)
    .describe(
        "Maximum of heat_flux over the run (exact: heat_flux is constant over each step)",
    ),
    Variable::real_output("radiated_flux", vr::RADIATED_FLUX, "W/m2")
        .initial_deps(deps::RADIATION)
        .output_deps(deps::INPUTS)
        .describe("Net radiated flux from both faces (positive = cooling)"),
    Variable::real_output("convective_flux", vr::CONVECTIVE_FLUX, "W/m2").initial_deps(deps::CONVECTION)
    .output_deps(deps::INPUTS)
    .describe(
        "Net convective flux from the gas into the body, both faces (positive = heating)",
    ),
    Variable::real_output(
        "heat_transfer_coefficient",
        vr::HEAT_TRANSFER_COEFFICIENT,
        "W/(m2.K)",
    )
    .initial_deps(deps::FLUX)
    .output_deps(deps::INPUTS)
    .describe("Convective heat-transfer coefficient on each face"),
    Variable::integer("flow_regime", vr::FLOW_REGIME)
        .output()
        .discrete()
        .initial_deps(&[vr::KNUDSEN])
        .output_deps(&[vr::KNUDSEN])
        .describe("Flow regime of the inputs: 0 free molecular, 1 transitional, 2 continuum"),
    Variable::integer("limit_crossings", vr::LIMIT_CROSSINGS)
        .output()
        .discrete()
        .initial_deps(deps::NONE)
        .output_deps(deps::NONE)
        .describe("Number of crossings of temperature_limit by the chip (either direction)"),
    Variable::real_output("melt_time", vr::MELT_TIME, "s")
        .initial_deps(deps::NONE)
        .output_deps(deps::NONE)
        .describe("Time the chip reached melting_temperature; 0 while melted is false"),
];

pub static INFO: ModelInfo = ModelInfo {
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
    ],
    capabilities: aem_fmu::Capabilities {
        can_interpolate_inputs: true,
        max_output_derivative_order: 0,
    },
    variables: VARIABLES,
    // The default inputs (peak heating) heat the bare chip to radiative equilibrium
    // (about 570 K) within a few seconds; 0.1 s steps resolve the rise.
    default_experiment: Some(DefaultExperiment {
        start_time: Some(0.0),
        stop_time: Some(100.0),
        tolerance: None,
        step_size: Some(0.1),
    }),
};

/// (aem-thermal field or input name, FMU variable name).
pub const NAMES: &[(&str, &str)] = &[
    ("energy_accommodation", "energy_accommodation"),
    ("nose_radius_m", "nose_radius"),
    ("plate_length_m", "plate_length"),
    ("min_nusselt", "min_nusselt"),
    ("smooth_regime_edges", "smooth_regime_edges"),
    ("chip_thickness_m", "chip_thickness"),
    ("chip_density_kg_m3", "chip_density"),
    ("aerogel_thickness_m", "aerogel_thickness"),
    ("aerogel_nodes", "aerogel_nodes"),
    ("aerogel_density_kg_m3", "aerogel_density"),
    ("aerogel_specific_heat_J_kgK", "aerogel_specific_heat"),
    ("aerogel_conductivity_W_mK", "aerogel_conductivity"),
    ("aerogel_extinction_1_m", "aerogel_extinction"),
    ("emissivity", "emissivity"),
    ("sink_mode", "sink_mode"),
    ("sink_temperature_K", "sink_temperature"),
    ("initial_temperature_K", "initial_temperature"),
    ("temperature_limit_K", "temperature_limit"),
    ("melting_temperature_K", "melting_temperature"),
    ("rtol", "rtol"),
    ("atol_temperature_K", "atol_temperature"),
    ("atol_energy_J_m2", "atol_energy"),
    ("density_kg_m3", "density"),
    ("velocity_m_s", "velocity"),
    ("temperature_K", "temperature"),
    ("pressure_Pa", "pressure"),
    ("knudsen", "knudsen"),
    ("gas_molar_mass_kg_mol", "gas_molar_mass"),
    ("gas_heat_capacity_ratio", "gas_heat_capacity_ratio"),
    ("gas_viscosity_ref_Pa_s", "gas_viscosity_ref"),
    (
        "gas_viscosity_ref_temperature_K",
        "gas_viscosity_ref_temperature",
    ),
    ("gas_sutherland_constant_K", "gas_sutherland_constant"),
    ("sutton_graves_k", "sutton_graves_k"),
];

/// A physics error as an FMU error naming the FMU variables.
pub fn model_error(e: ThermalError) -> ModelError {
    let msg = match &e {
        ThermalError::InvalidParameter { parameter, message } => {
            aem_fmu::names::named_message("parameter", parameter, message, NAMES)
        }
        ThermalError::InvalidInput { input, message } => {
            aem_fmu::names::named_message("input", input, message, NAMES)
        }
        other => aem_fmu::names::rename_fields(&other.to_string(), NAMES),
    };
    ModelError::error(msg)
}

/// The physics configuration from the parameters in the store.
pub fn config_from_store(s: &Values) -> Result<ThermalConfig, ModelError> {
    let gas = Gas::from_name(s.string(vr::GAS)).ok_or_else(|| {
        ModelError::error(format!(
            "parameter 'gas' must be \"venus\", \"earth\" or \"custom\", got {:?}",
            s.string(vr::GAS)
        ))
    })?;
    let sink_mode = match s.string(vr::SINK_MODE).trim().to_ascii_lowercase().as_str() {
        "ambient" => SinkMode::Ambient,
        "fixed" => SinkMode::Fixed,
        other => {
            return Err(ModelError::error(format!(
                "parameter 'sink_mode' must be \"ambient\" or \"fixed\", got {other:?}"
            )))
        }
    };
    let nodes = s.integer(vr::AEROGEL_NODES);
    if nodes < 1 {
        return Err(ModelError::error(format!(
            "parameter 'aerogel_nodes' must be >= 1, got {nodes}"
        )));
    }
    Ok(ThermalConfig {
        gas,
        energy_accommodation: s.real(vr::ENERGY_ACCOMMODATION),
        nose_radius_m: s.real(vr::NOSE_RADIUS),
        plate_length_m: s.real(vr::PLATE_LENGTH),
        min_nusselt: s.real(vr::MIN_NUSSELT),
        smooth_regime_edges: s.boolean(vr::SMOOTH_REGIME_EDGES),
        chip_thickness_m: s.real(vr::CHIP_THICKNESS),
        chip_density_kg_m3: s.real(vr::CHIP_DENSITY),
        aerogel_thickness_m: s.real(vr::AEROGEL_THICKNESS),
        aerogel_nodes: nodes as usize,
        aerogel_density_kg_m3: s.real(vr::AEROGEL_DENSITY),
        aerogel_specific_heat_J_kgK: s.real(vr::AEROGEL_SPECIFIC_HEAT),
        aerogel_conductivity_W_mK: s.real(vr::AEROGEL_CONDUCTIVITY),
        aerogel_extinction_1_m: s.real(vr::AEROGEL_EXTINCTION),
        emissivity: s.real(vr::EMISSIVITY),
        sink_mode,
        sink_temperature_K: s.real(vr::SINK_TEMPERATURE),
        initial_temperature_K: s.real(vr::INITIAL_TEMPERATURE),
        temperature_limit_K: s.real(vr::TEMPERATURE_LIMIT),
        melting_temperature_K: s.real(vr::MELTING_TEMPERATURE),
        rtol: s.real(vr::RTOL),
        atol_temperature_K: s.real(vr::ATOL_TEMPERATURE),
        atol_energy_J_m2: s.real(vr::ATOL_ENERGY),
        gas_molar_mass_kg_mol: s.real(vr::GAS_MOLAR_MASS),
        gas_heat_capacity_ratio: s.real(vr::GAS_HEAT_CAPACITY_RATIO),
        gas_viscosity_ref_Pa_s: s.real(vr::GAS_VISCOSITY_REF),
        gas_viscosity_ref_temperature_K: s.real(vr::GAS_VISCOSITY_REF_TEMPERATURE),
        gas_sutherland_constant_K: s.real(vr::GAS_SUTHERLAND_CONSTANT),
        sutton_graves_k: s.real(vr::SUTTON_GRAVES_K),
    })
}

/// The physics inputs from the input variables in the store.
pub fn inputs_from_store(s: &Values) -> ThermalInputs {
    ThermalInputs {
        density_kg_m3: s.real(vr::DENSITY),
        velocity_m_s: s.real(vr::VELOCITY),
        temperature_K: s.real(vr::TEMPERATURE),
        pressure_Pa: s.real(vr::PRESSURE),
        knudsen: s.real(vr::KNUDSEN),
    }
}

/// The inputs' first time derivatives the master gave for the next step
/// (`fmi2SetRealInputDerivatives`; 0 where it gave none).
pub fn input_rates_from_store(s: &Values) -> ThermalInputs {
    ThermalInputs {
        density_kg_m3: s.real_derivative(vr::DENSITY),
        velocity_m_s: s.real_derivative(vr::VELOCITY),
        temperature_K: s.real_derivative(vr::TEMPERATURE),
        pressure_Pa: s.real_derivative(vr::PRESSURE),
        knudsen: s.real_derivative(vr::KNUDSEN),
    }
}

fn regime_code(r: FlowRegime) -> i32 {
    match r {
        FlowRegime::FreeMolecular => 0,
        FlowRegime::Transitional => 1,
        FlowRegime::Continuum => 2,
    }
}

/// The running simulation (exists from fmi2ExitInitializationMode on).
struct Sim {
    phys: ThermalModel,
    /// FMU time of physics time 0.
    start_time: f64,
    peak_heat_flux: f64,
    limit_crossings: u64,
}

impl Sim {
    /// Applies the store's inputs (from the current communication point on).
    fn apply_inputs(&mut self, s: &Values) -> Result<(), ModelError> {
        self.phys
            .set_inputs(inputs_from_store(s))
            .map_err(model_error)?;
        Ok(())
    }

    /// The peak heat flux so far: over the steps taken (`peak_heat_flux`, recorded at each
    /// doStep with the inputs it holds) and the current inputs. Not recorded at each
    /// fmi2SetReal: a master that sets the inputs one at a time passes through mixtures of old
    /// and new inputs (say, the new density with the old speed) that never act on the chip.
    fn peak_flux(&self) -> f64 {
        self.peak_heat_flux.max(self.phys.heat_flux_W_m2())
    }

    fn write_outputs(&self, s: &mut Values) {
        let p = &self.phys;
        s.set_real(vr::HEAT_FLUX, p.heat_flux_W_m2());
        s.set_real(vr::SURFACE_TEMPERATURE, p.surface_temperature_K());
        s.set_real(vr::CHIP_TEMPERATURE, p.chip_temperature_K());
        s.set_real(vr::HEAT_LOAD, p.heat_load_J_m2());
        s.set_real(vr::PEAK_CHIP_TEMPERATURE, p.peak_chip_temperature_K());
        s.set_boolean(vr::CHIP_OVER_LIMIT, p.chip_over_limit());
        s.set_boolean(vr::MELTED, p.melted());
        s.set_real(vr::ABSORBED_ENERGY, p.absorbed_energy_J_m2());
        s.set_real(vr::RADIATED_ENERGY, p.radiated_energy_J_m2());
        s.set_real(vr::CONVECTED_ENERGY, p.convected_energy_J_m2());
        s.set_real(vr::STORED_ENERGY, p.stored_energy_J_m2());
        s.set_real(
            vr::ENERGY_BALANCE_RESIDUAL,
            p.energy_balance_residual_J_m2(),
        );
        s.set_real(vr::PEAK_HEAT_FLUX, self.peak_flux());
        s.set_real(vr::RADIATED_FLUX, p.radiated_flux_W_m2());
        s.set_real(vr::CONVECTIVE_FLUX, p.convective_flux_W_m2());
        s.set_real(
            vr::HEAT_TRANSFER_COEFFICIENT,
            p.heat_transfer_coefficient_W_m2K(),
        );
        s.set_integer(vr::FLOW_REGIME, regime_code(p.flow_regime()));
        s.set_integer(
            vr::LIMIT_CROSSINGS,
            self.limit_crossings.min(i32::MAX as u64) as i32,
        );
        s.set_real(
            vr::MELT_TIME,
            p.melt_time_s().map_or(0.0, |t| self.start_time + t),
        );
    }
}

/// What `save_state` writes (serde_json, float-exact).
#[derive(Serialize, Deserialize)]
struct Saved {
    start_time: f64,
    peak_heat_flux: f64,
    limit_crossings: u64,
    snapshot: ThermalSnapshot,
}

/// The ChipSatThermal model: the simulation exists from
/// fmi2ExitInitializationMode on. Its integrator is one-step, so a snapshot
/// (`fmi2GetFMUstate`) is a plain copy and continuing and restoring follow the
/// same path (bit-identical).
#[derive(Default)]
pub struct ChipSatThermal {
    sim: Option<Sim>,
}

impl Model for ChipSatThermal {
    const INFO: &'static ModelInfo = &INFO;

    fn new() -> Self {
        Self::default()
    }

    fn exit_initialization(
        &mut self,
        setup: &Setup,
        s: &mut Values,
        log: &mut Logger,
    ) -> Result<(), ModelError> {
        let config = config_from_store(s)?;
        let phys = ThermalModel::new(config).map_err(model_error)?;
        let mut sim = Sim {
            phys,
            start_time: setup.start_time,
            peak_heat_flux: 0.0,
            limit_crossings: 0,
        };
        sim.apply_inputs(s)?;
        sim.write_outputs(s);
        log.event(&format!(
            "ChipSatThermal: {} nodes, gas {:?}, T0 = {} K, heat flux {} W/m2 at t = {}",
            sim.phys.n_nodes(),
            sim.phys.config().gas,
            sim.phys.chip_temperature_K(),
            sim.phys.heat_flux_W_m2(),
            setup.start_time
        ));
        self.sim = Some(sim);
        Ok(())
    }

    fn do_step(
        &mut self,
        t: f64,
        h: f64,
        s: &mut Values,
        log: &mut Logger,
    ) -> Result<StepOutcome, ModelError> {
        let sim = self
            .sim
            .as_mut()
            .ok_or_else(|| ModelError::error("ChipSatThermal: not initialized"))?;
        // The inputs over the step: the values at the communication point, extrapolated
        // with the derivatives the master gave (second-order coupling), else held.
        sim.phys
            .set_input_ramp(inputs_from_store(s), input_rates_from_store(s))
            .map_err(model_error)?;
        sim.peak_heat_flux = sim.peak_flux();
        let target = (t + h - sim.start_time).max(sim.phys.time_s());
        let was_over = sim.phys.chip_over_limit();
        let out = sim.phys.advance_to(target).map_err(model_error)?;
        sim.limit_crossings += out.limit_crossings as u64;
        if out.limit_crossings > 0 {
            log.event(&format!(
                "ChipSatThermal: chip temperature crossed temperature_limit = {} K {} time(s) in the step [{t}, {}] (over the limit: {} -> {})",
                sim.phys.config().temperature_limit_K,
                out.limit_crossings,
                t + h,
                was_over,
                sim.phys.chip_over_limit()
            ));
        }
        if out.melted_in_step {
            log.event(&format!(
                "ChipSatThermal: the chip reached melting_temperature = {} K at t = {} (latent heat is not modelled; the simulation continues)",
                sim.phys.config().melting_temperature_K,
                sim.start_time + sim.phys.melt_time_s().unwrap_or(out.time_s)
            ));
        }
        sim.write_outputs(s);
        Ok(StepOutcome::Complete)
    }

    fn on_set(
        &mut self,
        _vrs: &[u32],
        s: &mut Values,
        _log: &mut Logger,
    ) -> Result<(), ModelError> {
        // Inputs apply from the current communication point; the outputs with
        // direct feedthrough (heat_flux, fluxes, regime...) follow at once.
        if let Some(sim) = self.sim.as_mut() {
            sim.apply_inputs(s)?;
            sim.write_outputs(s);
        }
        Ok(())
    }

    fn save_state(&self) -> Vec<u8> {
        let saved = self.sim.as_ref().map(|sim| Saved {
            start_time: sim.start_time,
            peak_heat_flux: sim.peak_heat_flux,
            limit_crossings: sim.limit_crossings,
            snapshot: sim.phys.snapshot(),
        });
        serde_json::to_vec(&saved).expect("serialize ThermalSnapshot")
    }

    fn restore_state(&mut self, bytes: &[u8], s: &Values) -> Result<(), ModelError> {
        let saved: Option<Saved> = serde_json::from_slice(bytes)
            .map_err(|e| ModelError::error(format!("ChipSatThermal: corrupt model state: {e}")))?;
        let sim = match saved {
            None => None,
            Some(sv) => {
                // A fresh physics model from the state's parameters, then the
                // snapshot: `self` is only changed when everything worked.
                let mut phys = ThermalModel::new(config_from_store(s)?).map_err(model_error)?;
                phys.restore(&sv.snapshot).map_err(model_error)?;
                Some(Sim {
                    phys,
                    start_time: sv.start_time,
                    peak_heat_flux: sv.peak_heat_flux,
                    limit_crossings: sv.limit_crossings,
                })
            }
        };
        self.sim = sim;
        Ok(())
    }
}

aem_fmu::export_fmu!(ChipSatThermal);
