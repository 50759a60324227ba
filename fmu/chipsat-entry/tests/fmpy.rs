//! The packaged FMU (`cargo xtask fmu`) checked with FMPy: `fmpy validate` reports no
//! problems, and `simulate_fmu` of the default experiment shows the entry pulse's peak load
//! (tests/simulate.py). See `aem_fmu_testkit::fmpy_check` for where the FMU and Python are
//! looked up. (The whole descent against the library under FMPy: the workspace's
//! tests/entry_fmu.rs.)

#[test]
fn fmpy_validates_and_simulates_packaged_fmu() {
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/simulate.py");
    aem_fmu_testkit::fmpy_check(
        "ChipSatEntry",
        &aem_fmu::guid(&aem_chipsat_entry::INFO),
        std::path::Path::new(script),
    );
}

/// Model Exchange: FMPy's CVODE run of the packaged FMU reproduces its Co-Simulation run over
/// the whole descent (tests/model_exchange.py: metrics to 1e-5, event times to 1e-6 relative).
#[test]
fn fmpy_model_exchange_matches_co_simulation() {
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/model_exchange.py");
    aem_fmu_testkit::fmpy_check(
        "ChipSatEntry",
        &aem_fmu::guid(&aem_chipsat_entry::INFO),
        std::path::Path::new(script),
    );
}
