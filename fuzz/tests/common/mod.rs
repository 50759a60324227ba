//! Shared by the fuzz tests: options for a fixed budget, the packaged FMUs, and the bad test
//! FMU packaged from `fuzz/badfmu`.

#![allow(dead_code)]

use aem_fuzz::Options;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

pub fn options(fmu: PathBuf, seed: u64, cases: u64, pins: &[&str]) -> Options {
    Options {
        exe: PathBuf::from(env!("CARGO_BIN_EXE_aem-fuzz")),
        fmu,
        seed,
        cases: Some(cases),
        seconds: None,
        pins: pins.iter().map(|s| s.to_string()).collect(),
        max_calls: 200,
        out: None,
        verbose: false,
    }
}

pub fn target_dir() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../target"))
}

/// `target/fmu/NAME.fmu`, which `cargo xtask fmu` (run-tests.sh) writes, or
/// `$AEM_FUZZ_FMU_DIR/NAME.fmu` (FMUs built elsewhere, e.g. from another branch).
pub fn packaged(name: &str) -> PathBuf {
    let dir = std::env::var_os("AEM_FUZZ_FMU_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| target_dir().join("fmu"));
    let p = dir.join(format!("{name}.fmu"));
    assert!(
        p.exists(),
        "{} is missing: run `cargo xtask fmu` first",
        p.display()
    );
    p
}

/// `BadFmu.fmu`: `fuzz/badfmu` built as a cdylib and packaged with its model description.
pub fn bad_fmu() -> PathBuf {
    static FMU: OnceLock<PathBuf> = OnceLock::new();
    FMU.get_or_init(|| {
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
        let status = std::process::Command::new(cargo)
            .args(["build", "--release", "--quiet", "-p", "aem-fuzz-badfmu"])
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .status()
            .expect("run cargo build");
        assert!(status.success(), "cargo build -p aem-fuzz-badfmu failed");
        let so = target_dir().join("release/libaem_fuzz_badfmu.so");
        let md = Path::new(env!("CARGO_MANIFEST_DIR")).join("badfmu/modelDescription.xml");
        let out = target_dir().join("fuzz-test/BadFmu.fmu");
        std::fs::create_dir_all(out.parent().unwrap()).unwrap();
        let mut zip = zip::ZipWriter::new(std::fs::File::create(&out).unwrap());
        let opts = zip::write::SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Stored);
        zip.start_file("modelDescription.xml", opts).unwrap();
        zip.write_all(&std::fs::read(md).unwrap()).unwrap();
        zip.start_file("binaries/linux64/BadFmu.so", opts).unwrap();
        zip.write_all(&std::fs::read(&so).unwrap()).unwrap();
        zip.finish().unwrap();
        out
    })
    .clone()
}
