//! The checked-in modelDescription.xml equals the generated one; the table is
//! valid; the start values are the physics defaults.

use aem_chipsat_thermal::{config, ChipSatThermal, INFO, NAMES};
use aem_fmu::Values;
use aem_thermal::ThermalConfig;

#[test]
fn checked_in_model_description_is_up_to_date() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/modelDescription.xml");
    aem_fmu::check_model_description_file::<ChipSatThermal>(path).unwrap();
}

#[test]
fn table_is_valid() {
    INFO.validate().unwrap();
}

#[test]
fn start_values_are_the_physics_defaults() {
    let store = Values::new(&INFO);
    assert_eq!(config::read(&store).unwrap(), ThermalConfig::default());
    assert_eq!(
        store.real(aem_chipsat_thermal::vr::TEMPERATURE_LIMIT),
        398.15
    );
}

#[test]
fn every_renamed_field_is_an_fmu_variable() {
    aem_fmu_testkit::check_names(&INFO, &NAMES);
    // and every config field appears in the mapping (serde sees the field names)
    let json = serde_json::to_value(ThermalConfig::default()).unwrap();
    for field in json.as_object().unwrap().keys() {
        assert!(
            NAMES.iter().any(|(rust, _)| rust == field),
            "config field {field} has no FMU name"
        );
    }
}

#[test]
fn guid_is_pinned() {
    aem_fmu_testkit::assert_guid_pinned(
        &aem_chipsat_thermal::INFO,
        "{71af8566-6531-161e-4deb-89d410433b35}",
    );
}
