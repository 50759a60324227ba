//! Package the test FMU from a release build and check it with FMPy:
//! `fmpy validate` and `simulate_fmu` against the analytic solution.
//!
//! Needs `$AEM_PYTHON` or `<workspace>/.venv/bin/python` with FMPy and numpy. Without it the
//! test is skipped with a message, unless `AEM_REQUIRE_FMPY=1` is set, then it fails
//! (`aem_fmu_testkit::python_with`).

use std::path::{Path, PathBuf};
use std::process::Command;

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .canonicalize()
        .unwrap()
}

/// Build the cdylib with exported symbols (a separate `cargo build -p`, so the
/// `no-export` feature xtask enables is not unified in) and package it.
fn package() -> PathBuf {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = Command::new(&cargo)
        .current_dir(workspace())
        .args([
            "build",
            "--release",
            "-p",
            "aem-testmodel",
            "--message-format=json",
        ])
        .output()
        .expect("run cargo build");
    assert!(
        out.status.success(),
        "cargo build failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let so = String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter(|l| l.contains("\"compiler-artifact\"") && l.contains("aem_testmodel"))
        .flat_map(|l| l.split('"').map(str::to_owned).collect::<Vec<_>>())
        .find(|s| s.ends_with("libaem_testmodel.so"))
        .map(PathBuf::from)
        .expect("cdylib path in cargo output");
    let dir = std::env::temp_dir().join(format!("aem-fmu-test-{}", std::process::id()));
    let fmu = dir.join("AemDahlquist.fmu");
    aem_fmu::package_fmu(
        &aem_fmu::model_description_xml::<aem_testmodel::Dahlquist>(),
        &so,
        "AemDahlquist",
        &aem_fmu::documentation_html(&aem_testmodel::INFO),
        &fmu,
    )
    .unwrap();
    fmu
}

#[test]
fn fmpy_validates_and_simulates_packaged_fmu() {
    let Some(py) = aem_fmu_testkit::python_with(&["fmpy", "numpy"]) else {
        return;
    };
    let fmu = package();
    let v = Command::new(&py)
        .args(["-m", "fmpy.cli", "validate"])
        .arg(&fmu)
        .output()
        .expect("run fmpy validate");
    let text = String::from_utf8_lossy(&v.stdout).to_string() + &String::from_utf8_lossy(&v.stderr);
    assert!(
        v.status.success() && text.contains("No problems found"),
        "fmpy validate: {text}"
    );
    let s = Command::new(&py)
        .arg(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/simulate.py"))
        .arg(&fmu)
        .output()
        .expect("run simulate.py");
    let text = String::from_utf8_lossy(&s.stdout).to_string() + &String::from_utf8_lossy(&s.stderr);
    assert!(
        s.status.success() && text.contains("OK"),
        "simulate.py: {text}"
    );
    let _ = std::fs::remove_dir_all(fmu.parent().unwrap());
}
