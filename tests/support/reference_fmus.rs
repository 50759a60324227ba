//! The Modelica Reference FMUs (FMI 2.0, Model Exchange and Co-Simulation from one source),
//! vendored in `tests/reference-fmus/` and built here with the C compiler (`$CC`, else `cc`):
//! independent test subjects for the master, written by others than this project.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Mutex;

/// The vendored sources.
fn sources() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/reference-fmus")
}

/// `tests/reference-fmus/<model>/<file>`.
#[allow(dead_code)]
pub fn source_file(model: &str, file: &str) -> PathBuf {
    sources().join(model).join(file)
}

/// Built FMUs of this test process, by name.
static BUILT: Mutex<Vec<(String, PathBuf)>> = Mutex::new(Vec::new());

/// `<model>.fmu` built from the vendored sources (once per test process), with its
/// `FMI2.xml` as modelDescription.xml; `cs_only` removes the `<ModelExchange>` element (a
/// Co-Simulation-only variant named `<model>CS.fmu`).
fn build(model: &str, cs_only: bool) -> PathBuf {
    let key = format!("{model}{}", if cs_only { "CS" } else { "" });
    let mut built = BUILT.lock().unwrap_or_else(|e| e.into_inner());
    if let Some((_, p)) = built.iter().find(|(k, _)| *k == key) {
        return p.clone();
    }
    let src = sources();
    // One folder for every test process: each builds under names of its own and renames
    // the finished FMU into place (atomic), so concurrent test binaries never see half a file.
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("reference-fmus");
    std::fs::create_dir_all(&out).unwrap();
    let pid = std::process::id();
    let so = out.join(format!("{key}.{pid}.so"));
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let status = Command::new(&cc)
        .args(["-shared", "-fPIC", "-O2", "-fvisibility=hidden"])
        .args(["-DFMI_VERSION=2", "-DDISABLE_PREFIX"])
        .arg(format!("-I{}", src.join("include").display()))
        .arg(format!("-I{}", src.join(model).display()))
        .arg(src.join(model).join("model.c"))
        .arg(src.join("src/fmi2Functions.c"))
        .arg(src.join("src/cosimulation.c"))
        .arg("-o")
        .arg(&so)
        .arg("-lm")
        .status()
        .unwrap_or_else(|e| panic!("cannot run the C compiler {cc}: {e}"));
    assert!(
        status.success(),
        "{cc} failed to build the Reference FMU {model}"
    );
    let mut xml = std::fs::read_to_string(src.join(model).join("FMI2.xml")).unwrap();
    if cs_only {
        let (a, b) = (
            xml.find("<ModelExchange").unwrap(),
            xml.find("</ModelExchange>").unwrap() + "</ModelExchange>".len(),
        );
        xml.replace_range(a..b, "");
    }
    let fmu = out.join(format!("{key}.fmu"));
    let partial = out.join(format!("{key}.{pid}.fmu.part"));
    aem_fmu::package_fmu(&xml, &so, model, "", &partial).unwrap();
    std::fs::rename(&partial, &fmu).unwrap();
    std::fs::remove_file(&so).unwrap();
    built.push((key, fmu.clone()));
    fmu
}

/// The Reference FMU `model` (ME and CS).
pub fn reference_fmu(model: &str) -> PathBuf {
    build(model, false)
}

/// The Reference FMU `model` without its `<ModelExchange>` element: Co-Simulation only.
#[allow(dead_code)]
pub fn reference_fmu_cs_only(model: &str) -> PathBuf {
    build(model, true)
}
