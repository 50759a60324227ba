//! ChipSatPower under a hostile master (issue #14): extreme but finite parameters that give an
//! infinite stored energy are refused naming the parameter, and refused sets change nothing.

mod common;
use aem_chipsat_power::vr;
use aem_fmu_testkit::interop::{check_refused_sets_change_nothing, Value};
use common::*;

#[test]
fn an_areal_capacitance_of_dbl_max_is_refused_at_initialization() {
    let fmu = Fmu::instantiate();
    assert_eq!(fmu.setup(0.0, 10.0), OK);
    assert_eq!(fmu.enter(), OK);
    assert_eq!(fmu.set_real(vr::AREAL_CAPACITANCE, f64::MAX), OK);
    take_log();
    assert_eq!(fmu.exit(), ERROR);
    assert_logged(&[
        "fmi2ExitInitializationMode: ",
        "parameter 'areal_capacitance' with area = 0.0001 and max_voltage = 2.7 must give a finite capacitance > 0 and stored energy",
    ]);
}

#[test]
fn refused_sets_change_nothing() {
    check_refused_sets_change_nothing(
        &EXPORTS,
        &[],
        &[("chip_temperature", Value::Real(0.0))],
        0.1,
    );
}
