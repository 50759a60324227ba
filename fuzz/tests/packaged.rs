//! A short fixed budget per packaged FMU (target/fmu, written by `cargo xtask fmu`), with
//! fixed seeds: any finding fails, with its seed and call trace.
//!
//! On the FMUs of `main` before the export layer's hardening (branch `harden-layer`, issue #14)
//! every one of these fails (non-UTF-8 strings accepted, FMU states refused in the Error state,
//! infinite calculated parameters after fmi2OK, refused sets that change values); with it
//! (a9f8a7b) all four pass. `AEM_FUZZ_FMU_DIR=DIR` takes the FMUs from DIR instead.

mod common;

fn fixed_budget(name: &str) {
    let opts = common::options(common::packaged(name), 1, 40, &[]);
    let s = aem_fuzz::fuzz(&opts).unwrap();
    assert_eq!(s.cases, 40);
    assert!(
        s.findings.is_empty(),
        "{name}: {} findings in {} cases:\n{}",
        s.findings.len(),
        s.cases,
        s.findings.iter().map(|f| f.to_string()).collect::<String>()
    );
}

#[test]
fn chipsat_thermal_fixed_budget() {
    fixed_budget("ChipSatThermal");
}

#[test]
fn chipsat_power_fixed_budget() {
    fixed_budget("ChipSatPower");
}

#[test]
fn chipsat_entry_fixed_budget() {
    fixed_budget("ChipSatEntry");
}

#[test]
fn aem_dahlquist_fixed_budget() {
    fixed_budget("AemDahlquist");
}
