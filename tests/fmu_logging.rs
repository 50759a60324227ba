//! The FMUs' log messages as a ctypes master (FMPy) receives them: the componentEnvironment
//! the master gave, a category declared in the model description, and the message text itself
//! (tests/python/logger_check.py).

use std::process::Command;

use aem::system::fmu_dir;

fn check(id: &str, param: &str, bad: &str, expected: &str) {
    let fmu = fmu_dir().join(format!("{id}.fmu"));
    assert!(
        fmu.is_file(),
        "{} missing: run `cargo xtask fmu` (run-tests.sh does)",
        fmu.display()
    );
    aem_fmu_testkit::assert_fresh(&fmu);
    let Some(py) = aem_fmu_testkit::python_with(&["fmpy"]) else {
        return;
    };
    let o = Command::new(&py)
        .arg(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/python/logger_check.py"
        ))
        .arg(&fmu)
        .args([param, bad, expected])
        .output()
        .unwrap();
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(o.status.success() && text.starts_with("OK"), "{id}: {text}");
}

#[test]
fn entry_errors_reach_a_python_logger_with_their_text() {
    // 0 is inside the declared range [0, inf) but not a valid thickness (> 0).
    check("ChipSatEntry", "thickness", "0", "thickness");
}

#[test]
fn thermal_errors_reach_a_python_logger_with_their_text() {
    check("ChipSatThermal", "chip_thickness", "0", "chip_thickness");
}
