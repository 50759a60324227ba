//! ChipSatEntry under a hostile master (issue #14): extreme but finite dimensions that give a
//! zero mass are refused naming the parameter, and refused sets change nothing.

mod common;
use aem_chipsat_entry::vr;
use aem_fmu_testkit::interop::check_refused_sets_change_nothing;
use common::*;

#[test]
fn a_side_length_that_gives_a_zero_mass_is_refused_at_initialization() {
    let fmu = Fmu::instantiate();
    assert_eq!(fmu.setup(0.0, 1000.0), OK);
    assert_eq!(fmu.enter(), OK);
    assert_eq!(fmu.set_real(vr::SIDE_LENGTH, 1e-308), OK);
    take_log();
    assert_eq!(fmu.exit(), ERROR);
    assert_logged(&[
        "fmi2ExitInitializationMode: ",
        "side_length",
        "parameter 'side_length' must be such that the mass (0 kg) and the reference area (0 m2) are finite and > 0, got 0.000",
    ]);
}

#[test]
fn refused_sets_change_nothing() {
    // Entry's one input, density_scale, has no value inside its declared range [1e-30, 1e3] that
    // the model refuses: the declared range does all the refusing.
    check_refused_sets_change_nothing(&EXPORTS, &[], &[], 10.0);
}
