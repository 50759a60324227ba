//! `ChipSatEntry`: the AEM entry model ([`aem_model::EntrySim`]) as an FMI 2.0
//! Co-Simulation and Model Exchange FMU on the `aem-fmu` export layer (Model Exchange: see
//! the `ModelExchange` impl and README.md).
//!
//! The binding below ([`aem_fmu::bind!`]) is a public contract: value references are pinned
//! constants ([`vr`]) and are never renumbered or reused.
//!
//! Behaviour:
//! - `fmi2ExitInitializationMode` builds the [`EntryConfig`] from the parameters
//!   ([`EntryParameters::config`], starting from [`EntryConfig::chipsat_venus`], so the event
//!   lists are the library's defaults) and validates it; an invalid value is `fmi2Error`
//!   with a message naming the variable. The integrator's relative tolerance is
//!   the `rtol` parameter, or the master's tolerance when it passes one in
//!   `fmi2SetupExperiment` (clamped to [1e-14, 1e-2] with a warning).
//! - `fmi2DoStep(t, h)` is one `EntrySim::advance_to(t + h)`: the integrator
//!   carries across steps at its own pace, so the communication grid does not
//!   change the solution. A change of the `density_scale` input applies from
//!   the current communication point (the integrator restarts there). So does one of
//!   `wall_temperature` (held over each step), when the coefficients in the current flow
//!   regime depend on it (`reemission_temperature = "wall"`, free molecular flow).
//! - Ground impact inside a step: `fmi2Discard`, `fmi2Terminated` = true,
//!   `fmi2LastSuccessfulTime` = impact time, outputs at impact; any further
//!   `fmi2DoStep` is `fmi2Error`.
//! - Escape (the chip climbs out of the atmosphere unbound, or towards an apoapsis beyond 100
//!   planet radii: [`aem_model::entry`]) ends the run like impact, with the Boolean output
//!   `escaped` true and a log line saying why.
//! - A start above the top of the atmosphere table is a logged warning at the exit of
//!   initialization (the table, how far above its top, the scale height of the
//!   extrapolation); more than 3 scale heights above it is `fmi2Error`. A climb above the top
//!   during the run is logged once.
//! - FMU state = the library's [`EntrySnapshot`] (JSON, float exact). Taking
//!   it restarts the live integrator at the current point, so continuing and
//!   restoring follow bit-identical paths.
//! - Outputs that do not exist yet (time to ground before impact, altitudes of
//!   crossings not reached yet) are -1.

use std::sync::LazyLock;

use aem_fmu::binding::ParameterKey;
use aem_fmu::{
    BaseUnit, DefaultExperiment, Logger, Model, ModelError, ModelInfo, Setup, StepOutcome, UnitDef,
    Values,
};
use aem_model::{Advance, EntryConfig, EntryOutputs, EntryParameters, EntrySim, EntrySnapshot};
use serde::{Deserialize, Serialize};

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
        "1/s",
        BaseUnit {
            s: -1,
            ..BaseUnit::ONE
        },
    ),
    unit(
        "rad/s",
        BaseUnit {
            rad: 1,
            s: -1,
            ..BaseUnit::ONE
        },
    ),
    unit(
        "m/s2",
        BaseUnit {
            m: 1,
            s: -2,
            ..BaseUnit::ONE
        },
    ),
];

/// `InitialUnknowns` dependencies: the parameters and inputs each initial value is computed
/// from (checked by perturbing every known in `tests/interop.rs`); the `ME_*` lists are the
/// `<Outputs>` and `<Derivatives>` dependencies.
mod deps {
    use super::vr::*;
    use aem_fmu::join;
    /// The atmosphere table at the initial altitude.
    const ATM_A: [u32; 4] = [PLANET, ATMOSPHERE_FILE, UPPER_ATMOSPHERE, H0];
    /// The total wind at the start (the turbulence only if the start is in its layer).
    const WIND_A: [u32; 10] = [
        WIND_MODEL,
        LATITUDE,
        WIND_AZIMUTH,
        TURBULENCE_SIGMA,
        TURBULENCE_TIME,
        TURBULENCE_LOW,
        TURBULENCE_HIGH,
        SEED,
        WIND_HORIZONTAL,
        WIND_VERTICAL,
    ];
    /// The airspeed: the ground velocity and the wind.
    const AIR_A: [u32; 12] = join(WIND_A, [V0, GAMMA0]);
    const STATE_ATM_A: [u32; 16] = join(ATM_A, AIR_A);
    const WIND_AT_A: [u32; 11] = join(WIND_A, [H0]);
    const AIR_AT_A: [u32; 13] = join(AIR_A, [H0]);
    const SCALED_ATM_A: [u32; 5] = join(ATM_A, [DENSITY_SCALE]);
    const Q_A: [u32; 17] = join(STATE_ATM_A, [DENSITY_SCALE]);
    /// The vehicle's length (the Knudsen number's) and area.
    const GEOMETRY: [u32; 3] = [SHAPE, SIDE_LENGTH, REFERENCE_AREA];
    const KN_A: [u32; 8] = join(SCALED_ATM_A, GEOMETRY);
    const AERO_A: [u32; 31] = join(
        join::<17, 3, 20>(Q_A, GEOMETRY),
        [
            TRANSITIONAL_MODEL,
            ANGLE_OF_ATTACK,
            ETA_N,
            ETA_T,
            CD_CONTINUUM,
            CD,
            CL,
            ATTITUDE,
            CONTINUUM_DRAG,
            REEMISSION_TEMPERATURE,
            WALL_TEMPERATURE,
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
    const LOAD_A: [u32; 37] = join(join::<31, 5, 36>(AERO_A, MASS_PARTS), [SURFACE_GRAVITY]);
    /// The Reynolds number: density, speed, the length and the gas (through the planet).
    const RE_A: [u32; 20] = join(Q_A, GEOMETRY);

    pub const ATM: &[u32] = &ATM_A;
    /// The total wind at the start (the profile and the turbulence at h0).
    pub const WIND: &[u32] = &WIND_AT_A;
    /// The airspeed at the start.
    pub const AIR: &[u32] = &AIR_AT_A;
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
    pub const RE: &[u32] = &RE_A;
    /// An escape at the start: the initial state, the planet and the table's top.
    const ESCAPE_A: [u32; 8] = join(ATM_A, [V0, GAMMA0, PLANET_RADIUS, SURFACE_GRAVITY]);
    pub const ESCAPE: &[u32] = &ESCAPE_A;
    pub const NONE: &[u32] = &[];

    // Model Exchange `<Outputs>` and `<Derivatives>`: the continuous states, the inputs and
    // the time each output and derivative is a function of in Continuous-Time Mode (checked by
    // perturbing each in `tests/structure.rs`). In Co-Simulation only the inputs matter, and
    // an input set at a communication point acts from there on: the outputs there are the
    // step's, with no direct feedthrough a master could see.
    pub const ME_ALTITUDE: &[u32] = &[ALTITUDE];
    pub const ME_VELOCITY: &[u32] = &[VELOCITY];
    pub const ME_DOWNRANGE: &[u32] = &[DOWNRANGE];
    /// The direction of the velocity (vertical at rest).
    pub const ME_ANGLE: &[u32] = &[VELOCITY, FLIGHT_PATH_ANGLE];
    /// dh/dt and dx/dt: the kinematics.
    pub const ME_CLIMB: &[u32] = &[VELOCITY, FLIGHT_PATH_ANGLE];
    pub const ME_GROUND_TRACK: &[u32] = &[ALTITUDE, VELOCITY, FLIGHT_PATH_ANGLE];
    /// The atmosphere table at the altitude, and scaled by the input.
    pub const ME_ATM: &[u32] = &[ALTITUDE];
    pub const ME_SCALED_ATM: &[u32] = &[ALTITUDE, DENSITY_SCALE];
    /// The total winds: the profile at the altitude plus the input; the turbulence in time.
    pub const ME_WIND_H: &[u32] = &[ALTITUDE, WIND_HORIZONTAL];
    pub const ME_WIND_V: &[u32] = &[TIME, ALTITUDE, WIND_VERTICAL];
    const ME_AIR_A: [u32; 6] = [
        TIME,
        ALTITUDE,
        VELOCITY,
        FLIGHT_PATH_ANGLE,
        WIND_HORIZONTAL,
        WIND_VERTICAL,
    ];
    /// The airspeed (and the Mach number): the ground velocity and the winds.
    pub const ME_AIR: &[u32] = &ME_AIR_A;
    const ME_Q_A: [u32; 7] = join(ME_AIR_A, [DENSITY_SCALE]);
    /// The dynamic pressure and the Reynolds number: the airspeed and the density.
    pub const ME_Q: &[u32] = &ME_Q_A;
    const ME_AERO_A: [u32; 8] = join(ME_Q_A, [WALL_TEMPERATURE]);
    /// The coefficients, the load and the accelerations: the flow and the re-emission wall.
    pub const ME_AERO: &[u32] = &ME_AERO_A;
}

/// Value of an output that does not exist yet (crossing not reached, no impact).
pub const NOT_YET: f64 = -1.0;

/// The inputs.
#[derive(Debug, Clone, Copy, PartialEq)]
#[allow(non_snake_case)]
pub struct Inputs {
    /// Factor on the tabulated density.
    pub density_scale: f64,
    /// The wind inputs (along the flight direction, and up).
    pub wind_horizontal_m_s: f64,
    pub wind_vertical_m_s: f64,
    /// Wall temperature of the re-emission (`reemission_temperature = "wall"`).
    pub wall_temperature_K: f64,
}

/// The mission metrics as outputs: [`NOT_YET`] for what has not happened.
#[derive(Debug, Clone, Copy, PartialEq)]
#[allow(non_snake_case)]
pub struct Record {
    pub peak_acceleration_load: f64,
    pub peak_acceleration_altitude_m: f64,
    pub peak_acceleration_time_s: f64,
    pub time_to_ground_s: f64,
    pub mach1_altitude_m: f64,
    pub kn10_altitude_m: f64,
    pub kn01_altitude_m: f64,
    pub escaped: bool,
}

impl Record {
    fn of(sim: &EntrySim) -> Record {
        let m = sim.metrics();
        let or_not_yet = |x: Option<f64>| x.unwrap_or(NOT_YET);
        Record {
            peak_acceleration_load: m.peak_acceleration_load,
            peak_acceleration_altitude_m: m.peak_acceleration_altitude_m,
            peak_acceleration_time_s: m.peak_acceleration_time_s,
            time_to_ground_s: or_not_yet(m.time_to_ground_s),
            mach1_altitude_m: or_not_yet(m.mach1_altitude_m),
            kn10_altitude_m: or_not_yet(m.kn10_altitude_m),
            kn01_altitude_m: or_not_yet(m.kn01_altitude_m),
            escaped: sim.escaped(),
        }
    }
}

/// Model Exchange: the time derivatives of the continuous states (altitude, velocity,
/// flight-path angle, downrange), from `EntryRhs::rhs` (the function CVODE integrates in
/// Co-Simulation).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[allow(non_snake_case)]
pub struct Rates {
    pub altitude_m_s: f64,
    pub velocity_m_s2: f64,
    pub flight_path_angle_rad_s: f64,
    pub downrange_m_s: f64,
}

/// Model Exchange: the event indicators, the root functions of Co-Simulation in their order.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[allow(non_snake_case)]
pub struct Indicators {
    pub ground_m: f64,
    pub band_high_m: f64,
    pub band_low_m: f64,
    pub kn10_margin: f64,
    pub kn01_margin: f64,
    pub mach1_margin: f64,
    pub table_top_m: f64,
    pub ceiling_m: f64,
    pub altitude_event_m: f64,
    pub speed_event_m_s: f64,
    /// d acceleration_load/dt [1/s].
    pub load_rate_1_s: f64,
}

/// The number of event indicators ([`Indicators`]).
pub const INDICATORS: usize = 11;

/// The calculated parameters: the vehicle the parameters describe.
#[derive(Debug, Clone, Copy, PartialEq)]
#[allow(non_snake_case)]
pub struct VehicleSummary {
    pub mass_kg: f64,
    pub reference_area_m2: f64,
}

// The binding: each field and its FMU variable, once. Parameter start values are
// `EntryParameters::default()` (the paper's Venus case).
aem_fmu::bind! {
    parameters config: EntryParameters = { EntryParameters::default() } {
        planet => planet = 1 as keyword: .describe("Planet: \"venus\" (R0 = 6051.8 km, g0 = 8.87 m/s2), \"earth\" (R0 = 6371 km, g0 = 9.80665 m/s2) or \"custom\" (planet_radius, surface_gravity and atmosphere_file required)"),
        atmosphere_file => atmosphere_file = 2: .describe("Atmosphere table CSV (empty: the planet's built-in table; a relative path is relative to the process working directory)"),
        upper_atmosphere => upper_atmosphere = 3 as keyword: .describe("Venus built-in table only: \"day\" or \"night\" side upper atmosphere (Keating 1985)"),
        shape => shape = 4 as keyword: .describe("Vehicle: \"flat_plate\" (side_length, thickness, material_density, angle_of_attack, eta_n, eta_t, cd_continuum) or \"fixed_coefficients\" (mass, reference_area, cd, cl)"),
        transitional_model => transitional_model = 5 as keyword: .describe("Transitional C_D rule: \"linear_altitude\" (the paper's) or \"sine_squared_bridge\" (Wilmoth et al. 1997)"),
        attitude => attitude = 70 as keyword: .describe("Flat plate attitude: \"broadside\" (the paper's: held at angle_of_attack) or \"tumbling\" (coefficients averaged over uniformly random orientations: Storch's C_D averaged analytically, no lift, the continuum value on the mean projected area A/2)"),
        continuum_drag => continuum_drag = 71 as keyword: .describe("Flat plate continuum C_D: \"constant\" (the paper's cd_continuum) or \"disc\" (Clift, Grace and Weber 1978 broadside disc in the Reynolds number below Mach 0.8, modified Newtonian with the normal-shock C_p,max above Mach 1.2, a smoothstep between)"),
        reemission_temperature => reemission_temperature = 72 as keyword: .describe("Flat plate: temperature of Storch's diffuse re-emission v_w = sqrt(pi R T / 2): \"gas\" (the paper's) or \"wall\" (the wall_temperature input; also in the value frozen at Kn = 10)"),
        side_length_m => side_length = 10: .unit("m").min(0.0).declared_type("Length")
            .describe("Flat plate side length, also the Knudsen length (> 0)"),
        thickness_m => thickness = 11: .unit("m").min(0.0).declared_type("Thickness")
            .describe("Flat plate thickness (> 0)"),
        material_density_kg_m3 => material_density = 12: .unit("kg/m3").min(0.0)
            .describe("Flat plate material density (> 0; silicon 2330)"),
        angle_of_attack_rad => angle_of_attack = 13: .unit("rad").range(0.0, std::f64::consts::FRAC_PI_2).declared_type("Angle")
            .describe("Flat plate angle of attack, in (0, pi/2]; pi/2 = face on"),
        eta_n => eta_n = 14: .unit("1").range(0.0, 1.0)
            .describe("Normal momentum accommodation coefficient, in [0, 1]"),
        eta_t => eta_t = 15: .unit("1").range(0.0, 1.0)
            .describe("Tangential momentum accommodation coefficient, in [0, 1]"),
        cd_continuum => cd_continuum = 16: .unit("1").min(0.0)
            .describe("Flat plate continuum drag coefficient (> 0)"),
        shield_thickness_m => shield_thickness = 17: .unit("m").min(0.0).declared_type("Thickness")
            .describe("Flat plate: thickness of a heat shield (aerogel) on the face (>= 0; 0 = bare chip); adds shield_density * shield_thickness per area to the mass (set it with ChipSatThermal's aerogel_thickness)"),
        shield_density_kg_m3 => shield_density = 18: .unit("kg/m3").min(0.0)
            .describe("Flat plate: density of the heat shield (>= 0; silica aerogel 100, as ChipSatThermal's aerogel_density)"),
        mass_kg => mass = 20: .unit("kg").min(0.0)
            .describe("fixed_coefficients only: vehicle mass (> 0)"),
        reference_area_m2 => reference_area = 21: .unit("m2").min(0.0)
            .describe("fixed_coefficients only: reference area (> 0; Kn length = diameter of a disc of this area)"),
        cd => cd = 22: .unit("1").min(0.0)
            .describe("fixed_coefficients only: drag coefficient (> 0)"),
        cl => cl = 23: .unit("1").describe("fixed_coefficients only: lift coefficient"),
        h0_m => h0 = 30: .unit("m").min(0.0).declared_type("Altitude")
            .describe("Initial altitude (> 0)"),
        v0_m_s => v0 = 31: .unit("m/s").min(0.0)
            .describe("Initial speed (> 0)"),
        gamma0_rad => gamma0 = 32: .unit("rad").range(-std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_2).declared_type("Angle")
            .describe("Initial flight-path angle, positive below the horizontal, in [-pi/2, pi/2]"),
        band_low_m => band_low = 33: .unit("m").min(0.0).declared_type("Altitude")
            .describe("Lower edge of the science altitude band (>= 0)"),
        band_high_m => band_high = 34: .unit("m").min(0.0).declared_type("Altitude")
            .describe("Upper edge of the science altitude band (> band_low)"),
        rtol => rtol = 35: .unit("1").range(1e-14, 1e-2)
            .describe("Integrator relative tolerance, in [1e-14, 1e-2]; a tolerance passed by the master in fmi2SetupExperiment takes precedence"),
        planet_radius_m => planet_radius = 50: .unit("m").range(0.0, aem_model::MAX_PLANET_RADIUS_M)
            .describe("Reference radius R0 of the planet (altitude 0 of the atmosphere table); required (> 0) for planet = \"custom\" (Mars: 3389.5e3); 0 = the built-in planet's, > 0 overrides it"),
        surface_gravity_m_s2 => surface_gravity = 51: .unit("m/s2").range(0.0, aem_model::MAX_SURFACE_GRAVITY_M_S2)
            .describe("Gravity g0 at R0 (g = g0 R0^2 / (R0 + h)^2; also the unit of acceleration_load); required (> 0) for planet = \"custom\" (Mars: 3.71); 0 = the built-in planet's, > 0 overrides it"),
        wind_model => wind_model = 60 as keyword: .describe("Built-in mean wind, added to the inputs: \"none\" or \"venus_zonal_mean\" (Venus-GRAM's westward zonal wind: 1 + 99 h/80 m/s below 80 km (h in km), linear to 0 at 110 km, 0 above, times 1 - (latitude/90 deg)^4; relative to the rotating surface; only its component along the flight direction, cos(wind_azimuth), is modelled)"),
        latitude_rad => latitude = 61: .unit("rad").range(-std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_2).declared_type("Angle")
            .describe("wind_model = \"venus_zonal_mean\": latitude of the latitude factor, in [-pi/2, pi/2]"),
        wind_azimuth_rad => wind_azimuth = 62: .unit("rad").range(-std::f64::consts::PI, std::f64::consts::PI).declared_type("Angle")
            .describe("wind_model = \"venus_zonal_mean\": angle between the flight direction and the westward zonal flow, in [-pi, pi] (0: the chip flies west, with the wind); the along-track wind is |u| cos(wind_azimuth), the cross-track part is not modelled"),
        turbulence_sigma_m_s => turbulence_sigma = 63: .unit("m/s").range(0.0, aem_model::wind::MAX_TURBULENCE_SIGMA_M_S)
            .describe("Vertical turbulence: standard deviation of an Ornstein-Uhlenbeck vertical wind inside [turbulence_low, turbulence_high] (0 = none), sampled exactly every turbulence_time/50 from the start time and interpolated linearly: independent of the communication step, reproducible from seed"),
        turbulence_time_s => turbulence_time = 64: .unit("s").min(aem_model::wind::MIN_TURBULENCE_TIME_S)
            .describe("Vertical turbulence: correlation time tau of the Ornstein-Uhlenbeck process (>= 10 s)"),
        turbulence_low_m => turbulence_low = 65: .unit("m").min(0.0).declared_type("Altitude")
            .describe("Vertical turbulence: lower edge of its layer (>= 0; the convective cloud layer of Venus starts at 48 km); faded in over 250 m"),
        turbulence_high_m => turbulence_high = 66: .unit("m").min(0.0).declared_type("Altitude")
            .describe("Vertical turbulence: upper edge of its layer (> turbulence_low; 55 km at Venus); faded out over 250 m"),
        seed => seed = 67: .describe("Vertical turbulence: seed of its random numbers (any integer; the same seed, the same wind)"),
    }
    inputs inputs: Inputs = { Inputs { density_scale: 1.0, wind_horizontal_m_s: 0.0, wind_vertical_m_s: 0.0, wall_temperature_K: aem_model::aero::DEFAULT_WALL_TEMPERATURE_K } } {
        density_scale => density_scale = 40: .unit("1").range(aem_model::DENSITY_SCALE_RANGE.0, aem_model::DENSITY_SCALE_RANGE.1)
            .describe("Factor on the tabulated density (in [1e-30, 1e3]; also scales pressure, divides the mean free path); a change applies from the current communication point"),
        wind_horizontal_m_s => wind_horizontal = 41: .unit("m/s").range(-aem_model::wind::MAX_WIND_M_S, aem_model::wind::MAX_WIND_M_S)
            .describe("Horizontal wind along the flight direction, positive towards increasing downrange, relative to the rotating surface; added to wind_model's; held over a step, a change applies from the current communication point"),
        wind_vertical_m_s => wind_vertical = 42: .unit("m/s").range(-aem_model::wind::MAX_WIND_M_S, aem_model::wind::MAX_WIND_M_S)
            .describe("Vertical wind, positive up; added to the turbulence; held over a step, a change applies from the current communication point"),
        wall_temperature_K => wall_temperature = 43: .unit("K").range(0.0, 1.0e4).declared_type("Temperature")
            .describe("Wall (chip surface) temperature of the diffuse re-emission, used only with reemission_temperature = \"wall\" (> 0; e.g. ChipSatThermal's surface_temperature); held over each step, a change applies from the current communication point"),
    }
    // Initial dependencies as declared; the outputs' on the states, the inputs and the time
    // are Model Exchange's (`deps::ME_*`).
    outputs outputs: EntryOutputs {
        .. time_s;
        altitude_m => altitude = 100: .unit("m").declared_type("Altitude").initial_deps(&[vr::H0]).output_deps(deps::ME_ALTITUDE).nominal(1.0)
            .describe("Altitude above the reference radius"),
        velocity_m_s => velocity = 101: .unit("m/s").initial_deps(&[vr::V0]).output_deps(deps::ME_VELOCITY).nominal(1e-3).describe("Ground speed (relative to the rotating surface; the airspeed is airspeed)"),
        flight_path_angle_rad => flight_path_angle = 102: .unit("rad").declared_type("Angle").initial_deps(&[vr::GAMMA0]).output_deps(deps::ME_ANGLE).nominal(1e-6)
            .describe("Flight-path angle of the ground velocity, positive below the horizontal (with wind it may leave [-pi/2, pi/2]: pi = flying backwards, carried by a headwind)"),
        downrange_m => downrange = 103: .unit("m").declared_type("Altitude").initial_deps(deps::NONE).output_deps(deps::ME_DOWNRANGE).nominal(1.0)
            .describe("Ground track at the reference radius, over the rotating surface"),
        mach => mach = 104: .unit("1").initial_deps(deps::STATE_ATM).output_deps(deps::ME_AIR).describe("Mach number of the airspeed"),
        knudsen => knudsen = 105: .unit("1").initial_deps(deps::KN).output_deps(deps::ME_SCALED_ATM)
            .describe("Knudsen number (mean free path / characteristic length)"),
        regime => regime = 106 as code: .initial_deps(deps::KN).output_deps(deps::NONE)
            .describe("Flow regime: 0 free molecular, 1 transitional, 2 continuum"),
        drag_coefficient => drag_coefficient = 107: .unit("1").initial_deps(deps::AERO).output_deps(deps::ME_AERO).describe("C_D"),
        lift_coefficient => lift_coefficient = 108: .unit("1").initial_deps(deps::AERO).output_deps(deps::ME_AERO).describe("C_L"),
        ballistic_coefficient_kg_m2 => ballistic_coefficient = 109: .unit("kg/m2").initial_deps(deps::LOAD).output_deps(deps::ME_AERO)
            .describe("m / (C_D A)"),
        acceleration_load => acceleration_load = 110: .unit("1").initial_deps(deps::LOAD).output_deps(deps::ME_AERO)
            .describe("Aerodynamic acceleration |D + L| / m in units of the planet's g0"),
        dynamic_pressure_Pa => dynamic_pressure = 111: .unit("Pa").initial_deps(deps::Q).output_deps(deps::ME_Q).describe("rho V^2 / 2, V the airspeed"),
        density_kg_m3 => density = 112: .unit("kg/m3").initial_deps(deps::SCALED_ATM).output_deps(deps::ME_SCALED_ATM)
            .describe("Atmospheric density (scaled)"),
        temperature_K => temperature = 113: .unit("K").declared_type("Temperature").initial_deps(deps::ATM).output_deps(deps::ME_ATM)
            .describe("Atmospheric temperature"),
        pressure_Pa => pressure = 114: .unit("Pa").initial_deps(deps::SCALED_ATM).output_deps(deps::ME_SCALED_ATM)
            .describe("Atmospheric pressure (scaled)"),
        airspeed_m_s => airspeed = 130: .unit("m/s").initial_deps(deps::AIR).output_deps(deps::ME_AIR)
            .describe("Speed relative to the air (velocity minus the wind): what the aerodynamics and heating use (connect it to ChipSatThermal's velocity when there is wind; equal to velocity without wind)"),
        wind_horizontal_total_m_s => wind_horizontal_total = 131: .unit("m/s").initial_deps(deps::WIND).output_deps(deps::ME_WIND_H)
            .describe("Total horizontal wind applied (input + wind_model), along the flight direction"),
        wind_vertical_total_m_s => wind_vertical_total = 132: .unit("m/s").initial_deps(deps::WIND).output_deps(deps::ME_WIND_V)
            .describe("Total vertical wind applied (input + turbulence), positive up"),
        reynolds => reynolds = 140: .unit("1").initial_deps(deps::RE).output_deps(deps::ME_Q)
            .describe("Reynolds number rho v L / mu (L: the Knudsen length; mu: Sutherland's law, CO2 for Venus, air for Earth, the nearer in molar mass for a custom table)"),
        time_in_band_s => time_in_band = 115: .unit("s").initial_deps(deps::NONE).output_deps(deps::NONE)
            .describe("Time spent in [band_low, band_high] so far (the paper's useful time)"),
        in_band => in_band = 116: .initial_deps(deps::BAND).output_deps(deps::NONE)
            .describe("Inside the science altitude band"),
        impact => impact = 117: .initial_deps(deps::NONE).output_deps(deps::NONE)
            .describe("The vehicle reached the ground"),
    }
    outputs record: Record {
        peak_acceleration_load => peak_acceleration_load = 120: .unit("1").initial_deps(deps::LOAD).output_deps(deps::NONE)
            .describe("Peak acceleration load so far (g0 units)"),
        peak_acceleration_altitude_m => peak_acceleration_altitude = 121: .unit("m").declared_type("Altitude").initial_deps(deps::LOAD).output_deps(deps::NONE)
            .describe("Altitude of the peak acceleration load so far"),
        peak_acceleration_time_s => peak_acceleration_time = 122: .unit("s").initial_deps(deps::LOAD).output_deps(deps::NONE)
            .describe("Time of the peak acceleration load so far"),
        time_to_ground_s => time_to_ground = 123: .unit("s").discrete().initial_deps(deps::NONE).output_deps(deps::NONE)
            .describe("Time from the start to ground impact; -1 until impact"),
        mach1_altitude_m => mach1_altitude = 124: .unit("m").discrete().declared_type("Altitude").initial_deps(deps::NONE).output_deps(deps::NONE)
            .describe("Altitude of the first decreasing Mach 1 crossing; -1 until it happens"),
        kn10_altitude_m => kn10_altitude = 125: .unit("m").discrete().declared_type("Altitude").initial_deps(deps::NONE).output_deps(deps::NONE)
            .describe("Altitude of the first downward Kn = 10 crossing; -1 until it happens"),
        kn01_altitude_m => kn01_altitude = 126: .unit("m").discrete().declared_type("Altitude").initial_deps(deps::NONE).output_deps(deps::NONE)
            .describe("Altitude of the first downward Kn = 0.1 crossing; -1 until it happens"),
        escaped => escaped = 118: .initial_deps(deps::ESCAPE).output_deps(deps::NONE)
            .describe("The vehicle escaped the planet (climbing out of the atmosphere unbound, or towards an apoapsis beyond 100 planet radii); the run ends there, as at impact, and the log says why (true at initialization if the start itself escapes: at or above the table's top, not descending)"),
    }
    // Model Exchange: the derivatives of the states (the outputs altitude, velocity,
    // flight_path_angle, downrange) and the event indicators; in Co-Simulation they hold their
    // start values.
    locals rates: Rates {
        altitude_m_s => der_altitude = 150: .unit("m/s").derivative_of(vr::ALTITUDE).output_deps(deps::ME_CLIMB)
            .describe("d altitude/dt = -v sin(gamma)"),
        velocity_m_s2 => der_velocity = 151: .unit("m/s2").derivative_of(vr::VELOCITY).output_deps(deps::ME_AERO)
            .describe("d velocity/dt: drag and gravity along the path"),
        flight_path_angle_rad_s => der_flight_path_angle = 152: .unit("rad/s").derivative_of(vr::FLIGHT_PATH_ANGLE).output_deps(deps::ME_AERO)
            .describe("d flight_path_angle/dt: gravity, lift and the curvature of the planet"),
        downrange_m_s => der_downrange = 153: .unit("m/s").derivative_of(vr::DOWNRANGE).output_deps(deps::ME_GROUND_TRACK)
            .describe("d downrange/dt = v cos(gamma) R0 / (R0 + h)"),
    }
    locals indicators: Indicators {
        ground_m => ground_indicator = 160: .unit("m").event_indicator()
            .describe("Event indicator: altitude; ground impact at 0 (terminates)"),
        band_high_m => band_high_indicator = 161: .unit("m").event_indicator()
            .describe("Event indicator: altitude - band_high; entering or leaving the band at 0"),
        band_low_m => band_low_indicator = 162: .unit("m").event_indicator()
            .describe("Event indicator: altitude - band_low; leaving or entering the band at 0"),
        kn10_margin => kn10_indicator = 163: .unit("1").event_indicator()
            .describe("Event indicator: ln(mean free path) - ln(10 L s); Kn = 10 at 0 (free molecular to transitional, Storch's coefficients frozen)"),
        kn01_margin => kn01_indicator = 164: .unit("1").event_indicator()
            .describe("Event indicator: ln(mean free path) - ln(0.1 L s); Kn = 0.1 at 0 (transitional to continuum)"),
        mach1_margin => mach1_indicator = 165: .unit("1").event_indicator()
            .describe("Event indicator: Mach - 1"),
        table_top_m => table_top_indicator = 166: .unit("m").event_indicator()
            .describe("Event indicator: altitude - the atmosphere table's top (+-1 after it fired until 1 km away); the escape check when climbing through it"),
        ceiling_m => ceiling_indicator = 167: .unit("m").event_indicator()
            .describe("Event indicator: altitude - the escape ceiling (100 planet radii)"),
        altitude_event_m => altitude_event_indicator = 168: .unit("m").event_indicator()
            .describe("Event indicator: altitude - 100 km (the library's event altitude)"),
        speed_event_m_s => speed_event_indicator = 169: .unit("m/s").event_indicator()
            .describe("Event indicator: velocity - 1 m/s (the library's event speed)"),
        load_rate_1_s => load_rate_indicator = 170: .unit("1/s").event_indicator()
            .describe("Event indicator: d acceleration_load/dt along the trajectory (the regime held); a peak of the load at a decreasing 0 (peak_acceleration_load is exact there)"),
    }
    calculated vehicle: VehicleSummary {
        mass_kg => vehicle_mass = 200: .unit("kg").initial_deps(deps::MASS_DEPS)
            .describe("Mass of the vehicle (flat plate: (material_density * thickness + shield_density * shield_thickness) * side_length^2)"),
        reference_area_m2 => vehicle_reference_area = 201: .unit("m2").initial_deps(deps::AREA)
            .describe("Reference area of the vehicle (flat plate: side_length^2)"),
    }
}

/// The model description, built once from the binding.
pub static INFO: LazyLock<ModelInfo> = LazyLock::new(|| {
    ModelInfo {
    model_name: "ChipSatEntry",
    model_identifier: "ChipSatEntry",
    description: "ChipSat atmospheric entry: planar point mass, rarefied-flow flat-plate aerodynamics, tabulated atmospheres (Vivenzio, Fries and Welch, IAC 2019), integrated by CVODE",
    author: "AEM",
    version: env!("CARGO_PKG_VERSION"),
    copyright: aem_fmu::COPYRIGHT,
    license: aem_fmu::LICENSE,
    units: UNITS,
    types: &[
        aem_fmu::types::ANGLE,
        aem_fmu::types::ALTITUDE,
        aem_fmu::types::LENGTH,
        aem_fmu::types::THICKNESS,
        aem_fmu::types::TEMPERATURE,
    ],
    capabilities: aem_fmu::Capabilities {
        can_interpolate_inputs: false,
        max_output_derivative_order: 1,
    },
    variables: variables().leak(),
    // The entry pulse (the peak heat flux at t = 396 s, the 10.81 g peak at 410 s, Kn = 10,
    // Mach 1, Kn = 0.1) on a 1 s grid, so that a tool's default run (FMPy samples at most 1000
    // points) shows it; the whole 69 h descent needs stop_time = 300000 s.
    default_experiment: Some(DefaultExperiment {
        start_time: Some(0.0),
        stop_time: Some(1000.0),
        tolerance: Some(1e-8),
        step_size: Some(1.0),
    }),
}
});

/// A physics error as an FMU error naming the FMU variables.
pub fn model_error(e: aem_model::ModelError) -> ModelError {
    let mut m = aem_fmu::binding::named_error(&e.to_string(), &NAMES);
    // A step past its internal-step budget: fmi2Discard (restore a state, take shorter steps).
    if matches!(e, aem_model::ModelError::StepBudget(_)) {
        m.severity = aem_fmu::Severity::Discard;
    }
    m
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

/// The model configuration from the parameters and the input in the store, starting at `t0`
/// with the relative tolerance `rtol`. Errors name the offending variable. Does not validate
/// the physical ranges ([`EntryConfig::validate`] does).
pub fn config_from_values(s: &Values, t0: f64, rtol: f64) -> Result<EntryConfig, ModelError> {
    let mut cfg = config::read(s)?
        .config(t0, rtol, s.real(vr::DENSITY_SCALE))
        .map_err(model_error)?;
    cfg.wind.horizontal_m_s = s.real(vr::WIND_HORIZONTAL);
    cfg.wind.vertical_m_s = s.real(vr::WIND_VERTICAL);
    cfg.aero_options.wall_temperature_K = s.real(vr::WALL_TEMPERATURE);
    Ok(cfg)
}

/// What identifies a running simulation: every parameter, the start time and the effective
/// tolerance. Equal keys build equal simulations.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimKey {
    pub parameters: ParameterKey,
    pub t0: f64,
    pub rtol: f64,
}

impl SimKey {
    pub fn of(s: &Values, t0: f64, rtol: f64) -> SimKey {
        // Not density_scale: an input, its current value lives in the snapshot.
        SimKey {
            parameters: ParameterKey::of(s),
            t0,
            rtol,
        }
    }
}

impl Running {
    /// The escape at `t`, with the model's reason, as an event in the log.
    fn log_escape(&self, t: f64, log: &mut Logger) {
        let why = self
            .sim
            .metrics()
            .escape
            .as_ref()
            .map(|e| e.reason())
            .unwrap_or_default();
        log.event(&format!("escaped at t = {t} s: {why}"));
    }

    /// Logs the model's warnings not logged yet.
    fn log_warnings(&mut self, log: &mut Logger) {
        let warnings = &self.sim.metrics().warnings;
        for w in warnings.iter().skip(self.warnings_logged) {
            log.warning(&format!("ChipSatEntry: {w}"));
        }
        self.warnings_logged = warnings.len();
    }

    /// The outputs into the store. The record (the metrics) changes only now and then: it is
    /// written only when it changed, to keep a communication step cheap.
    fn write_outputs(&mut self, s: &mut Values) {
        outputs::write(&self.sim.outputs(), s);
        let record = Record::of(&self.sim);
        if self.written != Some(record) {
            record::write(&record, s);
            self.written = Some(record);
        }
    }
}

/// What `fmi2GetFMUstate` stores besides the value store.
#[derive(Debug, Serialize, Deserialize)]
struct Saved {
    key: SimKey,
    snapshot: EntrySnapshot,
}

/// Format version of [`Saved`].
/// 3: the snapshot holds the wind inputs in force.
const STATE_VERSION: u32 = 3;

/// The running simulation and what it was built from.
struct Running {
    key: SimKey,
    sim: EntrySim,
    /// The record last written to the store (`None`: unknown, write it).
    written: Option<Record>,
    /// How many of the model's warnings were logged.
    warnings_logged: usize,
}

impl Running {
    fn build(s: &Values, key: SimKey) -> Result<(Running, EntryConfig), ModelError> {
        let cfg = config_from_values(s, key.t0, key.rtol)?;
        let sim = EntrySim::new(&cfg).map_err(model_error)?;
        Ok((
            Running {
                key,
                sim,
                written: None,
                warnings_logged: 0,
            },
            cfg,
        ))
    }
}

/// The `ChipSatEntry` model. `None` before `fmi2ExitInitializationMode`.
#[derive(Default)]
pub struct Entry {
    run: Option<Running>,
}

impl Model for Entry {
    fn info() -> &'static ModelInfo {
        &INFO
    }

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
        let key = SimKey::of(s, setup.start_time, rtol);
        let (mut run, cfg) = Running::build(s, key)?;
        let v = &cfg.vehicle;
        let mass = v.mass_kg();
        let summary = VehicleSummary {
            mass_kg: mass,
            reference_area_m2: v.reference_area_m2(),
        };
        vehicle::write(&summary, s);
        run.write_outputs(s);
        run.log_warnings(log);
        if let Some(e) = &run.sim.metrics().escape {
            log.event(&format!(
                "ChipSatEntry: the start escapes: {}; the first step ends at once",
                e.reason()
            ));
        }
        log.event(&format!(
            "ChipSatEntry: {} entry of a {} ({mass:e} kg) from h0 = {} m at v0 = {} m/s, t0 = {} s, rtol = {rtol:e}",
            s.string(vr::PLANET),
            s.string(vr::SHAPE),
            s.real(vr::H0),
            s.real(vr::V0),
            setup.start_time,
        ));
        // The constants in force, so that a table of another planet is not silently flown
        // on Venus's.
        let p = &cfg.planet;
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
        self.run = Some(run);
        Ok(())
    }

    fn do_step(
        &mut self,
        t: f64,
        h: f64,
        s: &mut Values,
        log: &mut Logger,
    ) -> Result<StepOutcome, ModelError> {
        let Some(run) = self.run.as_mut() else {
            return Err(ModelError::error("the model is not initialized"));
        };
        let sim = &mut run.sim;
        let input = inputs::read(s)?;
        let scale = input.density_scale;
        if scale != sim.density_scale() {
            sim.set_density_scale(scale).map_err(model_error)?;
            log.event(&format!("density_scale = {scale} from t = {t} s"));
        }
        let wind = (input.wind_horizontal_m_s, input.wind_vertical_m_s);
        if wind != sim.wind_inputs() {
            // Held over the step, like density_scale: the integrator restarts here.
            sim.set_wind_inputs(wind.0, wind.1).map_err(model_error)?;
        }
        // Not logged: a coupled master changes it at every step.
        sim.set_wall_temperature(input.wall_temperature_K)
            .map_err(model_error)?;
        let target = (t + h).max(sim.time_s());
        let outcome = sim.advance_to(target);
        for w in sim.take_warnings() {
            log.warning(&w);
        }
        let outcome = outcome.map_err(model_error)?;
        run.write_outputs(s);
        run.log_warnings(log);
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
            Advance::Escaped(t_escape) => {
                run.log_escape(t_escape, log);
                Ok(StepOutcome::Terminated {
                    last_successful_time: t_escape,
                })
            }
        }
    }

    fn on_set(&mut self, vrs: &[u32], s: &mut Values, _log: &mut Logger) -> Result<(), ModelError> {
        for (v, name) in [
            (vr::WIND_HORIZONTAL, "wind_horizontal"),
            (vr::WIND_VERTICAL, "wind_vertical"),
        ] {
            let x = s.real(v);
            if vrs.contains(&v) && !(x.is_finite() && x.abs() <= aem_model::wind::MAX_WIND_M_S) {
                return Err(ModelError::error(format!(
                    "input '{name}' must be in [-300, 300] m/s, got {x} m/s"
                )));
            }
        }
        if vrs.contains(&vr::DENSITY_SCALE) {
            let x = s.real(vr::DENSITY_SCALE);
            let (lo, hi) = aem_model::DENSITY_SCALE_RANGE;
            if aem_model::check_density_scale(x).is_err() {
                return Err(ModelError::error(format!(
                    "input 'density_scale' must be in [{lo}, {hi}], got {x}"
                )));
            }
        }
        if vrs.contains(&vr::WALL_TEMPERATURE) {
            let x = s.real(vr::WALL_TEMPERATURE);
            if !(x.is_finite() && x > 0.0) {
                return Err(ModelError::error(format!(
                    "input 'wall_temperature' must be > 0 K, got {x} K"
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
        let Some(run) = self.run.as_mut() else {
            return Err(ModelError::error("the model is not initialized"));
        };
        let rates = run.sim.output_rates();
        for (o, &v) in out.iter_mut().zip(vrs) {
            *o = outputs::real(&rates, v).unwrap_or(0.0);
        }
        Ok(())
    }

    fn model_exchange(&mut self) -> Option<&mut dyn aem_fmu::ModelExchange> {
        Some(self)
    }

    fn save_state(&mut self) -> Vec<u8> {
        // Taking a snapshot restarts the integrator at the current point, so that continuing
        // and restoring follow bit-identical paths.
        let saved = self.run.as_mut().map(|r| Saved {
            key: r.key.clone(),
            // A failure here is a model bug; the layer turns the panic into fmi2Error.
            snapshot: r
                .sim
                .snapshot()
                .unwrap_or_else(|e| panic!("cannot take a model snapshot: {e}")),
        });
        aem_fmu::saved::encode(STATE_VERSION, &saved)
    }

    fn restore_state(&mut self, bytes: &[u8], s: &Values) -> Result<(), ModelError> {
        let saved: Option<Saved> = aem_fmu::saved::decode("ChipSatEntry", STATE_VERSION, bytes)?;
        let Some(Saved { key, snapshot }) = saved else {
            self.run = None;
            return Ok(());
        };
        match &mut self.run {
            Some(r) if r.key == key => {
                // the layer puts the saved store back: what was written is unknown
                r.written = None;
                r.sim.restore(&snapshot).map_err(model_error)?;
                // what the state had was logged when it happened
                r.warnings_logged = r.sim.metrics().warnings.len();
                Ok(())
            }
            run => {
                // Another simulation (a state from another instance, or this one before
                // initialization): rebuild from the restored store.
                let (mut fresh, _) = Running::build(s, key)?;
                fresh.sim.restore(&snapshot).map_err(model_error)?;
                fresh.warnings_logged = fresh.sim.metrics().warnings.len();
                *run = Some(fresh);
                Ok(())
            }
        }
    }
}

impl Entry {
    fn running(&mut self) -> Result<&mut Running, ModelError> {
        self.run
            .as_mut()
            .ok_or_else(|| ModelError::error("the model is not initialized"))
    }

    /// Model Exchange: the master's time and the inputs in the store, into the simulation.
    fn me_sync(&mut self, t: f64, s: &Values) -> Result<&mut Running, ModelError> {
        let run = self.running()?;
        let i = inputs::read(s)?;
        run.sim.me_set_time(t).map_err(model_error)?;
        run.sim
            .me_set_inputs(
                i.density_scale,
                i.wind_horizontal_m_s,
                i.wind_vertical_m_s,
                i.wall_temperature_K,
            )
            .map_err(model_error)?;
        Ok(run)
    }
}

/// Model Exchange: the master integrates (altitude, velocity, flight_path_angle, downrange)
/// with `EntryRhs::rhs`, the right-hand side CVODE integrates in Co-Simulation
/// ([`EntrySim::me_derivatives`]); the event indicators are Co-Simulation's roots and the load's rate (its peak), and the
/// discrete changes at an event are Co-Simulation's ([`EntrySim::me_event`]).
impl aem_fmu::ModelExchange for Entry {
    fn get_states(&self, x: &mut [f64]) -> Result<(), ModelError> {
        let run = self
            .run
            .as_ref()
            .ok_or_else(|| ModelError::error("the model is not initialized"))?;
        x.copy_from_slice(&run.sim.state());
        Ok(())
    }

    fn set_states(&mut self, x: &[f64], _s: &Values) -> Result<(), ModelError> {
        self.running()?.sim.me_set_states(x).map_err(model_error)
    }

    fn derivatives(&mut self, t: f64, s: &Values, dx: &mut [f64]) -> Result<(), ModelError> {
        let run = self.me_sync(t, s)?;
        dx.copy_from_slice(&run.sim.me_derivatives().map_err(model_error)?);
        Ok(())
    }

    fn event_indicators(&mut self, t: f64, s: &Values, z: &mut [f64]) -> Result<(), ModelError> {
        let run = self.me_sync(t, s)?;
        if run.sim.me_indicator_count() != INDICATORS || z.len() != INDICATORS {
            return Err(ModelError::error(format!(
                "Model Exchange declares {INDICATORS} event indicators; this configuration has {}",
                run.sim.me_indicator_count()
            )));
        }
        run.sim.me_event_indicators(z).map_err(model_error)
    }

    fn write_outputs(&mut self, t: f64, s: &mut Values) -> Result<(), ModelError> {
        let run = self.me_sync(t, s)?;
        outputs::write(&run.sim.me_outputs(), s);
        let record = Record::of(&run.sim);
        if run.written != Some(record) {
            record::write(&record, s);
            run.written = Some(record);
        }
        Ok(())
    }

    fn completed_integrator_step(
        &mut self,
        t: f64,
        s: &mut Values,
        _log: &mut Logger,
    ) -> Result<bool, ModelError> {
        let run = self.me_sync(t, s)?;
        run.sim.me_completed_step();
        let record = Record::of(&run.sim);
        if run.written != Some(record) {
            record::write(&record, s);
            run.written = Some(record);
        }
        Ok(false)
    }

    fn event_update(
        &mut self,
        t: f64,
        s: &mut Values,
        log: &mut Logger,
    ) -> Result<aem_fmu::EventUpdate, ModelError> {
        let run = self.me_sync(t, s)?;
        let ev = run.sim.me_event().map_err(model_error)?;
        run.log_warnings(log);
        if ev.impact {
            log.event(&format!(
                "ground impact at t = {t} s (v = {} m/s)",
                run.sim.state()[1]
            ));
        }
        if ev.escaped {
            run.log_escape(t, log);
        }
        let record = Record::of(&run.sim);
        record::write(&record, s);
        run.written = Some(record);
        Ok(aem_fmu::EventUpdate {
            terminate_simulation: ev.impact || ev.escaped || run.sim.outcome().is_some(),
            ..Default::default()
        })
    }
}

aem_fmu::export_fmu!(Entry);
