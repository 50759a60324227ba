//! The in-process harness of the shared test kit (aem-fmu-testkit) for this crate.
aem_fmu_testkit::harness!(aem_chipsat_entry);

pub mod descent;

/// A coarse exponential Mars atmosphere (a real table of the workspace).
#[allow(dead_code)]
pub const MARS_CSV: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../model/data/mars_exponential.csv"
);
