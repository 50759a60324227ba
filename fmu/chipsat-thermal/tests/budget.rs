//! ChipSatThermal's declared ranges are ranges it integrates, and every doStep returns after
//! bounded work (issue #14, items 1 and 9).

mod common;
use aem_chipsat_thermal::vr;
use common::*;

/// The reproducers (300 nodes, rtol 1e-20, a 1e-20 m shield) are refused with a
/// message instead of a 0.1 s step that ran for more than 15 s.
#[test]
fn what_the_integrator_cannot_handle_is_refused() {
    let fmu = Fmu::instantiate();
    assert_eq!(fmu.setup(0.0, 10.0), OK);
    assert_eq!(fmu.enter(), OK);
    take_log();
    assert_eq!(fmu.set_integer(vr::AEROGEL_NODES, 300), ERROR);
    assert_logged(&[
        "fmi2SetInteger: ",
        "aerogel_nodes",
        "= 300 is outside [1, 50]",
    ]);
    assert_eq!(fmu.set_real(vr::RTOL, 1e-20), ERROR);
    assert_logged(&["fmi2SetReal: ", "rtol", "= 1e-20 is outside [1e-12, 0.1]"]);
    assert_eq!(fmu.set_real(vr::AEROGEL_THICKNESS, 1e-20), OK);
    assert_eq!(fmu.exit(), ERROR);
    assert_logged(&[
        "fmi2ExitInitializationMode: ",
        "parameter 'aerogel_thickness' must be 0 (a bare chip) or >= 1e-6 (a shield thinner than a micrometre is not a continuum), got 0.00000000000000000001",
    ]);
}

/// The finest, thinnest shield at the tightest tolerance takes a 0.1 s step at peak heating.
#[test]
fn the_corners_of_the_declared_ranges_step() {
    let fmu = Fmu::instantiate();
    assert_eq!(fmu.setup(0.0, 10.0), OK);
    assert_eq!(fmu.enter(), OK);
    assert_eq!(fmu.set_integer(vr::AEROGEL_NODES, 50), OK);
    assert_eq!(fmu.set_real(vr::AEROGEL_THICKNESS, 1e-6), OK);
    assert_eq!(fmu.set_real(vr::RTOL, 1e-12), OK);
    assert_eq!(fmu.set_real(vr::DENSITY, 3.6e-5), OK);
    assert_eq!(fmu.set_real(vr::VELOCITY, 7000.0), OK);
    assert_eq!(fmu.set_real(vr::TEMPERATURE, 3000.0), OK);
    assert_eq!(fmu.exit(), OK);
    assert_eq!(fmu.step(0.0, 0.1), OK);
    assert!(fmu.real(vr::CHIP_TEMPERATURE) > 3000.0);
}

/// doStep(0, 1e15) and doStep(0, 1e12) behave alike (the smallest internal step no longer
/// scales with the communication step): both reach the radiative equilibrium; a step to
/// DBL_MAX is fmi2Error at once, and a state taken before restores.
#[test]
fn huge_communication_steps_return_consistently() {
    let equilibrium = |h: f64| {
        let fmu = Fmu::instantiate();
        assert_eq!(fmu.setup(0.0, f64::MAX), OK);
        assert_eq!(fmu.enter(), OK);
        assert_eq!(fmu.set_real(vr::DENSITY, 3.6e-5), OK);
        assert_eq!(fmu.set_real(vr::VELOCITY, 7000.0), OK);
        assert_eq!(fmu.exit(), OK);
        assert_eq!(fmu.step(0.0, h), OK, "{:#?}", take_log());
        fmu.real(vr::CHIP_TEMPERATURE)
    };
    let (a, b) = (equilibrium(1e12), equilibrium(1e15));
    assert!((a - b).abs() <= 1e-9 * a, "{a} vs {b}");
    let fmu = Fmu::instantiate();
    assert_eq!(fmu.setup(0.0, f64::MAX), OK);
    fmu.init();
    let s0 = fmu.get_state();
    take_log();
    assert_eq!(fmu.step(0.0, f64::MAX), ERROR);
    assert_logged(&[
        "fmi2DoStep: thermal integrator: Rosenbrock step at t = ",
        "the right-hand side failed",
    ]);
    assert_eq!(fmu.set_state(s0), OK);
    assert_eq!(fmu.step(0.0, 0.1), OK);
    fmu.free_state(s0);
}
