//! The checked-in modelDescription.xml equals the generated one; the table is
//! valid; the start values are the physics defaults.

use aem_chipsat_power::{config, ChipSatPower, INFO, NAMES};
use aem_fmu::Values;
use aem_power::PowerConfig;

#[test]
fn checked_in_model_description_is_up_to_date() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/modelDescription.xml");
    aem_fmu::check_model_description_file::<ChipSatPower>(path).unwrap();
}

#[test]
fn table_is_valid() {
    INFO.validate().unwrap();
}

#[test]
fn start_values_are_the_physics_defaults() {
    let store = Values::new(&INFO);
    assert_eq!(config::read(&store).unwrap(), PowerConfig::default());
}

#[test]
fn every_renamed_field_is_an_fmu_variable() {
    aem_fmu_testkit::check_names(&INFO, &NAMES);
}

#[test]
fn guid_is_pinned() {
    aem_fmu_testkit::assert_guid_pinned(
        &aem_chipsat_power::INFO,
        "{a39b51ce-6c10-2670-9f6d-0327ade2b9c0}",
    );
}
