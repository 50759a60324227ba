//! The checked-in modelDescription.xml must equal the generated one.

#[test]
fn checked_in_model_description_is_up_to_date() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/modelDescription.xml");
    aem_fmu::check_model_description_file::<aem_testmodel::Dahlquist>(path).unwrap();
}

#[test]
fn table_is_valid() {
    aem_testmodel::INFO.validate().unwrap();
}

#[test]
fn guid_is_pinned() {
    aem_fmu_testkit::assert_guid_pinned(
        &aem_testmodel::INFO,
        "{eba7bfb3-38ea-47a4-0613-d5680938459c}",
    );
}
