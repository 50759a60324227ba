//! What any FMI master may do with ChipSatPower: initial values in Initialization Mode,
//! declared ranges equal to the validation, sound `ModelStructure` dependencies, the default
//! experiment, and input derivatives (`canInterpolateInputs`).

mod common;
use aem_chipsat_power::vr;
use aem_fmu_testkit::interop::{
    check_declared_ranges, check_dependencies, check_initialization_values, Value,
};
use common::*;

const DEFAULTS: &[(&str, Value)] = &[];

fn payload_on() -> Vec<(&'static str, Value)> {
    vec![
        ("payload_enable", Value::Boolean(true)),
        ("harvest_power", Value::Real(1e-3)),
        ("capacitance_temp_coeff", Value::Real(-2e-3)),
        ("esr_temp_coeff", Value::Real(5e-3)),
        ("chip_temperature", Value::Real(350.0)),
    ]
}

#[test]
fn initialization_mode_equals_exit_and_follows_sets() {
    let probes = [
        ("initial_voltage", Value::Real(2.5)),
        ("payload_enable", Value::Boolean(true)),
        ("chip_temperature", Value::Real(320.0)),
        ("area", Value::Real(2e-4)),
    ];
    check_initialization_values(&EXPORTS, DEFAULTS, &probes[..2]);
    check_initialization_values(&EXPORTS, &payload_on(), &probes[2..]);
}

#[test]
fn declared_ranges_are_the_validation() {
    let relational = [
        "initial_voltage",
        "min_voltage",
        "max_voltage",
        "restart_voltage",
    ];
    check_declared_ranges(&EXPORTS, &[DEFAULTS], &relational);
}

#[test]
fn model_structure_dependencies_are_sound() {
    for config in [DEFAULTS.to_vec(), payload_on()] {
        // initial_voltage may not exceed max_voltage (2.7 V): perturbed downwards.
        check_dependencies(
            &EXPORTS,
            &config,
            &[("initial_voltage", Value::Real(2.6))],
            &[],
            0.01,
        );
    }
}

#[test]
fn the_default_experiment_reaches_the_brown_out() {
    // 1/2 C (V0^2 - Vmin^2) / P with the sleeping MCU's 5 uW (ESR and leakage make it a
    // little earlier): about 31 s, inside the default 60 s.
    let fmu = Fmu::instantiate();
    fmu.init();
    let c = 0.805 * 1e-4;
    let ideal = 0.5 * c * (2.7f64.powi(2) - 1.8f64.powi(2)) / 5e-6;
    let mut t = 0.0;
    for i in 0..600 {
        assert_eq!(fmu.step(t, 0.1), OK);
        t = (i + 1) as f64 * 0.1;
    }
    assert!(fmu.boolean(vr::BROWNOUT));
    let tb = fmu.real(vr::BROWNOUT_TIME);
    assert!(
        tb > 0.9 * ideal && tb <= ideal,
        "brown-out at {tb} s, ideal {ideal} s"
    );
}

#[test]
fn a_chip_temperature_derivative_is_used_over_the_step() {
    // With a capacitance that falls with temperature, the derating energy after one step
    // depends on the chip temperature inside the step: a derivative changes it, and a
    // second step without one holds the value again.
    let run = |slope: Option<f64>| {
        let fmu = Fmu::instantiate();
        assert_eq!(fmu.setup(0.0, 10.0), OK);
        assert_eq!(fmu.enter(), OK);
        assert_eq!(fmu.set_real(vr::CAPACITANCE_TEMP_COEFF, -2e-3), OK);
        assert_eq!(fmu.exit(), OK);
        if let Some(d) = slope {
            assert_eq!(fmu.set_input_derivative(vr::CHIP_TEMPERATURE, 1, d), OK);
        }
        assert_eq!(fmu.step(0.0, 1.0), OK);
        fmu.real(vr::CAPACITANCE)
    };
    let (held, rising) = (run(None), run(Some(10.0)));
    // C at the step's midpoint temperature, 298.15 + 5 K: C0 (1 - 2e-3 * 5).
    let c0 = 0.805 * 1e-4;
    assert!((held / c0 - 1.0).abs() < 1e-12, "{held}");
    assert!(
        (rising / (c0 * (1.0 - 2e-3 * 5.0)) - 1.0).abs() < 1e-3,
        "{rising}"
    );
}
