//! The packaged `ChipSatEntry.fmu` (built by `cargo xtask fmu`) loaded through
//! the Rust `fmi` crate and FMPy, against the `aem-model` library: the packaged description
//! is the checked-in one, and the packaged FMU runs the library's descent end to end. The
//! FMU's behaviour through its C ABI (bad inputs, states, inputs, options) is tested
//! in-process in fmu/chipsat-entry/tests.
//!
//! The FMU is found in `$AEM_FMU_DIR`, else `$CARGO_TARGET_DIR/fmu`, else
//! `<workspace>/target/fmu`; a missing or stale FMU (another GUID, or a build id that is not
//! the sources') fails the tests (run `cargo xtask fmu`). The FMPy test needs `$AEM_PYTHON` or `.venv/bin/python`;
//! without it, it is skipped with a message, unless `AEM_REQUIRE_FMPY=1`.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::{Mutex, Once};

use aem_chipsat_entry::vr;
use aem_model::{Advance, EntryConfig, EntrySim};
use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common, InstanceCS};
use fmi::fmi2::{Fmi2Error, Fmi2Res};
use fmi::traits::FmiImport;

#[path = "../fmu/chipsat-entry/tests/common/descent.rs"]
mod descent;
use descent::{assert_rows_close, close, lib_row, names, IMPACT, TIME_TO_GROUND};

// ---------------------------------------------------------------- helpers

fn workspace() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn fmu_dir() -> PathBuf {
    if let Some(d) = std::env::var_os("AEM_FMU_DIR") {
        return PathBuf::from(d);
    }
    if let Some(d) = std::env::var_os("CARGO_TARGET_DIR") {
        let d = PathBuf::from(d);
        let d = if d.is_absolute() {
            d
        } else {
            workspace().join(d)
        };
        return d.join("fmu");
    }
    workspace().join("target/fmu")
}

fn fmu_path() -> PathBuf {
    let p = fmu_dir().join("ChipSatEntry.fmu");
    assert!(
        p.is_file(),
        "{} does not exist: run `cargo xtask fmu` first (or set AEM_FMU_DIR to the folder holding ChipSatEntry.fmu)",
        p.display()
    );
    p
}

fn import() -> Fmi2Import {
    let p = fmu_path();
    let imp: Fmi2Import =
        fmi::import::from_path(&p).unwrap_or_else(|e| panic!("cannot import {}: {e}", p.display()));
    let want = aem_fmu::guid(&aem_chipsat_entry::INFO);
    assert_eq!(
        imp.model_description().guid,
        want,
        "{} is stale (its GUID does not match this build's variable table): run `cargo xtask fmu`",
        p.display()
    );
    // The same variable table built from other code: told by the build id.
    aem_fmu_testkit::assert_fresh(&p);
    imp
}

/// Captures the FMU's log messages (the fmi crate routes them through `log`
/// with target = instance name).
struct Capture;
static RECORDS: Mutex<Vec<(String, log::Level, String)>> = Mutex::new(Vec::new());

impl log::Log for Capture {
    fn enabled(&self, _: &log::Metadata) -> bool {
        true
    }
    fn log(&self, r: &log::Record) {
        RECORDS
            .lock()
            .unwrap()
            .push((r.target().to_owned(), r.level(), r.args().to_string()));
    }
    fn flush(&self) {}
}

fn install_logger() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        log::set_logger(&Capture).expect("no other logger");
        log::set_max_level(log::LevelFilter::Trace);
    });
}

fn messages(instance: &str) -> Vec<String> {
    RECORDS
        .lock()
        .unwrap()
        .iter()
        .filter(|(t, _, _)| t == instance)
        .map(|(_, _, m)| m.clone())
        .collect()
}

fn assert_logged(instance: &str, all_of: &[&str]) {
    let messages = messages(instance);
    assert!(
        messages
            .iter()
            .any(|m| all_of.iter().all(|w| m.contains(w))),
        "no log message of '{instance}' contains all of {all_of:?}; got {messages:#?}"
    );
}

/// An instance with debug logging on, initialized with the default parameters.
fn started(imp: &Fmi2Import, name: &str) -> InstanceCS {
    install_logger();
    let mut inst = imp.instantiate_cs(name, false, true).expect("instantiate");
    Common::set_debug_logging(&mut inst, true, &[]).unwrap();
    let init = |inst: &mut InstanceCS| -> Result<Fmi2Res, Fmi2Error> {
        Common::setup_experiment(inst, None, 0.0, None)?;
        <_ as Common>::enter_initialization_mode(inst)?;
        Common::exit_initialization_mode(inst)
    };
    init(&mut inst).unwrap_or_else(|e| panic!("init: {e}: {:#?}", messages(name)));
    inst
}

/// All outputs of the FMU, in the order of [`descent::names`].
fn fmu_row(inst: &mut InstanceCS) -> Vec<f64> {
    let vrs = descent::real_vrs();
    let mut r = vec![0.0; vrs.len()];
    Common::get_real(inst, &vrs, &mut r).unwrap();
    let mut i = [0];
    Common::get_integer(inst, &[vr::REGIME], &mut i).unwrap();
    let mut b = [0, 0];
    Common::get_boolean(inst, &[vr::IN_BAND, vr::IMPACT], &mut b).unwrap();
    descent::fmu_row(r, i[0], b[0] != 0, b[1] != 0)
}

// ---------------------------------------------------------------- tests

#[test]
fn packaged_model_description_is_the_checked_in_one() {
    let imp = import();
    let dir = imp.archive_path();
    let packaged = std::fs::read_to_string(dir.join("modelDescription.xml")).unwrap();
    let checked_in = std::fs::read_to_string(workspace().join("modelDescription.xml")).unwrap();
    // The packaged description is the checked-in one plus its generationDateAndTime and its
    // build id (in VendorAnnotations).
    let date = packaged
        .split(" generationDateAndTime=\"")
        .nth(1)
        .and_then(|r| r.split('"').next())
        .expect("the packaged description has a generationDateAndTime");
    assert!(
        date.len() == 20 && date.ends_with('Z') && date.as_bytes()[10] == b'T',
        "generationDateAndTime {date:?} is not an xs:dateTime in UTC"
    );
    let undated = packaged.replace(&format!(" generationDateAndTime=\"{date}\""), "");
    let (head, annotated) = undated
        .split_once("  <VendorAnnotations>\n")
        .expect("the packaged description has VendorAnnotations");
    let (annotation, tail) = annotated
        .split_once("  </VendorAnnotations>\n")
        .expect("VendorAnnotations is closed");
    let id = aem_fmu::package::source_build_id(&workspace()).unwrap();
    assert_eq!(
        annotation,
        format!("    <Tool name=\"aem-fmu\">\n      <Build id=\"{id}\"/>\n    </Tool>\n")
    );
    assert!(
        format!("{head}{tail}") == checked_in,
        "{} is stale: run `cargo xtask fmu`",
        fmu_path().display()
    );
    let so = dir.join("binaries/linux64/ChipSatEntry.so");
    let bytes = std::fs::read(&so).unwrap();
    assert!(
        bytes.windows(11).any(|w| w == b"fmi2DoStep\0"),
        "{} does not export fmi2DoStep",
        so.display()
    );
}

#[test]
fn venus_descent_on_a_60_s_grid_matches_the_library_and_ends_at_impact() {
    let imp = import();
    let name = "venus60";
    let mut inst = started(&imp, name);
    let mut sim = EntrySim::new(&EntryConfig::chipsat_venus()).unwrap();
    assert_rows_close("t0", 0.0, &fmu_row(&mut inst), &lib_row(&sim), 1e-9);
    let mut vm = [0.0, 0.0];
    Common::get_real(
        &mut inst,
        &[vr::VEHICLE_MASS, vr::VEHICLE_REFERENCE_AREA],
        &mut vm,
    )
    .unwrap();
    assert!(close(vm[0], 2330.0 * 0.01 * 0.01 * 25e-6, 1e-15), "{vm:?}");
    assert!(close(vm[1], 1e-4, 1e-15), "{vm:?}");

    let h = 60.0;
    let mut n: u64 = 0;
    let t_impact = loop {
        let t = n as f64 * h;
        let lib = sim.advance_to(t + h).unwrap();
        match inst.do_step(t, h, true) {
            Ok(_) => {
                assert_eq!(
                    lib,
                    Advance::Reached,
                    "library impacted, FMU did not, at {t}"
                );
                n += 1;
                assert_rows_close(
                    "60 s grid",
                    t + h,
                    &fmu_row(&mut inst),
                    &lib_row(&sim),
                    1e-9,
                );
            }
            Err(Fmi2Error::Discard) => {
                let Advance::Impact(ti) = lib else {
                    panic!("FMU impacted, library did not, in [{t}, {}]", t + h)
                };
                assert!(inst.terminated().unwrap());
                let lst = inst.last_successful_time().unwrap();
                let lib_ttg = sim.metrics().time_to_ground_s.unwrap();
                assert!(close(lst, lib_ttg, 1e-9), "{lst} vs {lib_ttg}");
                assert!(close(lst, ti, 1e-9));
                assert!(lst > t && lst <= t + h);
                let row = fmu_row(&mut inst);
                assert_rows_close("impact", lst, &row, &lib_row(&sim), 1e-9);
                assert_eq!(row[IMPACT], 1.0, "impact flag");
                assert_eq!(
                    row[TIME_TO_GROUND], lst,
                    "time_to_ground == lastSuccessfulTime"
                );
                break lst;
            }
            Err(e) => panic!("doStep({t}, {h}): {e}"),
        }
    };
    // the paper's case: ~69 h
    assert!(
        (t_impact / 3600.0 - 68.95).abs() < 0.01,
        "{}",
        t_impact / 3600.0
    );
    assert_logged(name, &["ground impact"]);
    // outputs stay at impact; no further step
    let before = fmu_row(&mut inst);
    let r = inst.do_step(t_impact, 60.0, true);
    assert!(matches!(r, Err(Fmi2Error::Error)), "{r:?}");
    assert_logged(name, &["fmi2DoStep", "terminated"]);
    assert_eq!(before, fmu_row(&mut inst));
}

// ---------------------------------------------------------------- FMPy

/// The library's Venus descent on a 60 s grid (and the impact point) as CSV.
fn write_reference(path: &Path) {
    let mut f = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    writeln!(f, "time,{}", names().join(",")).unwrap();
    let mut sim = EntrySim::new(&EntryConfig::chipsat_venus()).unwrap();
    let row = |f: &mut std::io::BufWriter<std::fs::File>, t: f64, sim: &EntrySim| {
        let v: Vec<String> = lib_row(sim).iter().map(|x| format!("{x:e}")).collect();
        writeln!(f, "{t:e},{}", v.join(",")).unwrap();
    };
    row(&mut f, 0.0, &sim);
    let mut n = 0u64;
    loop {
        n += 1;
        let t = n as f64 * 60.0;
        match sim.advance_to(t).unwrap() {
            Advance::Reached => row(&mut f, t, &sim),
            Advance::Impact(ti) | Advance::Escaped(ti) => {
                row(&mut f, ti, &sim);
                break;
            }
        }
    }
}

#[test]
fn fmpy_validates_simulates_and_round_trips_states() {
    let fmu = fmu_path();
    let Some(py) = aem_fmu_testkit::python_with(&["fmpy", "numpy"]) else {
        return;
    };
    let dir = std::env::temp_dir().join(format!("aem-entry-fmpy-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let reference = dir.join("reference.csv");
    write_reference(&reference);
    let o = Command::new(&py)
        .arg(workspace().join("tests/python/entry_fmpy.py"))
        .arg(&fmu)
        .arg(&reference)
        .output()
        .expect("run tests/python/entry_fmpy.py");
    let text = String::from_utf8_lossy(&o.stdout).to_string() + &String::from_utf8_lossy(&o.stderr);
    assert!(
        o.status.success() && text.contains("ALL OK"),
        "entry_fmpy.py failed:\n{text}"
    );
    eprintln!("{text}");
    let _ = std::fs::remove_dir_all(&dir);
}
