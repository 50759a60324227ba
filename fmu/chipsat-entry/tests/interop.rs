//! What any FMI master may do with ChipSatEntry (issue: interop with every master):
//! initial values in Initialization Mode, declared ranges equal to the validation, sound
//! `ModelStructure` dependencies, and `fmi2GetRealOutputDerivatives` against finite
//! differences of the outputs.

mod common;
use aem_chipsat_entry::vr;
use aem_fmu_testkit::interop::{
    check_declared_ranges, check_dependencies, check_initialization_values, Value,
};
use common::*;

const FIXED: &[(&str, Value)] = &[];

fn fixed_coefficients() -> Vec<(&'static str, Value)> {
    vec![("shape", Value::String("fixed_coefficients".into()))]
}

/// A start in the transitional regime (Kn between 0.1 and 10 at 105 km on Venus).
fn transitional() -> Vec<(&'static str, Value)> {
    vec![("h0", Value::Real(105e3)), ("v0", Value::Real(400.0))]
}

#[test]
fn initial_values_are_real_in_initialization_mode() {
    // The values OMSimulator reads before it exits initialization (the report).
    let fmu = Fmu::instantiate();
    assert_eq!(fmu.setup(0.0, 1000.0), OK);
    assert_eq!(fmu.enter(), OK);
    assert_eq!(fmu.real(vr::ALTITUDE), 150e3);
    assert_eq!(fmu.real(vr::VELOCITY), 7237.0);
    let (rho, t, p, kn) = (
        fmu.real(vr::DENSITY),
        fmu.real(vr::TEMPERATURE),
        fmu.real(vr::PRESSURE),
        fmu.real(vr::KNUDSEN),
    );
    // VIRA day side at 150 km (the built-in table): 9.94e-10 kg/m3, 246.5 K, 5.96e-5 Pa.
    assert!((rho / 9.94e-10 - 1.0).abs() < 5e-3, "density {rho}");
    assert!((t / 246.5 - 1.0).abs() < 5e-3, "temperature {t}");
    assert!((p / 5.96e-5 - 1.0).abs() < 5e-3, "pressure {p}");
    assert!(kn > 1e4, "knudsen {kn}");
    // 25 um x 1 cm silicon: 2330 * 25e-6 * 1e-4 kg.
    assert!((fmu.real(vr::VEHICLE_MASS) / (2330.0 * 25e-6 * 1e-4) - 1.0).abs() < 1e-12);
    assert_eq!(fmu.exit(), OK);
    assert_eq!(fmu.real(vr::DENSITY), rho);
}

#[test]
fn initialization_mode_equals_exit_and_follows_sets() {
    let probes = [
        ("h0", Value::Real(120e3)),
        ("thickness", Value::Real(100e-6)),
        ("density_scale", Value::Real(2.0)),
        ("planet", Value::String("earth".into())),
        ("upper_atmosphere", Value::String("night".into())),
        ("angle_of_attack", Value::Real(0.5)),
    ];
    check_initialization_values(&EXPORTS, FIXED, &probes);
    check_initialization_values(&EXPORTS, &transitional(), &probes[..3]);
}

#[test]
fn an_invalid_parameter_in_initialization_mode_is_an_error_naming_it() {
    let fmu = Fmu::instantiate();
    assert_eq!(fmu.setup(0.0, 10.0), OK);
    assert_eq!(fmu.enter(), OK);
    assert_eq!(fmu.set_string(vr::SHAPE, "sphere"), OK);
    take_log();
    assert_eq!(fmu.try_real(vr::ALTITUDE).0, ERROR);
    assert_logged(&["fmi2GetReal", "'shape'", "sphere"]);
    // Still in Initialization Mode: corrected, it computes.
    assert_eq!(fmu.set_string(vr::SHAPE, "flat_plate"), OK);
    assert_eq!(fmu.real(vr::ALTITUDE), 150e3);
    assert_eq!(fmu.exit(), OK);
}

#[test]
fn declared_ranges_are_the_validation() {
    let fixed = fixed_coefficients();
    // band_high must exceed band_low (and turbulence_high turbulence_low); h0 must not be
    // more than 3 scale heights above the atmosphere table's top
    // (aem_model::EXTRAPOLATION_LIMIT_SCALE_HEIGHTS).
    check_declared_ranges(
        &EXPORTS,
        &[FIXED, &fixed],
        &[
            "band_low",
            "band_high",
            "h0",
            "turbulence_low",
            "turbulence_high",
        ],
    );
}

#[test]
fn model_structure_dependencies_are_sound() {
    let probes = [
        ("planet", Value::String("earth".into())),
        ("upper_atmosphere", Value::String("night".into())),
        ("shape", Value::String("fixed_coefficients".into())),
        (
            "transitional_model",
            Value::String("sine_squared_bridge".into()),
        ),
    ];
    for config in [FIXED.to_vec(), fixed_coefficients(), transitional()] {
        check_dependencies(&EXPORTS, &config, &probes, &[], 1.0);
    }
}

/// The outputs with a time derivative, and a scale below which an error is absolute.
const RATES: [(u32, &str, f64); 15] = [
    (vr::ALTITUDE, "altitude", 1.0),
    (vr::VELOCITY, "velocity", 1e-3),
    (vr::FLIGHT_PATH_ANGLE, "flight_path_angle", 1e-6),
    (vr::DOWNRANGE, "downrange", 1.0),
    (vr::MACH, "mach", 1e-6),
    (vr::KNUDSEN, "knudsen", 1e-9),
    (vr::DRAG_COEFFICIENT, "drag_coefficient", 1e-6),
    (vr::LIFT_COEFFICIENT, "lift_coefficient", 1e-6),
    (vr::BALLISTIC_COEFFICIENT, "ballistic_coefficient", 1e-6),
    (vr::ACCELERATION_LOAD, "acceleration_load", 1e-6),
    (vr::DYNAMIC_PRESSURE, "dynamic_pressure", 1e-9),
    (vr::DENSITY, "density", 1e-18),
    (vr::TEMPERATURE, "temperature", 1e-6),
    (vr::PRESSURE, "pressure", 1e-12),
    (vr::TIME_IN_BAND, "time_in_band", 1e-9),
];

#[test]
fn output_derivatives_match_central_differences_of_the_outputs() {
    // Free molecular and rising load (150, 280 s), continuum (2000 s), the band (~21 h).
    let dt = 0.05;
    let mut checked = 0;
    for t in [150.0, 280.0, 2000.0, 76_000.0] {
        let fmu = Fmu::instantiate();
        assert_eq!(fmu.setup(0.0, 3e5), OK);
        assert_eq!(fmu.enter(), OK);
        assert_eq!(fmu.set_real(vr::RTOL, 1e-12), OK);
        assert_eq!(fmu.exit(), OK);
        assert_eq!(fmu.step(0.0, t - dt), OK);
        let before: Vec<f64> = RATES.iter().map(|r| fmu.real(r.0)).collect();
        assert_eq!(fmu.step(t - dt, dt), OK);
        let now: Vec<f64> = RATES.iter().map(|r| fmu.real(r.0)).collect();
        let rates: Vec<f64> = RATES
            .iter()
            .map(|r| {
                let (st, d) = fmu.output_derivative(r.0, 1);
                assert_eq!(st, OK, "{}: {:?}", r.1, take_log());
                d
            })
            .collect();
        assert_eq!(fmu.step(t, dt), OK);
        let after: Vec<f64> = RATES.iter().map(|r| fmu.real(r.0)).collect();
        for (i, (_, name, scale)) in RATES.iter().enumerate() {
            let fd = (after[i] - before[i]) / (2.0 * dt);
            let d = rates[i];
            let tol = 1e-5 * fd.abs().max(d.abs()) + 1e-9 * (now[i].abs() + scale);
            assert!(
                (d - fd).abs() <= tol,
                "t = {t} s: d({name})/dt = {d:e}, central difference {fd:e} (value {:e})",
                now[i]
            );
            checked += (fd != 0.0) as usize;
        }
        // The state's rates are the equations of motion at this point: dh/dt = -v sin(gamma).
        let (v, g) = (fmu.real(vr::VELOCITY), fmu.real(vr::FLIGHT_PATH_ANGLE));
        let dh = fmu.output_derivative(vr::ALTITUDE, 1).1;
        assert!(
            (dh + v * g.sin()).abs() <= 1e-6 * v,
            "t = {t}: dh/dt {dh}, -v sin(gamma) {}",
            -v * g.sin()
        );
    }
    assert!(checked > 40, "only {checked} non-zero rates were compared");
}

#[test]
fn output_derivative_calls_outside_the_capability_are_refused() {
    let fmu = Fmu::instantiate();
    assert_eq!(fmu.setup(0.0, 10.0), OK);
    assert_eq!(fmu.enter(), OK);
    take_log();
    // Not in Initialization Mode (the standard allows it from step mode on).
    assert_eq!(fmu.output_derivative(vr::ALTITUDE, 1).0, ERROR);
    assert_logged(&["fmi2GetRealOutputDerivatives", "illegal call sequence"]);
    assert_eq!(fmu.exit(), OK);
    assert_eq!(fmu.output_derivative(vr::ALTITUDE, 2).0, ERROR);
    assert_logged(&["order 2", "maxOutputDerivativeOrder"]);
    assert_eq!(fmu.output_derivative(vr::DENSITY_SCALE, 1).0, ERROR);
    assert_logged(&["density_scale", "not an output"]);
    // No input interpolation: canInterpolateInputs = false.
    assert_eq!(fmu.set_input_derivative(vr::DENSITY_SCALE, 1, 0.1), ERROR);
    assert_logged(&["fmi2SetRealInputDerivatives", "canInterpolateInputs"]);
}

#[test]
fn the_default_experiment_shows_the_peak_load_as_fmpy_samples_it() {
    // FMPy's Co-Simulation default: the output interval is the default stepSize, doubled
    // while it would give more than 1000 points; it steps and samples on that grid.
    let d = aem_chipsat_entry::INFO.default_experiment.unwrap();
    let (start, stop) = (d.start_time.unwrap(), d.stop_time.unwrap());
    let mut dt = d.step_size.unwrap();
    while (stop - start) / dt > 1000.0 {
        dt *= 2.0;
    }
    let fmu = Fmu::instantiate();
    assert_eq!(fmu.setup(start, stop), OK);
    assert_eq!(fmu.enter(), OK);
    assert_eq!(fmu.exit(), OK);
    let n = ((stop - start) / dt).round() as usize;
    let mut sampled = fmu.real(vr::ACCELERATION_LOAD);
    for k in 0..n {
        assert_eq!(fmu.step(start + k as f64 * dt, dt), OK);
        sampled = sampled.max(fmu.real(vr::ACCELERATION_LOAD));
    }
    // The true peak (located on the integrator's steps) is the 10.81 g of the README.
    let peak = fmu.real(vr::PEAK_ACCELERATION_LOAD);
    assert!((peak - 10.81).abs() < 0.01, "peak {peak}");
    assert!(
        sampled <= peak * (1.0 + 1e-9) && sampled > 0.98 * peak,
        "sampled {sampled}, peak {peak}"
    );
}
