//! Both checked-in descriptions of ChipSatEntry (the crate's and the workspace's top-level
//! one, both written by `cargo xtask fmu`) equal the generated one; the table is valid; the
//! GUID is pinned.

use aem_chipsat_entry::{Entry, INFO};

#[test]
fn checked_in_model_descriptions_are_up_to_date() {
    for path in [
        concat!(env!("CARGO_MANIFEST_DIR"), "/modelDescription.xml"),
        concat!(env!("CARGO_MANIFEST_DIR"), "/../../modelDescription.xml"),
    ] {
        aem_fmu::check_model_description_file::<Entry>(path).unwrap();
    }
}

#[test]
fn table_is_valid() {
    INFO.validate().unwrap();
}

#[test]
fn guid_is_pinned() {
    aem_fmu_testkit::assert_guid_pinned(&INFO, "{7a51d08b-d1d4-f163-b709-6ae97faff506}");
}

#[test]
fn every_renamed_field_is_an_fmu_variable() {
    aem_fmu_testkit::check_names(&aem_chipsat_entry::INFO, &aem_chipsat_entry::NAMES);
}
