//! `ChipSatEntry`: the AEM entry model ([`aem_model::EntrySim`]) as an FMI 2.0
//! Co-Simulation FMU on the `aem-fmu` export layer.
//!
//! The variable table below is a public contract: value references are pinned
//! constants ([`vr`]) and are never renumbered or reused.
//!
//! Behaviour:
//! - `fmi2ExitInitializationMode` builds the [`EntryConfig`] from the parameters
//!   (starting from [`EntryConfig::chipsat_venus`], so the event lists are the
//!   library's defaults) and validates it; an invalid value is `fmi2Error`
//!   with a message naming the variable. The integrator's relative tolerance is
//!   the `rtol` parameter, or the master's tolerance when it passes one in
//!   `fmi2SetupExperiment` (clamped to [1e-14, 1e-2] with a warning).
//! - `fmi2DoStep(t, h)` is one `EntrySim::advance_to(t + h)`: the integrator
//!   carries across steps at its own pace, so the communication grid does not
//!   change the solution. A change of the `density_scale` input applies from
//!   the current communication point (the integrator restarts there).
//! - Ground impact inside a step: `fmi2Discard`, `fmi2Terminated` = true,
//!   `fmi2LastSuccessfulTime` = impact time, outputs at impact; any further
//!   `fmi2DoStep` is `fmi2Error`.
//! - FMU state = the library's [`EntrySnapshot`] (JSON, float exact). Taking
//!   it restarts the live integrator at the current point, so continuing and
//!   restoring follow bit-identical paths.
//! - Outputs that do not exist yet (time to ground before impact, altitudes of
//!   crossings not reached yet) are -1.

use std::cell::RefCell;
use std::path::Path;

use aem_fmu::{
    BaseUnit, DefaultExperiment, Logger, Model, ModelError, ModelInfo, Setup, StepOutcome, UnitDef,
    Values, Variable,
};
use aem_model::{
    Advance, Atmosphere, BuiltinAtmosphere, EntryConfig, EntrySim, EntrySnapshot, Planet,
    TransitionalModel, Vehicle,
};
use serde::{Deserialize, Serialize};

/// Pinned value references (the FMU's public contract).
pub mod vr {
    pub const TIME: u32 = 0;
    // String parameters
    pub const PLANET: u32 = 1;
    pub const ATMOSPHERE_FILE: u32 = 2;
    pub const UPPER_ATMOSPHERE: u32 = 3;
    pub const SHAPE: u32 = 4;
    pub const TRANSITIONAL_MODEL: u32 = 5;
    // Flat plate
    pub const SIDE_LENGTH: u32 = 10;
    pub const THICKNESS: u32 = 11;
    pub const MATERIAL_DENSITY: u32 = 12;
    pub const ANGLE_OF_ATTACK: u32 = 13;
    pub const ETA_N: u32 = 14;
    pub const ETA_T: u32 = 15;
    pub const CD_CONTINUUM: u32 = 16;
    pub const SHIELD_THICKNESS: u32 = 17;
    pub const SHIELD_DENSITY: u32 = 18;
    // Fixed coefficients
    pub const MASS: u32 = 20;
    pub const REFERENCE_AREA: u32 = 21;
    pub const CD: u32 = 22;
    pub const CL: u32 = 23;
    // Entry state and mission
    pub const H0: u32 = 30;
    pub const V0: u32 = 31;
    pub const GAMMA0: u32 = 32;
    pub const BAND_LOW: u32 = 33;
    pub const BAND_HIGH: u32 = 34;
    pub const RTOL: u32 = 35;
    // Input
    pub const DENSITY_SCALE: u32 = 40;
    // Planet constants (planet = "custom"; overrides for the built-in planets)
    pub const PLANET_RADIUS: u32 = 50;
    pub const SURFACE_GRAVITY: u32 = 51;
    // Outputs
    pub const ALTITUDE: u32 = 100;
    pub const VELOCITY: u32 = 101;
    pub const FLIGHT_PATH_ANGLE: u32 = 102;
    pub const DOWNRANGE: u32 = 103;
    pub const MACH: u32 = 104;
    pub const KNUDSEN: u32 = 105;
    pub const REGIME: u32 = 106;
    pub const DRAG_COEFFICIENT: u32 = 107;
    pub const LIFT_COEFFICIENT: u32 = 108;
    pub const BALLISTIC_COEFFICIENT: u32 = 109;
    pub const ACCELERATION_LOAD: u32 = 110;
    pub const DYNAMIC_PRESSURE: u32 = 111;
    pub const DENSITY: u32 = 112;
    pub const TEMPERATURE: u32 = 113;
    pub const PRESSURE: u32 = 114;
    pub const TIME_IN_BAND: u32 = 115;
    pub const IN_BAND: u32 = 116;
    pub const IMPACT: u32 = 117;
    pub const PEAK_ACCELERATION_LOAD: u32 = 120;
    pub const PEAK_ACCELERATION_ALTITUDE: u32 = 121;
    pub const PEAK_ACCELERATION_TIME: u32 = 122;
    pub const TIME_TO_GROUND: u32 = 123;
    pub const MACH1_ALTITUDE: u32 = 124;
    pub const KN10_ALTITUDE: u32 = 125;
    pub const KN01_ALTITUDE: u32 = 126;
    // Calculated parameters
    pub const VEHICLE_MASS: u32 = 200;
    pub const VEHICLE_REFERENCE_AREA: u32 = 201;
}

const fn unit(name: &'static str, base: BaseUnit) -> UnitDef {
    UnitDef::new(name, base)
}

static UNITS: &[UnitDef] = &[
    unit("1", BaseUnit::ONE),
    unit(
        "s",
        BaseUnit {
            s: 1,
            ..BaseUnit::ONE
        },
    ),
    unit(
        "m",
        BaseUnit {
            m: 1,
            ..BaseUnit::ONE
        },
    )
    .display(&[aem_fmu::KM, aem_fmu::MM, aem_fmu::UM]),
    unit(
        "m/s",
        BaseUnit {
            m: 1,
            s: -1,
            ..BaseUnit::ONE
        },
    ),
    unit(
        "rad",
        BaseUnit {
            rad: 1,
            ..BaseUnit::ONE
        },
    )
    .display(&[aem_fmu::DEG]),
    unit(
        "kg",
        BaseUnit {
            kg: 1,
            ..BaseUnit::ONE
        },
    ),
    unit(
        "kg/m3",
        BaseUnit {
            kg: 1,
            m: -3,
            ..BaseUnit::ONE
        },
    ),
    unit(
        "kg/m2",
        BaseUnit {
            kg: 1,
            m: -2,
            ..BaseUnit::ONE
        },
    ),
    unit(
        "m2",
        BaseUnit {
            m: 2,
            ..BaseUnit::ONE
        },
    ),
    unit(
        "Pa",
        BaseUnit {
            kg: 1,
            m: -1,
            s: -2,
            ..BaseUnit::ONE
        },
    ),
    unit(
        "K",
        BaseUnit {
            k: 1,
            ..BaseUnit::ONE
        },
    )
    .display(&[aem_fmu::DEG_C]),
    unit(
        "m/s2",
        BaseUnit {
            m: 1,
            s: -2,
            ..BaseUnit::ONE
        },
    ),
];

/// π·1.4² m²: the ARD's 2.8 m diameter.
const ARD_AREA_M2: f64 = std::f64::consts::PI * 1.4 * 1.4;

/// Value of an output that does not exist yet (crossing not reached, no impact).
pub const NOT_YET: f64 = -1.0;

const fn par_real(name: &'static str, vr: u32, start: f64, unit: &'static str) -> Variable {
    Variable::fixed_real(name, vr, unit, start)
}

const fn out_discrete(name: &'static str, vr: u32, unit: &'static str) -> Variable {
    Variable::real(name, vr).output().discrete().unit(unit)
}

/// `InitialUnknowns` dependencies: the parameters and inputs each initial value is computed
/// from (checked by perturbing every known in `tests/interop.rs`). After initialization no
/// output depends directly on the input: a new `density_scale` acts from the next step.
mod deps {
    use super::vr::*;
    use aem_fmu::join;
    /// The atmosphere table at the initial altitude.
    const ATM_A: [u32; 4] = [PLANET, ATMOSPHERE_FILE, UPPER_ATMOSPHERE, H0];
    const STATE_ATM_A: [u32; 5] = join(ATM_A, [V0]);
    const SCALED_ATM_A: [u32; 5] = join(ATM_A, [DENSITY_SCALE]);
    const Q_A: [u32; 6] = join(STATE_ATM_A, [DENSITY_SCALE]);
    /// The vehicle's length (the Knudsen number's) and area.
    const GEOMETRY: [u32; 3] = [SHAPE, SIDE_LENGTH, REFERENCE_AREA];
    const KN_A: [u32; 8] = join(SCALED_ATM_A, GEOMETRY);
    const AERO_A: [u32; 16] = join(
        join::<6, 3, 9>(Q_A, GEOMETRY),
        [
            TRANSITIONAL_MODEL,
            ANGLE_OF_ATTACK,
            ETA_N,
            ETA_T,
            CD_CONTINUUM,
            CD,
            CL,
        ],
    );
    /// What sets the mass besides the shape and side length.
    const MASS_PARTS: [u32; 5] = [
        THICKNESS,
        MATERIAL_DENSITY,
        SHIELD_THICKNESS,
        SHIELD_DENSITY,
        MASS,
    ];
    const MASS_A: [u32; 7] = join([SHAPE, SIDE_LENGTH], MASS_PARTS);
    const LOAD_A: [u32; 22] = join(join::<16, 5, 21>(AERO_A, MASS_PARTS), [SURFACE_GRAVITY]);

    pub const ATM: &[u32] = &ATM_A;
    pub const STATE_ATM: &[u32] = &STATE_ATM_A;
    pub const SCALED_ATM: &[u32] = &SCALED_ATM_A;
    pub const Q: &[u32] = &Q_A;
    /// Knudsen number and regime: the mean free path and the vehicle's length.
    pub const KN: &[u32] = &KN_A;
    /// Aerodynamic coefficients (the regime, Storch's formula at v0, the bridge).
    pub const AERO: &[u32] = &AERO_A;
    /// Mass of the vehicle.
    pub const MASS_DEPS: &[u32] = &MASS_A;
    pub const AREA: &[u32] = &GEOMETRY;
    /// The acceleration load (and its running peak), with g0 through the planet, and the
    /// ballistic coefficient m / (C_D A) (all of these but g0).
    pub const LOAD: &[u32] = &LOAD_A;
    pub const BAND: &[u32] = &[H0, BAND_LOW, BAND_HIGH];
    pub const NONE: &[u32] = &[];
}

/// An output whose initial value depends on `initial` and which no input changes before the
/// next step.
const fn out(v: Variable, initial: &'static [u32]) -> Variable {
    v.initial_deps(initial).output_deps(&[])
}

static VARIABLES: &[Variable] = &[
    Variable::real("time", vr::TIME)
        .independent()
        .unit("s")
        .describe("Simulation time"),
    // ----- parameters -----
    Variable::fixed_string("planet", vr::PLANET, "venus")
        .describe("Planet: \"venus\" (R0 = 6051.8 km, g0 = 8.87 m/s2), \"earth\" (R0 = 6371 km, g0 = 9.80665 m/s2) or \"custom\" (planet_radius, surface_gravity and atmosphere_file required)"),
    Variable::fixed_string("atmosphere_file", vr::ATMOSPHERE_FILE, "")
        .describe("Atmosphere table CSV (empty: the planet's built-in table; a relative path is relative to the process working directory)"),
    Variable::fixed_string("upper_atmosphere", vr::UPPER_ATMOSPHERE, "day")
        .describe("Venus built-in table only: \"day\" or \"night\" side upper atmosphere (Keating 1985)"),
    Variable::fixed_string("shape", vr::SHAPE, "flat_plate")
        .describe("Vehicle: \"flat_plate\" (side_length, thickness, material_density, angle_of_attack, eta_n, eta_t, cd_continuum) or \"fixed_coefficients\" (mass, reference_area, cd, cl)"),
    Variable::fixed_string("transitional_model", vr::TRANSITIONAL_MODEL, "linear_altitude")
        .describe("Transitional C_D rule: \"linear_altitude\" (the paper's) or \"sine_squared_bridge\" (Wilmoth et al. 1997)"),
    par_real("side_length", vr::SIDE_LENGTH, 0.01, "m")
        .min(0.0)
        .declared_type("Length")
        .describe("Flat plate side length, also the Knudsen length (> 0)"),
    par_real("thickness", vr::THICKNESS, 25e-6, "m")
        .min(0.0)
        .declared_type("Thickness")
        .describe("Flat plate thickness (> 0)"),
    par_real("material_density", vr::MATERIAL_DENSITY, 2330.0, "kg/m3")
        .min(0.0)
        .describe("Flat plate material density (> 0; silicon 2330)"),
    par_real(
        "angle_of_attack",
        vr::ANGLE_OF_ATTACK,
        std::f64::consts::FRAC_PI_2,
        "rad",
    )
    .range(0.0, std::f64::consts::FRAC_PI_2)
    .declared_type("Angle")
    .describe("Flat plate angle of attack, in (0, pi/2]; pi/2 = face on"),
    par_real("eta_n", vr::ETA_N, 1.0, "1")
        .range(0.0, 1.0)
        .describe("Normal momentum accommodation coefficient, in [0, 1]"),
    par_real("eta_t", vr::ETA_T, 1.0, "1")
        .range(0.0, 1.0)
        .describe("Tangential momentum accommodation coefficient, in [0, 1]"),
    par_real("cd_continuum", vr::CD_CONTINUUM, 1.28, "1")
        .min(0.0)
        .describe("Flat plate continuum drag coefficient (> 0)"),
    par_real("shield_thickness", vr::SHIELD_THICKNESS, 0.0, "m")
        .min(0.0)
        .declared_type("Thickness")
        .describe("Flat plate: thickness of a heat shield (aerogel) on the face (>= 0; 0 = bare chip); adds shield_density * shield_thickness per area to the mass (set it with ChipSatThermal's aerogel_thickness)"),
    par_real("shield_density", vr::SHIELD_DENSITY, 100.0, "kg/m3")
        .min(0.0)
        .describe("Flat plate: density of the heat shield (>= 0; silica aerogel 100, as ChipSatThermal's aerogel_density)"),
    par_real("mass", vr::MASS, 2800.0, "kg")
        .min(0.0)
        .describe("fixed_coefficients only: vehicle mass (> 0)"),
    par_real("reference_area", vr::REFERENCE_AREA, ARD_AREA_M2, "m2")
        .min(0.0)
        .describe("fixed_coefficients only: reference area (> 0; Kn length = diameter of a disc of this area)"),
    par_real("cd", vr::CD, 1.0, "1")
        .min(0.0)
        .describe("fixed_coefficients only: drag coefficient (> 0)"),
    par_real("cl", vr::CL, 0.0, "1").describe("fixed_coefficients only: lift coefficient"),
    par_real("h0", vr::H0, 150e3, "m")
        .min(0.0)
        .declared_type("Altitude")
        .describe("Initial altitude (> 0)"),
    par_real("v0", vr::V0, 7237.0, "m/s")
        .min(0.0)
        .describe("Initial speed (> 0)"),
    par_real("gamma0", vr::GAMMA0, 0.0, "rad")
        .range(-std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_2)
        .declared_type("Angle")
        .describe("Initial flight-path angle, positive below the horizontal, in [-pi/2, pi/2]"),
    par_real("band_low", vr::BAND_LOW, 47e3, "m")
        .min(0.0)
        .declared_type("Altitude")
        .describe("Lower edge of the science altitude band (>= 0)"),
    par_real("band_high", vr::BAND_HIGH, 51e3, "m")
        .min(0.0)
        .declared_type("Altitude")
        .describe("Upper edge of the science altitude band (> band_low)"),
    par_real("rtol", vr::RTOL, 1e-8, "1")
        .range(1e-14, 1e-2)
        .describe("Integrator relative tolerance, in [1e-14, 1e-2]; a tolerance passed by the master in fmi2SetupExperiment takes precedence"),
    par_real("planet_radius", vr::PLANET_RADIUS, 0.0, "m")
        .min(0.0)
        .describe("Reference radius R0 of the planet (altitude 0 of the atmosphere table); required (> 0) for planet = \"custom\" (Mars: 3389.5e3); 0 = the built-in planet's, > 0 overrides it"),
    par_real("surface_gravity", vr::SURFACE_GRAVITY, 0.0, "m/s2")
        .min(0.0)
        .describe("Gravity g0 at R0 (g = g0 R0^2 / (R0 + h)^2; also the unit of acceleration_load); required (> 0) for planet = \"custom\" (Mars: 3.71); 0 = the built-in planet's, > 0 overrides it"),
    // ----- input -----
    Variable::real("density_scale", vr::DENSITY_SCALE)
        .input()
        .continuous()
        .start_real(1.0)
        .unit("1")
        .min(0.0)
        .describe("Factor on the tabulated density (> 0; also scales pressure, divides the mean free path); a change applies from the current communication point"),
    // ----- outputs -----
    out(Variable::real_output("altitude", vr::ALTITUDE, "m"), &[vr::H0])
        .declared_type("Altitude")
        .describe("Altitude above the reference radius"),
    out(Variable::real_output("velocity", vr::VELOCITY, "m/s"), &[vr::V0]).describe("Speed"),
    out(Variable::real_output("flight_path_angle", vr::FLIGHT_PATH_ANGLE, "rad"), &[vr::GAMMA0])
        .declared_type("Angle")
        .describe("Flight-path angle, positive below the horizontal"),
    out(Variable::real_output("downrange", vr::DOWNRANGE, "m"), deps::NONE)
        .declared_type("Altitude")
        .describe("Ground track at the reference radius"),
    out(Variable::real_output("mach", vr::MACH, "1"), deps::STATE_ATM).describe("Mach number"),
    out(Variable::real_output("knudsen", vr::KNUDSEN, "1"), deps::KN)
        .describe("Knudsen number (mean free path / characteristic length)"),
    out(Variable::integer("regime", vr::REGIME).output().discrete(), deps::KN)
        .describe("Flow regime: 0 free molecular, 1 transitional, 2 continuum"),
    out(Variable::real_output("drag_coefficient", vr::DRAG_COEFFICIENT, "1"), deps::AERO).describe("C_D"),
    out(Variable::real_output("lift_coefficient", vr::LIFT_COEFFICIENT, "1"), deps::AERO).describe("C_L"),
    out(Variable::real_output("ballistic_coefficient", vr::BALLISTIC_COEFFICIENT, "kg/m2"), deps::LOAD)
        .describe("m / (C_D A)"),
    out(Variable::real_output("acceleration_load", vr::ACCELERATION_LOAD, "1"), deps::LOAD)
        .describe("Aerodynamic acceleration |D + L| / m in units of the planet's g0"),
    out(Variable::real_output("dynamic_pressure", vr::DYNAMIC_PRESSURE, "Pa"), deps::Q).describe("rho v^2 / 2"),
    out(Variable::real_output("density", vr::DENSITY, "kg/m3"), deps::SCALED_ATM)
        .describe("Atmospheric density (scaled)"),
    out(Variable::real_output("temperature", vr::TEMPERATURE, "K"), deps::ATM)
        .declared_type("Temperature")
        .describe("Atmospheric temperature"),
    out(Variable::real_output("pressure", vr::PRESSURE, "Pa"), deps::SCALED_ATM)
        .describe("Atmospheric pressure (scaled)"),
    out(Variable::real_output("time_in_band", vr::TIME_IN_BAND, "s"), deps::NONE)
        .describe("Time spent in [band_low, band_high] so far (the paper's useful time)"),
    out(Variable::boolean("in_band", vr::IN_BAND).output().discrete(), deps::BAND)
        .describe("Inside the science altitude band"),
    out(Variable::boolean("impact", vr::IMPACT).output().discrete(), deps::NONE)
        .describe("The vehicle reached the ground"),
    out(Variable::real_output("peak_acceleration_load", vr::PEAK_ACCELERATION_LOAD, "1"), deps::LOAD)
        .describe("Peak acceleration load so far (g0 units)"),
    out(Variable::real_output("peak_acceleration_altitude", vr::PEAK_ACCELERATION_ALTITUDE, "m"), deps::LOAD)
        .declared_type("Altitude")
        .describe("Altitude of the peak acceleration load so far"),
    out(Variable::real_output("peak_acceleration_time", vr::PEAK_ACCELERATION_TIME, "s"), deps::LOAD)
        .describe("Time of the peak acceleration load so far"),
    out(out_discrete("time_to_ground", vr::TIME_TO_GROUND, "s"), deps::NONE)
        .describe("Time from the start to ground impact; -1 until impact"),
    out(out_discrete("mach1_altitude", vr::MACH1_ALTITUDE, "m"), deps::NONE)
        .declared_type("Altitude")
        .describe("Altitude of the first decreasing Mach 1 crossing; -1 until it happens"),
    out(out_discrete("kn10_altitude", vr::KN10_ALTITUDE, "m"), deps::NONE)
        .declared_type("Altitude")
        .describe("Altitude of the first downward Kn = 10 crossing; -1 until it happens"),
    out(out_discrete("kn01_altitude", vr::KN01_ALTITUDE, "m"), deps::NONE)
        .declared_type("Altitude")
        .describe("Altitude of the first downward Kn = 0.1 crossing; -1 until it happens"),
    // ----- calculated parameters -----
    Variable::real("vehicle_mass", vr::VEHICLE_MASS)
        .calculated_parameter()
        .fixed()
        .unit("kg")
        .initial_deps(deps::MASS_DEPS)
        .describe("Mass of the vehicle (flat plate: (material_density * thickness + shield_density * shield_thickness) * side_length^2)"),
    Variable::real("vehicle_reference_area", vr::VEHICLE_REFERENCE_AREA)
        .calculated_parameter()
        .fixed()
        .unit("m2")
        .initial_deps(deps::AREA)
        .describe("Reference area of the vehicle (flat plate: side_length^2)"),
];

pub static INFO: ModelInfo = ModelInfo {
    model_name: "ChipSatEntry",
    model_identifier: "ChipSatEntry",
    description: "ChipSat atmospheric entry: planar point mass, rarefied-flow flat-plate aerodynamics, tabulated atmospheres (Vivenzio, Fries and Welch, IAC 2019), integrated by CVODE",
    author: "AEM",
    version: env!("CARGO_PKG_VERSION"),
    copyright: aem_fmu::COPYRIGHT,
        license: aem_fmu::LICENSE,
        units: UNITS,
        types: &[aem_fmu::types::ANGLE, aem_fmu::types::ALTITUDE, aem_fmu::types::LENGTH, aem_fmu::types::THICKNESS, aem_fmu::types::TEMPERATURE],
        capabilities: aem_fmu::Capabilities { can_interpolate_inputs: false, max_output_derivative_order: 1 },
    variables: VARIABLES,
    // The entry pulse (the peak heat flux at t = 396 s, the 10.81 g peak at 410 s, Kn = 10,
    // Mach 1, Kn = 0.1) on a 1 s grid, so that a tool's default run (FMPy samples at most 1000
    // points) shows it; the whole 69 h descent needs stop_time = 300000 s.
    default_experiment: Some(DefaultExperiment {
        start_time: Some(0.0),
        stop_time: Some(1000.0),
        tolerance: Some(1e-8),
        step_size: Some(1.0),
    }),
};

/// Everything the configuration is built from: the parameters in the store,
/// the start time and the effective tolerance. Equal keys give equal configs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct ConfigKey {
    strings: Vec<String>,
    reals: Vec<f64>,
    t0: f64,
    rtol: f64,
}

const KEY_STRINGS: [u32; 5] = [
    vr::PLANET,
    vr::ATMOSPHERE_FILE,
    vr::UPPER_ATMOSPHERE,
    vr::SHAPE,
    vr::TRANSITIONAL_MODEL,
];
const KEY_REALS: [u32; 20] = [
    vr::SIDE_LENGTH,
    vr::THICKNESS,
    vr::SHIELD_THICKNESS,
    vr::SHIELD_DENSITY,
    vr::MATERIAL_DENSITY,
    vr::ANGLE_OF_ATTACK,
    vr::ETA_N,
    vr::ETA_T,
    vr::CD_CONTINUUM,
    vr::MASS,
    vr::REFERENCE_AREA,
    vr::CD,
    vr::CL,
    vr::H0,
    vr::V0,
    vr::GAMMA0,
    vr::BAND_LOW,
    vr::BAND_HIGH,
    vr::PLANET_RADIUS,
    vr::SURFACE_GRAVITY,
];

impl ConfigKey {
    fn from_store(s: &Values, t0: f64, rtol: f64) -> ConfigKey {
        ConfigKey {
            strings: KEY_STRINGS
                .iter()
                .map(|&v| s.string(v).to_owned())
                .collect(),
            // Not density_scale: an input, its current value lives in the snapshot.
            reals: KEY_REALS.iter().map(|&v| s.real(v)).collect(),
            t0,
            rtol,
        }
    }
}

fn bad(name: &str, value: &str, allowed: &str) -> ModelError {
    ModelError::error(format!(
        "parameter '{name}' = \"{value}\" is not one of {allowed}"
    ))
}

fn keyword(s: &Values, vr: u32) -> String {
    s.string(vr).trim().to_ascii_lowercase()
}

/// The integrator tolerance in force: the master's (clamped to the range the
/// model accepts) if it gave one, else the `rtol` parameter.
fn effective_rtol(setup: &Setup, s: &Values, log: Option<&mut Logger>) -> f64 {
    match setup.tolerance {
        Some(tol) => {
            let r = tol.clamp(1e-14, 1e-2);
            if r != tol {
                if let Some(log) = log {
                    log.warning(&format!(
                        "tolerance {tol} from fmi2SetupExperiment is outside [1e-14, 1e-2]; using rtol = {r}"
                    ));
                }
            }
            r
        }
        None => s.real(vr::RTOL),
    }
}

/// The planet: "venus" or "earth" with their constants (a `planet_radius` or
/// `surface_gravity` > 0 overrides the built-in value), or "custom", which needs
/// both constants > 0 and an `atmosphere_file`. The error names every missing one.
fn planet_from_values(s: &Values) -> Result<Planet, ModelError> {
    // Both are >= 0 (their `min`) and finite (fmi2SetReal refuses the rest); 0 = unset.
    let (radius, g0) = (s.real(vr::PLANET_RADIUS), s.real(vr::SURFACE_GRAVITY));
    let name = keyword(s, vr::PLANET);
    if name == "custom" {
        let missing: Vec<&str> = [
            ("'planet_radius'", radius > 0.0),
            ("'surface_gravity'", g0 > 0.0),
            (
                "'atmosphere_file'",
                !s.string(vr::ATMOSPHERE_FILE).is_empty(),
            ),
        ]
        .into_iter()
        .filter_map(|(n, set)| (!set).then_some(n))
        .collect();
        if !missing.is_empty() {
            return Err(ModelError::error(format!(
                "parameter 'planet' = \"custom\" needs planet_radius > 0 (m), surface_gravity > 0 (m/s2) and an atmosphere_file; not set: {}",
                missing.join(", ")
            )));
        }
        return Ok(Planet::custom("custom", radius, g0));
    }
    let mut planet = Planet::by_name(&name).ok_or_else(|| {
        bad(
            "planet",
            s.string(vr::PLANET),
            "\"venus\", \"earth\", \"custom\"",
        )
    })?;
    if radius > 0.0 {
        planet.radius_m = radius;
    }
    if g0 > 0.0 {
        planet.g0_m_s2 = g0;
    }
    Ok(planet)
}

/// Builds the model configuration from the parameters in `s`. Errors name the
/// offending variable. Does not validate the physical ranges
/// ([`EntryConfig::validate`] does, with the FMU's variable names).
pub fn config_from_values(s: &Values, t0: f64, rtol: f64) -> Result<EntryConfig, ModelError> {
    let planet = planet_from_values(s)?;
    let upper = keyword(s, vr::UPPER_ATMOSPHERE);
    if upper != "day" && upper != "night" {
        return Err(bad(
            "upper_atmosphere",
            s.string(vr::UPPER_ATMOSPHERE),
            "\"day\", \"night\"",
        ));
    }
    let file = s.string(vr::ATMOSPHERE_FILE);
    let atmosphere = if !file.is_empty() {
        if upper == "night" {
            return Err(ModelError::error(
                "parameter 'upper_atmosphere' = \"night\" applies only to the built-in Venus table, not to atmosphere_file",
            ));
        }
        let a = Atmosphere::from_csv_file(Path::new(file)).map_err(|e| {
            ModelError::error(format!("parameter 'atmosphere_file' = \"{file}\": {e}"))
        })?;
        std::sync::Arc::new(a)
    } else if planet.name == "venus" {
        if upper == "night" {
            BuiltinAtmosphere::VenusViraNight.load()
        } else {
            BuiltinAtmosphere::VenusViraDay.load()
        }
    } else {
        if upper == "night" {
            return Err(ModelError::error(format!(
                "parameter 'upper_atmosphere' = \"night\" applies only to the built-in Venus table, not to planet \"{}\"",
                planet.name
            )));
        }
        planet.default_atmosphere().ok_or_else(|| {
            ModelError::error(format!(
                "planet '{}' has no built-in atmosphere; set atmosphere_file",
                planet.name
            ))
        })?
    };
    let vehicle = match keyword(s, vr::SHAPE).as_str() {
        "flat_plate" => Vehicle::FlatPlate {
            side_length_m: s.real(vr::SIDE_LENGTH),
            thickness_m: s.real(vr::THICKNESS),
            material_density_kg_m3: s.real(vr::MATERIAL_DENSITY),
            angle_of_attack_rad: s.real(vr::ANGLE_OF_ATTACK),
            eta_n: s.real(vr::ETA_N),
            eta_t: s.real(vr::ETA_T),
            // Both are >= 0 (their `min`, enforced by fmi2SetReal).
            shield_areal_mass_kg_m2: s.real(vr::SHIELD_DENSITY) * s.real(vr::SHIELD_THICKNESS),
        },
        "fixed_coefficients" => Vehicle::FixedCoefficients {
            mass_kg: s.real(vr::MASS),
            reference_area_m2: s.real(vr::REFERENCE_AREA),
            cd: s.real(vr::CD),
            cl: s.real(vr::CL),
        },
        _ => {
            return Err(bad(
                "shape",
                s.string(vr::SHAPE),
                "\"flat_plate\", \"fixed_coefficients\"",
            ))
        }
    };
    let transitional = match keyword(s, vr::TRANSITIONAL_MODEL).as_str() {
        "linear_altitude" => TransitionalModel::LinearAltitude,
        "sine_squared_bridge" => TransitionalModel::SineSquaredBridge,
        _ => {
            return Err(bad(
                "transitional_model",
                s.string(vr::TRANSITIONAL_MODEL),
                "\"linear_altitude\", \"sine_squared_bridge\"",
            ))
        }
    };
    Ok(EntryConfig {
        planet,
        atmosphere,
        vehicle,
        cd_continuum: s.real(vr::CD_CONTINUUM),
        transitional,
        h0_m: s.real(vr::H0),
        v0_m_s: s.real(vr::V0),
        gamma0_rad: s.real(vr::GAMMA0),
        t0_s: t0,
        band_low_m: s.real(vr::BAND_LOW),
        band_high_m: s.real(vr::BAND_HIGH),
        density_scale: s.real(vr::DENSITY_SCALE),
        rtol,
        ..EntryConfig::chipsat_venus()
    })
}

fn model_err(e: aem_model::ModelError) -> ModelError {
    ModelError::error(e.to_string())
}

fn or_not_yet(x: Option<f64>) -> f64 {
    x.unwrap_or(NOT_YET)
}

/// Outputs that change only now and then (metrics, flags): written to the
/// store only when they change, to keep a communication step cheap.
const SLOW: [u32; 10] = [
    vr::PEAK_ACCELERATION_LOAD,
    vr::PEAK_ACCELERATION_ALTITUDE,
    vr::PEAK_ACCELERATION_TIME,
    vr::TIME_TO_GROUND,
    vr::MACH1_ALTITUDE,
    vr::KN10_ALTITUDE,
    vr::KN01_ALTITUDE,
    vr::REGIME,
    vr::IN_BAND,
    vr::IMPACT,
];

/// The values of [`SLOW`] last written to the store (`None`: unknown, write all).
type Written = Option<[f64; SLOW.len()]>;

fn write_outputs(sim: &EntrySim, s: &mut Values, written: &mut Written) {
    let o = sim.outputs();
    let m = sim.metrics();
    s.set_real(vr::ALTITUDE, o.altitude_m);
    s.set_real(vr::VELOCITY, o.velocity_m_s);
    s.set_real(vr::FLIGHT_PATH_ANGLE, o.flight_path_angle_rad);
    s.set_real(vr::DOWNRANGE, o.downrange_m);
    s.set_real(vr::MACH, o.mach);
    s.set_real(vr::KNUDSEN, o.knudsen);
    s.set_real(vr::DRAG_COEFFICIENT, o.drag_coefficient);
    s.set_real(vr::LIFT_COEFFICIENT, o.lift_coefficient);
    s.set_real(vr::BALLISTIC_COEFFICIENT, o.ballistic_coefficient_kg_m2);
    s.set_real(vr::ACCELERATION_LOAD, o.acceleration_load);
    s.set_real(vr::DYNAMIC_PRESSURE, o.dynamic_pressure_Pa);
    s.set_real(vr::DENSITY, o.density_kg_m3);
    s.set_real(vr::TEMPERATURE, o.temperature_K);
    s.set_real(vr::PRESSURE, o.pressure_Pa);
    s.set_real(vr::TIME_IN_BAND, o.time_in_band_s);
    let slow = [
        m.peak_acceleration_load,
        m.peak_acceleration_altitude_m,
        m.peak_acceleration_time_s,
        m.time_to_ground_s.unwrap_or(NOT_YET),
        or_not_yet(m.mach1_altitude_m),
        or_not_yet(m.kn10_altitude_m),
        or_not_yet(m.kn01_altitude_m),
        o.regime as i32 as f64,
        o.in_band as i32 as f64,
        o.impact as i32 as f64,
    ];
    let old = written.unwrap_or([f64::NAN; SLOW.len()]);
    for (i, (&v, &x)) in SLOW.iter().zip(&slow).enumerate() {
        if x.to_bits() == old[i].to_bits() {
            continue;
        }
        match v {
            vr::REGIME => s.set_integer(v, x as i32),
            vr::IN_BAND | vr::IMPACT => s.set_boolean(v, x != 0.0),
            _ => s.set_real(v, x),
        }
    }
    *written = Some(slow);
}

/// What `fmi2GetFMUstate` stores besides the value store (format version 1).
#[derive(Debug, Serialize, Deserialize)]
struct SavedState {
    format: u32,
    key: Option<ConfigKey>,
    snapshot: Option<EntrySnapshot>,
}

const STATE_FORMAT: u32 = 1;

/// The running simulation and what it was built from.
struct Running {
    key: ConfigKey,
    sim: EntrySim,
    written: Written,
}

/// The `ChipSatEntry` model. `None` before `fmi2ExitInitializationMode`.
/// (`RefCell`: taking a snapshot restarts the integrator, and the layer's
/// `save_state` takes `&self`.)
#[derive(Default)]
pub struct Entry {
    run: RefCell<Option<Running>>,
}

impl Entry {
    fn build(s: &Values, key: ConfigKey) -> Result<(Running, Vehicle), ModelError> {
        let cfg = config_from_values(s, key.t0, key.rtol)?;
        let sim = EntrySim::new(&cfg).map_err(model_err)?;
        Ok((
            Running {
                key,
                sim,
                written: None,
            },
            cfg.vehicle,
        ))
    }
}

impl Model for Entry {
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
        let rtol = effective_rtol(setup, s, Some(log));
        let key = ConfigKey::from_store(s, setup.start_time, rtol);
        let (mut run, vehicle) = Entry::build(s, key)?;
        let mass = vehicle.mass_kg();
        s.set_real(vr::VEHICLE_MASS, mass);
        s.set_real(vr::VEHICLE_REFERENCE_AREA, vehicle.reference_area_m2());
        write_outputs(&run.sim, s, &mut run.written);
        log.event(&format!(
            "ChipSatEntry: {} entry of a {} ({mass:e} kg) from h0 = {} m at v0 = {} m/s, t0 = {} s, rtol = {rtol:e}",
            s.string(vr::PLANET),
            s.string(vr::SHAPE),
            s.real(vr::H0),
            s.real(vr::V0),
            setup.start_time,
        ));
        // The constants in force, so that a table of another planet is not silently flown
        // on Venus's (built succeeded: the planet parameters are valid).
        if let Ok(p) = planet_from_values(s) {
            log.event(&format!(
                "ChipSatEntry: planet {}: R0 = {} m, g0 = {} m/s2, atmosphere {}",
                p.name,
                p.radius_m,
                p.g0_m_s2,
                match s.string(vr::ATMOSPHERE_FILE) {
                    "" => "built in",
                    file => file,
                }
            ));
        }
        *self.run.get_mut() = Some(run);
        Ok(())
    }

    fn do_step(
        &mut self,
        t: f64,
        h: f64,
        s: &mut Values,
        log: &mut Logger,
    ) -> Result<StepOutcome, ModelError> {
        let Some(run) = self.run.get_mut().as_mut() else {
            return Err(ModelError::error("the model is not initialized"));
        };
        let sim = &mut run.sim;
        let scale = s.real(vr::DENSITY_SCALE);
        if scale != sim.density_scale() {
            sim.set_density_scale(scale).map_err(model_err)?;
            log.event(&format!("density_scale = {scale} from t = {t} s"));
        }
        let target = (t + h).max(sim.time_s());
        let outcome = sim.advance_to(target).map_err(model_err)?;
        write_outputs(sim, s, &mut run.written);
        match outcome {
            Advance::Reached => Ok(StepOutcome::Complete),
            Advance::Impact(t_impact) => {
                log.event(&format!(
                    "ground impact at t = {t_impact} s (v = {} m/s)",
                    s.real(vr::VELOCITY)
                ));
                Ok(StepOutcome::Terminated {
                    last_successful_time: t_impact,
                })
            }
        }
    }

    fn on_set(&mut self, vrs: &[u32], s: &mut Values, _log: &mut Logger) -> Result<(), ModelError> {
        if vrs.contains(&vr::DENSITY_SCALE) {
            let x = s.real(vr::DENSITY_SCALE);
            if !(x.is_finite() && x > 0.0) {
                return Err(ModelError::error(format!(
                    "input 'density_scale' must be > 0, got {x}"
                )));
            }
        }
        Ok(())
    }

    /// First derivatives of the outputs at the current communication point: the state's
    /// rates from CVODE's interpolant (CVodeGetDky), the derived outputs' along the
    /// trajectory (see [`EntrySim::output_rates`]). The running peaks change only at the
    /// integrator's own steps (where the load is sampled), so their rate is 0, as is that of
    /// the discrete outputs.
    fn output_derivatives(
        &mut self,
        vrs: &[u32],
        _orders: &[i32],
        _s: &Values,
        out: &mut [f64],
    ) -> Result<(), ModelError> {
        let Some(run) = self.run.get_mut().as_mut() else {
            return Err(ModelError::error("the model is not initialized"));
        };
        let r = run.sim.output_rates();
        for (o, v) in out.iter_mut().zip(vrs) {
            *o = match *v {
                vr::ALTITUDE => r.altitude_m,
                vr::VELOCITY => r.velocity_m_s,
                vr::FLIGHT_PATH_ANGLE => r.flight_path_angle_rad,
                vr::DOWNRANGE => r.downrange_m,
                vr::MACH => r.mach,
                vr::KNUDSEN => r.knudsen,
                vr::DRAG_COEFFICIENT => r.drag_coefficient,
                vr::LIFT_COEFFICIENT => r.lift_coefficient,
                vr::BALLISTIC_COEFFICIENT => r.ballistic_coefficient_kg_m2,
                vr::ACCELERATION_LOAD => r.acceleration_load,
                vr::DYNAMIC_PRESSURE => r.dynamic_pressure_Pa,
                vr::DENSITY => r.density_kg_m3,
                vr::TEMPERATURE => r.temperature_K,
                vr::PRESSURE => r.pressure_Pa,
                vr::TIME_IN_BAND => r.time_in_band_s,
                _ => 0.0,
            };
        }
        Ok(())
    }

    fn save_state(&self) -> Vec<u8> {
        let mut run = self.run.borrow_mut();
        let saved = match run.as_mut() {
            None => SavedState {
                format: STATE_FORMAT,
                key: None,
                snapshot: None,
            },
            Some(r) => SavedState {
                format: STATE_FORMAT,
                key: Some(r.key.clone()),
                // A failure here is a model bug; the layer turns the panic into fmi2Error.
                snapshot: Some(
                    r.sim
                        .snapshot()
                        .unwrap_or_else(|e| panic!("cannot take a model snapshot: {e}")),
                ),
            },
        };
        serde_json::to_vec(&saved).expect("snapshot serializes")
    }

    fn restore_state(&mut self, bytes: &[u8], s: &Values) -> Result<(), ModelError> {
        let saved: SavedState = serde_json::from_slice(bytes)
            .map_err(|e| ModelError::error(format!("ChipSatEntry state is corrupt: {e}")))?;
        if saved.format != STATE_FORMAT {
            return Err(ModelError::error(format!(
                "ChipSatEntry state format {} is not supported (expected {STATE_FORMAT})",
                saved.format
            )));
        }
        let (Some(key), Some(snap)) = (saved.key, saved.snapshot) else {
            *self.run.get_mut() = None;
            return Ok(());
        };
        let run = self.run.get_mut();
        match run {
            Some(r) if r.key == key => {
                // the layer puts the saved store back: what was written is unknown
                r.written = None;
                r.sim.restore(&snap).map_err(model_err)
            }
            _ => {
                // Another configuration (a state from another instance, or this
                // one before initialization): rebuild from the restored store.
                let (mut fresh, _) = Entry::build(s, key)?;
                fresh.sim.restore(&snap).map_err(model_err)?;
                *run = Some(fresh);
                Ok(())
            }
        }
    }
}

aem_fmu::export_fmu!(Entry);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_is_valid() {
        INFO.validate().unwrap();
    }

    #[test]
    fn checked_in_model_description_is_up_to_date() {
        aem_fmu::check_model_description_file::<Entry>(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../modelDescription.xml"
        ))
        .unwrap();
    }

    #[test]
    fn default_parameters_give_the_library_venus_case() {
        let s = Values::new(&INFO);
        let cfg = config_from_values(&s, 0.0, s.real(vr::RTOL)).unwrap();
        let lib = EntryConfig::chipsat_venus();
        assert_eq!(cfg.vehicle, lib.vehicle);
        assert_eq!(cfg.planet, lib.planet);
        assert_eq!(
            (cfg.h0_m, cfg.v0_m_s, cfg.gamma0_rad, cfg.rtol),
            (lib.h0_m, lib.v0_m_s, lib.gamma0_rad, lib.rtol)
        );
        assert_eq!(
            (cfg.band_low_m, cfg.band_high_m),
            (lib.band_low_m, lib.band_high_m)
        );
        assert_eq!(cfg.cd_continuum, lib.cd_continuum);
        assert_eq!(cfg.transitional, lib.transitional);
        assert_eq!(cfg.event_altitudes_m, lib.event_altitudes_m);
        assert_eq!(cfg.atmosphere.name(), lib.atmosphere.name());
    }

    #[test]
    fn ard_defaults_match_the_library_ard_case() {
        let s = Values::new(&INFO);
        let ard = EntryConfig::ard_earth();
        assert_eq!(
            ard.vehicle,
            Vehicle::FixedCoefficients {
                mass_kg: s.real(vr::MASS),
                reference_area_m2: s.real(vr::REFERENCE_AREA),
                cd: s.real(vr::CD),
                cl: s.real(vr::CL),
            }
        );
    }

    const MARS_CSV: &str = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../model/data/mars_exponential.csv"
    );

    fn custom(radius: f64, g0: f64, file: &str) -> Values {
        let mut s = Values::new(&INFO);
        s.set_string(vr::PLANET, "custom");
        s.set_real(vr::PLANET_RADIUS, radius);
        s.set_real(vr::SURFACE_GRAVITY, g0);
        s.set_string(vr::ATMOSPHERE_FILE, file);
        s
    }

    #[test]
    fn a_custom_planet_names_what_it_is_missing() {
        for (radius, g0, file, missing, present) in [
            (
                0.0,
                0.0,
                "",
                &["'planet_radius'", "'surface_gravity'", "'atmosphere_file'"][..],
                &[][..],
            ),
            (
                3389.5e3,
                0.0,
                MARS_CSV,
                &["'surface_gravity'"][..],
                &["'planet_radius'", "'atmosphere_file'"][..],
            ),
            (
                0.0,
                3.71,
                MARS_CSV,
                &["'planet_radius'"][..],
                &["'surface_gravity'", "'atmosphere_file'"][..],
            ),
            (
                3389.5e3,
                3.71,
                "",
                &["'atmosphere_file'"][..],
                &["'planet_radius'", "'surface_gravity'"][..],
            ),
        ] {
            let e = config_from_values(&custom(radius, g0, file), 0.0, 1e-8)
                .err()
                .unwrap();
            let m = &e.message;
            assert!(m.contains("\"custom\""), "{m}");
            for n in missing {
                assert!(m.contains(n), "{n}: {m}");
            }
            for n in present {
                assert!(!m.contains(n), "{n}: {m}");
            }
        }
        // a nonphysical table names its file, line and column
        let dir = std::env::temp_dir().join(format!("aem-entry-custom-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let bad = dir.join("mars_hpa.csv");
        // pressure in hPa instead of Pa on the second row
        std::fs::write(
            &bad,
            "altitude_km,temperature_K,pressure_Pa,density_kg_m3,mean_free_path_m\n0,210,805.7,0.020,5.2e-6\n5,210,5.135,0.0127,8.2e-6\n",
        )
        .unwrap();
        let e = config_from_values(&custom(3389.5e3, 3.71, bad.to_str().unwrap()), 0.0, 1e-8)
            .err()
            .unwrap();
        assert!(
            e.message.contains("'atmosphere_file'")
                && e.message.contains("mars_hpa.csv:3: column 'pressure_Pa'")
                && e.message.contains("molar mass"),
            "{}",
            e.message
        );
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_custom_planet_flies_its_own_constants() {
        let s = custom(3389.5e3, 3.71, MARS_CSV);
        let cfg = config_from_values(&s, 0.0, 1e-8).unwrap();
        assert_eq!(cfg.planet, Planet::custom("custom", 3389.5e3, 3.71));
        assert_eq!(cfg.atmosphere.name(), MARS_CSV);
        // The same table on the default planet (the old behaviour: Venus's R0 and g0) lands
        // sooner: terminal speed ∝ √g.
        let mut venus = s.clone();
        venus.set_string(vr::PLANET, "venus");
        venus.set_real(vr::PLANET_RADIUS, 0.0);
        venus.set_real(vr::SURFACE_GRAVITY, 0.0);
        let land = |s: &Values| {
            let mut cfg = config_from_values(s, 0.0, 1e-8).unwrap();
            cfg.v0_m_s = 3470.0;
            let mut sim = EntrySim::new(&cfg).unwrap();
            assert!(matches!(sim.advance_to(1e6).unwrap(), Advance::Impact(_)));
            (sim.metrics().time_to_ground_s.unwrap(), sim.outputs())
        };
        let (t_mars, o_mars) = land(&s);
        let (t_venus, o_venus) = land(&venus);
        assert!(t_venus < 0.7 * t_mars, "{t_venus} vs {t_mars}");
        let ratio = o_venus.velocity_m_s / o_mars.velocity_m_s;
        assert!(
            ((ratio - (8.87f64 / 3.71).sqrt()) / ratio).abs() < 2e-3,
            "{ratio}"
        );
        // acceleration_load is in units of the custom g0
        let cfg = config_from_values(&s, 0.0, 1e-8).unwrap();
        let o = EntrySim::new(&cfg).unwrap().outputs();
        let mass = cfg.vehicle.mass_kg();
        let load = o.dynamic_pressure_Pa
            * cfg.vehicle.reference_area_m2()
            * o.drag_coefficient.hypot(o.lift_coefficient)
            / (mass * 3.71);
        assert!(((o.acceleration_load - load) / load).abs() < 1e-12);
    }

    #[test]
    fn planet_constants_override_a_built_in_planet_and_enter_the_key() {
        let mut s = Values::new(&INFO);
        s.set_string(vr::PLANET, "earth");
        s.set_real(vr::PLANET_RADIUS, 6_357_000.0);
        let cfg = config_from_values(&s, 0.0, 1e-8).unwrap();
        assert_eq!(cfg.planet, Planet::custom("earth", 6_357_000.0, 9.80665));
        assert_eq!(cfg.atmosphere.name(), "ussa1976_earth.csv");
        let k0 = ConfigKey::from_store(&s, 0.0, 1e-8);
        for v in [vr::PLANET_RADIUS, vr::SURFACE_GRAVITY] {
            let mut t = s.clone();
            t.set_real(v, 1.5 * t.real(v) + 1.0);
            assert_ne!(ConfigKey::from_store(&t, 0.0, 1e-8), k0, "vr {v}");
        }
    }

    #[test]
    fn unknown_keywords_name_the_parameter() {
        for (v, name) in [
            (vr::PLANET, "planet"),
            (vr::SHAPE, "shape"),
            (vr::TRANSITIONAL_MODEL, "transitional_model"),
            (vr::UPPER_ATMOSPHERE, "upper_atmosphere"),
        ] {
            let mut s = Values::new(&INFO);
            s.set_string(v, "mars");
            let e = config_from_values(&s, 0.0, 1e-8).err().unwrap();
            assert!(e.message.contains(&format!("'{name}'")), "{}", e.message);
        }
    }
}
