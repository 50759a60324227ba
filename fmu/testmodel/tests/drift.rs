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
        "{6be5011b-c80c-fc2b-71b5-432b501f46c9}",
    );
}
