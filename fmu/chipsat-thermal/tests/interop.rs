//! What any FMI master may do with ChipSatThermal: initial values in Initialization Mode,
//! inputs taken as set during initialization, declared ranges equal to the validation, sound
//! `ModelStructure` dependencies, input derivatives (`canInterpolateInputs`), and FMU states
//! that restore every parameter.

mod common;
use aem_chipsat_thermal::vr;
use aem_fmu_testkit::interop::{
    check_declared_ranges, check_dependencies, check_initialization_values,
    check_state_restore_per_parameter, Config, RestoreCheck, Value,
};
use common::*;

const DEFAULTS: &[(&str, Value)] = &[];

/// The constants of gas = "custom" (0 = unset; refused by the built-in gases).
const CUSTOM_GAS: [&str; 6] = [
    "gas_molar_mass",
    "gas_heat_capacity_ratio",
    "gas_viscosity_ref",
    "gas_viscosity_ref_temperature",
    "gas_sutherland_constant",
    "sutton_graves_k",
];

/// CO2 as a custom gas (the README's Mars example).
fn custom_co2() -> Vec<(&'static str, Value)> {
    vec![
        ("gas", Value::String("custom".into())),
        ("gas_molar_mass", Value::Real(0.04401)),
        ("gas_heat_capacity_ratio", Value::Real(1.29)),
        ("gas_viscosity_ref", Value::Real(1.370e-5)),
        ("gas_viscosity_ref_temperature", Value::Real(273.0)),
        ("gas_sutherland_constant", Value::Real(222.0)),
        ("sutton_graves_k", Value::Real(1.898e-4)),
    ]
}

fn shielded() -> Vec<(&'static str, Value)> {
    vec![("aerogel_thickness", Value::Real(1e-3))]
}

/// The day side of Venus above the clouds.
fn sunlit() -> Vec<(&'static str, Value)> {
    vec![("solar_flux", Value::Real(2600.0))]
}

/// The String parameters of section 5 of issue 15, at their other keyword.
fn environment_probes() -> [(&'static str, Value); 2] {
    [
        ("attitude", Value::String("tumbling".into())),
        (
            "aerogel_conductivity_model",
            Value::String("pressure".into()),
        ),
    ]
}

/// Continuum conditions (Kn = 0.01) in the cloud layer, where convection matters.
fn continuum() -> Vec<(&'static str, Value)> {
    vec![
        ("density", Value::Real(0.5)),
        ("velocity", Value::Real(20.0)),
        ("temperature", Value::Real(350.0)),
        ("pressure", Value::Real(1e5)),
        ("knudsen", Value::Real(1e-6)),
    ]
}

#[test]
fn initialization_mode_equals_exit_and_follows_sets() {
    let probes = [
        ("density", Value::Real(1e-6)),
        ("temperature", Value::Real(250.0)),
        ("initial_temperature", Value::Real(400.0)),
        ("emissivity", Value::Real(0.5)),
        ("knudsen", Value::Real(1e-3)),
    ];
    check_initialization_values(&EXPORTS, DEFAULTS, &probes);
    check_initialization_values(
        &EXPORTS,
        &continuum(),
        &[("gas", Value::String("earth".into()))],
    );
    check_initialization_values(&EXPORTS, &shielded(), &probes[..3]);
}

#[test]
fn inputs_set_during_initialization_are_taken_and_checked_at_exit() {
    // OMSimulator's order: a value a master sets in Initialization Mode (here one not valid
    // yet) is accepted by fmi2SetReal; only what is still invalid at exit is refused.
    let fmu = Fmu::instantiate();
    assert_eq!(fmu.setup(0.0, 10.0), OK);
    assert_eq!(fmu.enter(), OK);
    assert_eq!(fmu.set_real(vr::TEMPERATURE, 0.0), OK);
    take_log();
    assert_eq!(fmu.try_real(vr::HEAT_FLUX).0, ERROR);
    assert_logged(&["fmi2GetReal", "'temperature'", "got 0"]);
    assert_eq!(fmu.set_real(vr::TEMPERATURE, 193.9), OK);
    assert!(fmu.real(vr::HEAT_FLUX) > 9000.0);
    assert_eq!(fmu.set_real(vr::KNUDSEN, 0.0), OK);
    assert_eq!(fmu.exit(), ERROR);
    assert_logged(&["fmi2ExitInitializationMode", "'knudsen'"]);
}

#[test]
fn the_default_inputs_are_the_peak_heating_of_the_venus_entry() {
    // 1/2 rho v^3 (free molecular, full accommodation) = 9.58 kW/m2, the mission's peak; the
    // bare chip heats from 300 K towards the radiative equilibrium of both faces,
    // q = 2 eps sigma (T^4 - T_gas^4).
    let fmu = Fmu::instantiate();
    assert_eq!(fmu.setup(0.0, 100.0), OK);
    assert_eq!(fmu.enter(), OK);
    assert_eq!(fmu.exit(), OK);
    let (rho, v, tg) = (
        fmu.real(vr::DENSITY),
        fmu.real(vr::VELOCITY),
        fmu.real(vr::TEMPERATURE),
    );
    let q = 0.5 * rho * v * v * v;
    assert!((fmu.real(vr::HEAT_FLUX) / q - 1.0).abs() < 1e-12);
    assert!((q / 9578.6 - 1.0).abs() < 1e-4, "q = {q}");
    let eq = (q / (2.0 * 0.8 * aem_thermal::STEFAN_BOLTZMANN) + tg.powi(4)).powf(0.25);
    let mut t = 0.0;
    while t < 100.0 - 1e-9 {
        assert_eq!(fmu.step(t, 0.1), OK);
        t += 0.1;
    }
    let tc = fmu.real(vr::CHIP_TEMPERATURE);
    assert!(
        (tc / eq - 1.0).abs() < 1e-6,
        "chip {tc} K, equilibrium {eq} K"
    );
    assert!(eq > 560.0 && eq < 580.0, "{eq}");
}

#[test]
fn declared_ranges_are_the_validation() {
    // aerogel_thickness: 0 (a bare chip) or >= 1e-6 m, a gap the XML's min cannot express.
    let mut relational = vec![
        "initial_temperature",
        "melting_temperature",
        "aerogel_thickness",
    ];
    // Refused for the built-in gases (they have their own constants).
    relational.extend(CUSTOM_GAS);
    check_declared_ranges(&EXPORTS, &[DEFAULTS, &shielded()], &relational);
    check_declared_ranges(
        &EXPORTS,
        &[&custom_co2()],
        &[
            "initial_temperature",
            "melting_temperature",
            "gas_heat_capacity_ratio",
            "aerogel_thickness",
        ],
    );
}

#[test]
fn model_structure_dependencies_are_sound() {
    let mut probes = vec![
        ("gas", Value::String("earth".into())),
        ("sink_mode", Value::String("fixed".into())),
    ];
    probes.extend(environment_probes());
    let mut sunlit_shield = sunlit();
    sunlit_shield.extend(shielded());
    for config in [DEFAULTS.to_vec(), shielded(), continuum(), sunlit_shield] {
        check_dependencies(&EXPORTS, &config, &probes, &CUSTOM_GAS, 0.1);
    }
    let mut custom = continuum();
    custom.extend(custom_co2());
    check_dependencies(&EXPORTS, &custom, &[], &[], 0.1);
}

/// Chip temperature after `n` steps of `h` from 0 with the density rising as
/// rho0 exp(t / tau) (1 + 0.3 sin(t / 4 s)): the inputs set at each communication point, with
/// their exact derivative when `derivatives`.
fn wavy_heating(h: f64, n: usize, derivatives: bool) -> f64 {
    let (rho0, tau) = (2e-8, 20.0);
    let rho = |t: f64| rho0 * (t / tau).exp() * (1.0 + 0.3 * (t / 4.0).sin());
    let drho = |t: f64| {
        rho0 * (t / tau).exp() * ((1.0 + 0.3 * (t / 4.0).sin()) / tau + 0.3 / 4.0 * (t / 4.0).cos())
    };
    let fmu = Fmu::instantiate();
    assert_eq!(fmu.setup(0.0, 1e3), OK);
    assert_eq!(fmu.enter(), OK);
    assert_eq!(fmu.set_real(vr::DENSITY, rho(0.0)), OK);
    assert_eq!(fmu.set_real(vr::RTOL, 1e-10), OK);
    assert_eq!(fmu.exit(), OK);
    for i in 0..n {
        let t = i as f64 * h;
        assert_eq!(fmu.set_real(vr::DENSITY, rho(t)), OK);
        if derivatives {
            assert_eq!(fmu.set_input_derivative(vr::DENSITY, 1, drho(t)), OK);
        }
        assert_eq!(fmu.step(t, h), OK);
    }
    fmu.real(vr::CHIP_TEMPERATURE)
}

#[test]
fn input_derivatives_make_the_coupling_second_order() {
    // A density growing and oscillating drives the chip (time constant ~1 s) over 40 s; the
    // reference is the extrapolated run with 1/64 s steps. Holding the inputs errs as h,
    // extrapolating them with their derivative as h^2.
    let reference = wavy_heating(1.0 / 64.0, 64 * 40, true);
    let err = |h: f64, d: bool| (wavy_heating(h, (40.0 / h).round() as usize, d) - reference).abs();
    let (z1, z2, z4) = (err(0.5, false), err(1.0, false), err(2.0, false));
    let (f1, f2, f4) = (err(0.5, true), err(1.0, true), err(2.0, true));
    for (z, f, h) in [(z1, f1, 0.5), (z2, f2, 1.0), (z4, f4, 2.0)] {
        assert!(
            f < z / 3.0,
            "h = {h} s: zero-order hold {z} K, first order {f} K"
        );
    }
    let (order_z, order_f) = ((z4 / z1).log2() / 2.0, (f4 / f1).log2() / 2.0);
    assert!(
        (order_z - 1.0).abs() < 0.3,
        "zero-order hold order {order_z} ({z1} {z2} {z4})"
    );
    assert!(
        order_f > 1.6,
        "first-order extrapolation order {order_f} ({f1} {f2} {f4})"
    );
}

#[test]
fn input_derivatives_hold_for_one_step_and_are_checked() {
    let fmu = Fmu::instantiate();
    assert_eq!(fmu.setup(0.0, 10.0), OK);
    assert_eq!(fmu.enter(), OK);
    assert_eq!(fmu.exit(), OK);
    take_log();
    assert_eq!(fmu.set_input_derivative(vr::HEAT_FLUX, 1, 1.0), ERROR);
    assert_logged(&["heat_flux", "not a continuous input"]);
    assert_eq!(fmu.set_input_derivative(vr::DENSITY, 0, 1.0), ERROR);
    assert_logged(&["order must be >= 1"]);
    assert_eq!(fmu.set_input_derivative(vr::DENSITY, 1, f64::NAN), ERROR);
    // A second derivative is ignored with a warning.
    let fmu = Fmu::instantiate();
    fmu.init();
    assert_eq!(fmu.set_input_derivative(vr::DENSITY, 2, 1.0), WARNING);
    // Over a step the density follows rho exp(t / 10 s): at its end the flux is that of
    // rho e^0.1, and the heat load is the integral of 1/2 rho(t) v^3 (10 (e^0.1 - 1) rho v^3 / 2).
    // The next step without a derivative holds the value set again.
    let rho = fmu.real(vr::DENSITY);
    let v = fmu.real(vr::VELOCITY);
    assert_eq!(fmu.set_input_derivative(vr::DENSITY, 1, rho / 10.0), OK);
    assert_eq!(fmu.step(0.0, 1.0), OK);
    let end = rho * (0.1f64).exp();
    assert!((fmu.real(vr::HEAT_FLUX) / (0.5 * end * v * v * v) - 1.0).abs() < 1e-12);
    let load = 0.5 * v * v * v * rho * 10.0 * ((0.1f64).exp() - 1.0);
    assert!(
        (fmu.real(vr::HEAT_LOAD) / load - 1.0).abs() < 1e-9,
        "{} {load}",
        fmu.real(vr::HEAT_LOAD)
    );
    assert_eq!(fmu.set_real(vr::DENSITY, rho), OK);
    assert_eq!(fmu.step(1.0, 1.0), OK);
    assert!((fmu.real(vr::HEAT_FLUX) / (0.5 * rho * v * v * v) - 1.0).abs() < 1e-12);
}

#[test]
fn the_state_of_every_parameter_is_restored() {
    // Each custom-gas constant is perturbed from CO2's (the built-in gases refuse them); the
    // aerogel acts on a shielded chip only, sink_temperature with a fixed sink, and the chip
    // melts within the run only if the melting point is low.
    let co2 = custom_co2();
    let shield = shielded();
    let fixed_sink = [("sink_mode", Value::String("fixed".into()))];
    let low_melting = [("melting_temperature", Value::Real(500.0))];
    // The sun's absorptivity and angle act only in sunlight; the pressure model on a shield.
    let sun = sunlit();
    let aerogel = [
        "aerogel_nodes",
        "aerogel_density",
        "aerogel_specific_heat",
        "aerogel_conductivity",
        "aerogel_extinction",
        "aerogel_thickness",
    ];
    let mut along: Vec<(&str, Config)> = CUSTOM_GAS.iter().map(|n| (*n, &co2[..])).collect();
    along.extend(aerogel.iter().map(|n| (*n, &shield[..])));
    along.push(("sink_temperature", &fixed_sink));
    along.push(("melting_temperature", &low_melting));
    along.push(("solar_absorptivity", &sun));
    along.push(("solar_zenith_angle", &sun));
    along.push(("aerogel_conductivity_model", &shield));
    // Transitional flow (Kn = 1), where both limits, their bridge and the convective
    // correlation act: 17.6 kW/m2 heat the bare chip to about 350 K when the state is taken
    // (0.15 s), over temperature_limit at 0.3 s and the low melting point at 0.75 s.
    let transitional = [
        ("density", Value::Real(1e-4)),
        ("velocity", Value::Real(1000.0)),
        ("temperature", Value::Real(200.0)),
        ("pressure", Value::Real(5.0)),
        ("knudsen", Value::Real(1.0)),
    ];
    check_state_restore_per_parameter(
        &EXPORTS,
        &RestoreCheck {
            base: &transitional,
            probes: &[
                ("gas", Value::String("earth".into())),
                ("sink_mode", Value::String("fixed".into())),
                // far enough from 398.15 K that chip_over_limit switches in another step
                ("temperature_limit", Value::Real(420.0)),
                environment_probes()[0].clone(),
                environment_probes()[1].clone(),
            ],
            along: &along,
            unprobed: &[],
            steps_before: 3,
            steps_after: 30,
            step: 0.05,
            min_effective: 0.8,
        },
    );
}
