//! ChipSatPower's declared tolerances are ones it integrates, and a doStep returns after
//! bounded work (issue #14, item 1).

mod common;
use aem_chipsat_power::vr;
use common::*;

/// atol_charge = 1e12 made a 1 ms step run for more than 15 s: it is refused now, and the
/// loosest accepted tolerance steps.
#[test]
fn a_charge_tolerance_the_integrator_cannot_use_is_refused() {
    let fmu = Fmu::instantiate();
    assert_eq!(fmu.setup(0.0, 10.0), OK);
    assert_eq!(fmu.enter(), OK);
    take_log();
    assert_eq!(fmu.set_real(vr::ATOL_CHARGE, 1e12), ERROR);
    assert_logged(&[
        "fmi2SetReal: ",
        "atol_charge",
        "= 1000000000000 is outside [0, 1e-9]",
    ]);
    assert_eq!(fmu.set_real(vr::RTOL, 1e-20), ERROR);
    assert_logged(&["fmi2SetReal: ", "rtol", "is outside [1e-12, 0.1]"]);
    assert_eq!(fmu.set_real(vr::ATOL_CHARGE, 1e-9), OK);
    assert_eq!(fmu.exit(), OK);
    assert_eq!(fmu.step(0.0, 1e-3), OK);
    assert_eq!(fmu.step(1e-3, 600.0), OK);
}

/// Huge communication steps return and complete (the capacitor runs empty, then nothing
/// changes): 1e15 s and DBL_MAX alike, each from the same state.
#[test]
fn huge_communication_steps_complete() {
    let fmu = Fmu::instantiate();
    assert_eq!(fmu.setup(0.0, f64::MAX), OK);
    fmu.init();
    let s0 = fmu.get_state();
    for h in [1e15, f64::MAX] {
        assert_eq!(fmu.set_state(s0), OK);
        take_log();
        assert_eq!(fmu.step(0.0, h), OK, "h = {h}");
        assert_logged(&["ChipSatPower: brown-out at t = 29.50870201986"]);
        assert_eq!(fmu.real(vr::TIME), h);
    }
    fmu.free_state(s0);
}
