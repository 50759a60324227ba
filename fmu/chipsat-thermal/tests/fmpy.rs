//! The packaged FMU (`cargo xtask fmu`) checked with FMPy: `fmpy validate` reports no
//! problems, and `simulate_fmu` matches the analytic case (tests/simulate.py). See
//! `aem_fmu_testkit::fmpy_check` for where the FMU and Python are looked up.

#[test]
fn fmpy_validates_and_simulates_packaged_fmu() {
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/simulate.py");
    aem_fmu_testkit::fmpy_check(
        "ChipSatThermal",
        &aem_fmu::guid(&aem_chipsat_thermal::INFO),
        std::path::Path::new(script),
    );
}

/// Model Exchange (the bare chip): FMPy's CVODE run of the packaged FMU matches its
/// Co-Simulation run to 1e-6 relative (tests/model_exchange.py).
#[test]
fn fmpy_model_exchange_matches_co_simulation() {
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/model_exchange.py");
    aem_fmu_testkit::fmpy_check(
        "ChipSatThermal",
        &aem_fmu::guid(&aem_chipsat_thermal::INFO),
        std::path::Path::new(script),
    );
}
