//! The packaged FMU (`cargo xtask fmu`) checked with FMPy: `fmpy validate` reports no
//! problems, `simulate_fmu` matches the analytic case (tests/simulate.py) and its Model Exchange
//! run matches its Co-Simulation run (tests/model_exchange.py). See
//! `aem_fmu_testkit::fmpy_check` for where the FMU and Python are looked up.

#[test]
fn fmpy_validates_and_simulates_packaged_fmu() {
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/simulate.py");
    aem_fmu_testkit::fmpy_check(
        "ChipSatPower",
        &aem_fmu::guid(&aem_chipsat_power::INFO),
        std::path::Path::new(script),
    );
}

/// Model Exchange: FMPy's CVODE run of the packaged FMU matches its Co-Simulation run on the
/// same inputs to 1e-6 relative (tests/model_exchange.py says why that tolerance).
#[test]
fn fmpy_model_exchange_matches_co_simulation() {
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/model_exchange.py");
    aem_fmu_testkit::fmpy_check(
        "ChipSatPower",
        &aem_fmu::guid(&aem_chipsat_power::INFO),
        std::path::Path::new(script),
    );
}
