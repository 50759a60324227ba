//! The in-process harness of the shared test kit (aem-fmu-testkit) for this crate.
aem_fmu_testkit::harness!(aem_chipsat_entry);
