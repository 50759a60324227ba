//! ChipSatThermal under a hostile master (issue #14): finite inputs that give an infinite heat
//! flux are refused naming the input, and refused sets change nothing.

mod common;
use aem_chipsat_thermal::vr;
use aem_fmu_testkit::interop::{check_refused_sets_change_nothing, Value};
use common::*;

const HUGE_SPEED: &str = "input 'velocity' 1e200 with density = 1 gives a heat flux of inf W/m2";

#[test]
fn a_speed_that_gives_an_infinite_heat_flux_is_refused_at_initialization() {
    let fmu = Fmu::instantiate();
    assert_eq!(fmu.setup(0.0, 10.0), OK);
    assert_eq!(fmu.enter(), OK);
    assert_eq!(fmu.set_real(vr::DENSITY, 1.0), OK);
    assert_eq!(fmu.set_real(vr::VELOCITY, 1e200), OK);
    take_log();
    // not a NaN or inf output: an error naming the input, in a get and at the exit
    assert_eq!(fmu.try_real(vr::HEAT_FLUX).0, ERROR);
    assert_logged(&[
        "fmi2GetReal: cannot compute the initial values: ",
        HUGE_SPEED,
    ]);
    assert_eq!(fmu.exit(), ERROR);
    assert_logged(&["fmi2ExitInitializationMode: ", HUGE_SPEED]);
}

#[test]
fn a_speed_that_gives_an_infinite_heat_flux_is_refused_in_step_mode_and_changes_nothing() {
    let fmu = Fmu::instantiate();
    assert_eq!(fmu.setup(0.0, 10.0), OK);
    assert_eq!(fmu.enter(), OK);
    assert_eq!(fmu.set_real(vr::DENSITY, 1.0), OK);
    assert_eq!(fmu.exit(), OK);
    let flux = fmu.real(vr::HEAT_FLUX);
    assert_eq!(fmu.set_real(vr::VELOCITY, 1e200), ERROR);
    assert_logged(&["fmi2SetReal: ", HUGE_SPEED, "(the call changed nothing)"]);
    assert_eq!(fmu.real(vr::HEAT_FLUX).to_bits(), flux.to_bits());
    assert_eq!(fmu.step(0.0, 0.1), OK);
    assert!(fmu.real(vr::CHIP_TEMPERATURE).is_finite());
}

#[test]
fn refused_sets_change_nothing() {
    check_refused_sets_change_nothing(
        &EXPORTS,
        &[],
        &[
            ("knudsen", Value::Real(0.0)),
            ("temperature", Value::Real(0.0)),
            ("velocity", Value::Real(1e200)),
        ],
        0.1,
    );
}
