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
        "parameter 'areal_capacitance' with area = 1e-4 and max_voltage = 2.7 must give a finite capacitance >= 1e-18 F and stored energy",
    ]);
}

/// The fuzzer's case 7010836: area = 5e-324 m2 (a denormal, > 0) gave a denormal capacitance,
/// an infinite 1/C and a NaN derating_energy after an OK initialization. The capacitance must
/// be at least 1 aF.
#[test]
fn a_denormal_area_is_refused_at_initialization() {
    let fmu = Fmu::instantiate();
    assert_eq!(fmu.setup(0.0, 10.0), OK);
    assert_eq!(fmu.enter(), OK);
    assert_eq!(fmu.set_real(vr::AREA, 5e-324), OK);
    take_log();
    assert_eq!(fmu.exit(), ERROR);
    assert_logged(&[
        "fmi2ExitInitializationMode: ",
        "parameter 'areal_capacitance' with area = 5e-324 and max_voltage = 2.7 must give a finite capacitance >= 1e-18 F and stored energy, got 0.805 F/m2 (capacitance 5e-324 F",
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
