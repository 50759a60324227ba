//! The packaged `ChipSatEntry.fmu` (built by `cargo xtask fmu`) loaded through
//! the Rust `fmi` crate and FMPy, against the `aem-model` library.
//!
//! The FMU is found in `$AEM_FMU_DIR`, else `$CARGO_TARGET_DIR/fmu`, else
//! `<workspace>/target/fmu`; a missing or stale FMU (another GUID, or a build id that is not
//! the sources') fails the tests (run `cargo xtask fmu`). The FMPy test needs `$AEM_PYTHON` or `.venv/bin/python`;
//! without it, it is skipped with a message, unless `AEM_REQUIRE_FMPY=1`.

use std::ffi::CString;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::{Mutex, Once};

use aem_chipsat_entry::vr;
use aem_model::{Advance, EntryConfig, EntrySim, Vehicle};
use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common, InstanceCS};
use fmi::fmi2::{Fmi2Error, Fmi2Res};
use fmi::traits::{FmiImport, FmiStatus};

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

fn logged(instance: &str, all_of: &[&str]) -> bool {
    messages(instance)
        .iter()
        .any(|m| all_of.iter().all(|w| m.contains(w)))
}

fn assert_logged(instance: &str, all_of: &[&str]) {
    assert!(
        logged(instance, all_of),
        "no log message of '{instance}' contains all of {all_of:?}; got {:#?}",
        messages(instance)
    );
}

#[derive(Default, Clone)]
struct Params<'a> {
    reals: Vec<(u32, f64)>,
    strings: Vec<(u32, &'a str)>,
}

fn instantiate(imp: &Fmi2Import, name: &str) -> InstanceCS {
    install_logger();
    let mut inst = imp.instantiate_cs(name, false, true).expect("instantiate");
    Common::set_debug_logging(&mut inst, true, &[]).unwrap();
    inst
}

/// Sets the parameters and initializes; the result of exitInitializationMode.
fn init(inst: &mut InstanceCS, p: &Params) -> Result<Fmi2Res, Fmi2Error> {
    Common::setup_experiment(inst, None, 0.0, None)?;
    <_ as Common>::enter_initialization_mode(inst)?;
    for (v, x) in &p.reals {
        Common::set_real(inst, &[*v], &[*x])?;
    }
    for (v, s) in &p.strings {
        Common::set_string(inst, &[*v], &[CString::new(*s).unwrap()])?;
    }
    Common::exit_initialization_mode(inst)
}

fn started(imp: &Fmi2Import, name: &str, p: &Params) -> InstanceCS {
    let mut inst = instantiate(imp, name);
    init(&mut inst, p).unwrap_or_else(|e| panic!("init: {e}: {:#?}", messages(name)));
    inst
}

/// The Real outputs compared with the library, in [`lib_row`] order.
const REAL_OUTS: [(u32, &str); 22] = [
    (vr::ALTITUDE, "altitude"),
    (vr::VELOCITY, "velocity"),
    (vr::FLIGHT_PATH_ANGLE, "flight_path_angle"),
    (vr::DOWNRANGE, "downrange"),
    (vr::MACH, "mach"),
    (vr::KNUDSEN, "knudsen"),
    (vr::DRAG_COEFFICIENT, "drag_coefficient"),
    (vr::LIFT_COEFFICIENT, "lift_coefficient"),
    (vr::BALLISTIC_COEFFICIENT, "ballistic_coefficient"),
    (vr::ACCELERATION_LOAD, "acceleration_load"),
    (vr::DYNAMIC_PRESSURE, "dynamic_pressure"),
    (vr::DENSITY, "density"),
    (vr::TEMPERATURE, "temperature"),
    (vr::PRESSURE, "pressure"),
    (vr::TIME_IN_BAND, "time_in_band"),
    (vr::PEAK_ACCELERATION_LOAD, "peak_acceleration_load"),
    (vr::PEAK_ACCELERATION_ALTITUDE, "peak_acceleration_altitude"),
    (vr::PEAK_ACCELERATION_TIME, "peak_acceleration_time"),
    (vr::TIME_TO_GROUND, "time_to_ground"),
    (vr::MACH1_ALTITUDE, "mach1_altitude"),
    (vr::KN10_ALTITUDE, "kn10_altitude"),
    (vr::KN01_ALTITUDE, "kn01_altitude"),
];

fn names() -> Vec<&'static str> {
    REAL_OUTS
        .iter()
        .map(|(_, n)| *n)
        .chain(["regime", "in_band", "impact"])
        .collect()
}

/// All outputs of the FMU: the Reals of [`REAL_OUTS`], then regime, in_band, impact.
fn fmu_row(inst: &mut InstanceCS) -> Vec<f64> {
    let vrs: Vec<u32> = REAL_OUTS.iter().map(|(v, _)| *v).collect();
    let mut r = vec![0.0; vrs.len()];
    Common::get_real(inst, &vrs, &mut r).unwrap();
    let mut i = [0];
    Common::get_integer(inst, &[vr::REGIME], &mut i).unwrap();
    let mut b = [0, 0];
    Common::get_boolean(inst, &[vr::IN_BAND, vr::IMPACT], &mut b).unwrap();
    r.extend([i[0] as f64, b[0] as f64, b[1] as f64]);
    r
}

fn lib_row(sim: &EntrySim) -> Vec<f64> {
    let o = sim.outputs();
    let m = sim.metrics();
    let opt = |x: Option<f64>| x.unwrap_or(-1.0);
    vec![
        o.altitude_m,
        o.velocity_m_s,
        o.flight_path_angle_rad,
        o.downrange_m,
        o.mach,
        o.knudsen,
        o.drag_coefficient,
        o.lift_coefficient,
        o.ballistic_coefficient_kg_m2,
        o.acceleration_load,
        o.dynamic_pressure_Pa,
        o.density_kg_m3,
        o.temperature_K,
        o.pressure_Pa,
        o.time_in_band_s,
        m.peak_acceleration_load,
        m.peak_acceleration_altitude_m,
        m.peak_acceleration_time_s,
        opt(m.time_to_ground_s),
        opt(m.mach1_altitude_m),
        opt(m.kn10_altitude_m),
        opt(m.kn01_altitude_m),
        o.regime as i32 as f64,
        o.in_band as i32 as f64,
        o.impact as i32 as f64,
    ]
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    a == b || (a - b).abs() <= rel * a.abs().max(b.abs()) + 1e-9 * rel
}

fn assert_rows_close(what: &str, t: f64, a: &[f64], b: &[f64], rel: f64) {
    assert_eq!(a.len(), b.len());
    for ((x, y), n) in a.iter().zip(b).zip(names()) {
        assert!(
            close(*x, *y, rel),
            "{what}: t = {t} s: {n} = {x:e} vs {y:e} (rel {:e})",
            (x - y).abs() / x.abs().max(y.abs())
        );
    }
}

/// One recorded run: (t, outputs) at every communication point and impact.
type Run = Vec<(f64, Vec<f64>)>;

/// Steps `inst` from `t` on a grid of `h` until impact (Discard) or `t_end`,
/// recording the points where `keep(t)` holds and the last point.
fn run_fmu(inst: &mut InstanceCS, t0: f64, h: f64, t_end: f64, keep: impl Fn(f64) -> bool) -> Run {
    let mut out = vec![];
    let mut n: u64 = 0;
    loop {
        let t = t0 + n as f64 * h;
        if t >= t_end {
            break;
        }
        match inst.do_step(t, h, true) {
            Ok(_) => {
                n += 1;
                let tn = t0 + n as f64 * h;
                if keep(tn) {
                    out.push((tn, fmu_row(inst)));
                }
            }
            Err(Fmi2Error::Discard) => {
                assert!(inst.terminated().unwrap(), "Discard without termination");
                let ti = inst.last_successful_time().unwrap();
                out.push((ti, fmu_row(inst)));
                break;
            }
            Err(e) => panic!("doStep({t}, {h}): {e}"),
        }
    }
    out
}

fn venus_with_thickness(th: f64) -> EntryConfig {
    let mut cfg = EntryConfig::chipsat_venus();
    if let Vehicle::FlatPlate { thickness_m, .. } = &mut cfg.vehicle {
        *thickness_m = th;
    }
    cfg
}

// ---------------------------------------------------------------- tests

#[test]
fn checked_in_model_description_is_up_to_date() {
    aem_fmu::check_model_description_file::<aem_chipsat_entry::Entry>(
        workspace().join("modelDescription.xml"),
    )
    .unwrap();
    aem_chipsat_entry::INFO.validate().unwrap();
}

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
    let mut inst = started(&imp, name, &Params::default());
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
                assert_eq!(row[24], 1.0, "impact flag");
                assert_eq!(row[18], lst, "time_to_ground == lastSuccessfulTime");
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

/// shield_thickness x shield_density is added to the mass per area: vehicle_mass and the
/// descent follow the library's shielded plate; a negative thickness is refused at the set.
#[test]
fn a_heat_shield_adds_its_mass() {
    let imp = import();
    let name = "shield";
    let p = Params {
        reals: vec![(vr::SHIELD_THICKNESS, 2e-3), (vr::SHIELD_DENSITY, 120.0)],
        ..Params::default()
    };
    let mut inst = started(&imp, name, &p);
    let mut m = [0.0];
    Common::get_real(&mut inst, &[vr::VEHICLE_MASS], &mut m).unwrap();
    let areal = 2330.0 * 25e-6 + 120.0 * 2e-3;
    assert!(close(m[0], areal * 1e-4, 1e-15), "{m:?}");
    let mut cfg = EntryConfig::chipsat_venus();
    if let Vehicle::FlatPlate {
        shield_areal_mass_kg_m2,
        ..
    } = &mut cfg.vehicle
    {
        *shield_areal_mass_kg_m2 = 120.0 * 2e-3;
    }
    let mut sim = EntrySim::new(&cfg).unwrap();
    sim.advance_to(3600.0).unwrap();
    inst.do_step(0.0, 3600.0, true).unwrap();
    assert_rows_close(
        "t = 3600 s",
        3600.0,
        &fmu_row(&mut inst),
        &lib_row(&sim),
        1e-9,
    );

    let mut bad = instantiate(&imp, "shield-bad");
    Common::setup_experiment(&mut bad, None, 0.0, None).unwrap();
    <_ as Common>::enter_initialization_mode(&mut bad).unwrap();
    assert!(Common::set_real(&mut bad, &[vr::SHIELD_THICKNESS], &[-1e-3]).is_err());
    assert_logged("shield-bad", &["shield_thickness"]);
}

#[test]
fn one_60_and_3600_s_communication_steps_agree() {
    let imp = import();
    let keep = |t: f64| t % 3600.0 == 0.0;
    let mut runs = vec![];
    for (name, h) in [("grid1", 1.0), ("grid60", 60.0), ("grid3600", 3600.0)] {
        let mut inst = started(&imp, name, &Params::default());
        runs.push(run_fmu(&mut inst, 0.0, h, 3e5, keep));
    }
    let (r1, r60, r3600) = (&runs[0], &runs[1], &runs[2]);
    assert_eq!(r1.len(), r3600.len());
    assert_eq!(r60.len(), r3600.len());
    assert!(r1.len() >= 69, "{}", r1.len());
    for i in 0..r3600.len() {
        let (t, ref b) = r3600[i];
        assert!(close(r1[i].0, t, 1e-12) && close(r60[i].0, t, 1e-12));
        assert_rows_close("1 s vs 3600 s", t, &r1[i].1, b, 1e-9);
        assert_rows_close("60 s vs 3600 s", t, &r60[i].1, b, 1e-9);
    }
}

fn bits(r: &Run) -> Vec<(u64, Vec<u64>)> {
    r.iter()
        .map(|(t, v)| (t.to_bits(), v.iter().map(|x| x.to_bits()).collect()))
        .collect()
}

#[test]
fn fmu_state_get_set_and_serialized_continue_bit_identically() {
    let imp = import();
    let every = |_t: f64| true;
    // 480 s: in the entry pulse, free molecular; 30000 s: subsonic, above the band
    for ts in [480.0, 30_000.0] {
        let an = format!("stateA{ts}");
        let mut a = started(&imp, &an, &Params::default());
        run_fmu(&mut a, 0.0, 60.0, ts, every);
        let s = a.get_fmu_state().unwrap();
        let blob = a.serialize_fmu_state(&s).unwrap();
        let cont = run_fmu(&mut a, ts, 60.0, 3e5, every);
        assert!(cont.last().unwrap().1[24] == 1.0, "reaches the ground");

        // same instance: back to the state and again
        assert!(a.set_fmu_state(&s).ok().is_ok());
        let again = run_fmu(&mut a, ts, 60.0, 3e5, every);
        assert_eq!(
            bits(&cont),
            bits(&again),
            "set_fmu_state at {ts}: different continuation"
        );

        // a fresh instance (never initialized) from the serialized state
        let bn = format!("stateB{ts}");
        let mut b = instantiate(&imp, &bn);
        let sb = b.deserialize_fmu_state(&blob).unwrap();
        assert!(b.set_fmu_state(&sb).ok().is_ok(), "{:#?}", messages(&bn));
        let from_b = run_fmu(&mut b, ts, 60.0, 3e5, every);
        assert_eq!(
            bits(&cont),
            bits(&from_b),
            "deserialized state at {ts}: different continuation"
        );

        // an instance running another configuration takes the state (and its parameters)
        let thick = Params {
            reals: vec![(vr::THICKNESS, 50e-6)],
            ..Default::default()
        };
        let cn = format!("stateC{ts}");
        let mut c = started(&imp, &cn, &thick);
        run_fmu(&mut c, 0.0, 600.0, 6000.0, every);
        let sc = c.deserialize_fmu_state(&blob).unwrap();
        assert!(c.set_fmu_state(&sc).ok().is_ok(), "{:#?}", messages(&cn));
        let mut th = [0.0];
        Common::get_real(&mut c, &[vr::THICKNESS], &mut th).unwrap();
        assert_eq!(th[0], 25e-6);
        let from_c = run_fmu(&mut c, ts, 60.0, 3e5, every);
        assert_eq!(
            bits(&cont),
            bits(&from_c),
            "state into another config at {ts}: different continuation"
        );

        // a corrupt state is rejected
        let mut bad = blob.clone();
        let k = bad.len() / 2;
        bad[k] ^= 0x55;
        assert!(c.deserialize_fmu_state(&bad).is_err());
    }
}

#[test]
fn density_scale_input_applies_from_the_current_point() {
    let imp = import();
    let mut inst = started(&imp, "dscale", &Params::default());
    let mut sim = EntrySim::new(&EntryConfig::chipsat_venus()).unwrap();
    let h = 60.0;
    for n in 0..50u32 {
        let t = n as f64 * h;
        if n == 10 {
            Common::set_real(&mut inst, &[vr::DENSITY_SCALE], &[1.3]).unwrap();
            sim.set_density_scale(1.3).unwrap();
        }
        if n == 20 {
            Common::set_real(&mut inst, &[vr::DENSITY_SCALE], &[0.7]).unwrap();
            sim.set_density_scale(0.7).unwrap();
        }
        inst.do_step(t, h, true).unwrap();
        sim.advance_to(t + h).unwrap();
        assert_rows_close(
            "density_scale",
            t + h,
            &fmu_row(&mut inst),
            &lib_row(&sim),
            1e-9,
        );
    }
    // and it changed the trajectory
    let base = EntrySim::new(&EntryConfig::chipsat_venus()).map(|mut s| {
        s.advance_to(3000.0).unwrap();
        s.outputs().altitude_m
    });
    assert_ne!(base.unwrap(), sim.outputs().altitude_m);
}

#[test]
fn tolerance_from_setup_experiment_is_used() {
    let imp = import();
    let mut inst = instantiate(&imp, "tol");
    Common::setup_experiment(&mut inst, Some(1e-6), 0.0, None).unwrap();
    <_ as Common>::enter_initialization_mode(&mut inst).unwrap();
    Common::exit_initialization_mode(&mut inst).unwrap();
    let mut cfg = EntryConfig::chipsat_venus();
    cfg.rtol = 1e-6;
    let mut sim = EntrySim::new(&cfg).unwrap();
    let mut sim8 = EntrySim::new(&EntryConfig::chipsat_venus()).unwrap();
    for n in 0..20 {
        let t = n as f64 * 300.0;
        inst.do_step(t, 300.0, true).unwrap();
        sim.advance_to(t + 300.0).unwrap();
        sim8.advance_to(t + 300.0).unwrap();
    }
    let row = fmu_row(&mut inst);
    assert_rows_close("rtol 1e-6", 6000.0, &row, &lib_row(&sim), 1e-9);
    assert_ne!(row[0], lib_row(&sim8)[0], "tolerance had no effect");
}

#[test]
fn every_bad_input_gets_its_status() {
    let imp = import();

    // wrong GUID: fmi2Instantiate returns NULL and says why
    {
        install_logger();
        let lib = imp
            .archive_path()
            .join(imp.shared_lib_path("ChipSatEntry").unwrap());
        let b = unsafe { fmi::fmi2::binding::Fmi2Binding::new(&lib) }.unwrap();
        let cb = fmi::fmi2::CallbackFunctions::default();
        let name = CString::new("wrong-guid").unwrap();
        let guid = CString::new("{00000000-0000-0000-0000-000000000000}").unwrap();
        let c = unsafe {
            b.fmi2Instantiate(
                name.as_ptr(),
                fmi::fmi2::binding::fmi2Type_fmi2CoSimulation,
                guid.as_ptr(),
                std::ptr::null(),
                &cb as *const _ as _,
                0,
                0,
            )
        };
        assert!(c.is_null(), "instantiated with a wrong GUID");
        assert_logged("wrong-guid", &["wrong GUID"]);
    }

    // doStep before initialization
    let i = instantiate(&imp, "early");
    assert!(matches!(i.do_step(0.0, 1.0, true), Err(Fmi2Error::Error)));
    assert_logged("early", &["fmi2DoStep"]);

    // a fixed parameter after initialization; unknown value references
    let mut i = started(&imp, "fixed", &Params::default());
    assert!(matches!(
        Common::set_real(&mut i, &[vr::THICKNESS], &[50e-6]),
        Err(Fmi2Error::Error)
    ));
    assert_logged("fixed", &["'thickness'", "cannot be set"]);
    let mut i = started(&imp, "unknown-vr", &Params::default());
    let mut x = [0.0];
    assert!(matches!(
        Common::get_real(&mut i, &[9999], &mut x),
        Err(Fmi2Error::Error)
    ));
    assert_logged("unknown-vr", &["unknown value reference 9999"]);
    let mut i = started(&imp, "unknown-vr-set", &Params::default());
    assert!(matches!(
        Common::set_real(&mut i, &[9999], &[1.0]),
        Err(Fmi2Error::Error)
    ));
    assert_logged("unknown-vr-set", &["unknown value reference 9999"]);

    // non-finite values are refused when set, naming the variable
    for (k, bad) in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY]
        .into_iter()
        .enumerate()
    {
        let name = format!("nonfinite{k}");
        let mut i = instantiate(&imp, &name);
        Common::setup_experiment(&mut i, None, 0.0, None).unwrap();
        <_ as Common>::enter_initialization_mode(&mut i).unwrap();
        assert!(matches!(
            Common::set_real(&mut i, &[vr::THICKNESS], &[bad]),
            Err(Fmi2Error::Error)
        ));
        assert_logged(&name, &["'thickness'", "finite"]);
    }

    // physical ranges: fmi2Error at exitInitializationMode naming the variable
    let cases: Vec<(&str, Params, &str)> = vec![
        (
            "thickness0",
            Params {
                reals: vec![(vr::THICKNESS, 0.0)],
                ..Default::default()
            },
            "'thickness'",
        ),
        (
            "thickness-",
            Params {
                reals: vec![(vr::THICKNESS, -25e-6)],
                ..Default::default()
            },
            "'thickness'",
        ),
        (
            "v0-",
            Params {
                reals: vec![(vr::V0, -1.0)],
                ..Default::default()
            },
            "'v0'",
        ),
        (
            "h0-",
            Params {
                reals: vec![(vr::H0, -10.0)],
                ..Default::default()
            },
            "'h0'",
        ),
        (
            "side0",
            Params {
                reals: vec![(vr::SIDE_LENGTH, 0.0)],
                ..Default::default()
            },
            "'side_length'",
        ),
        (
            "eta",
            Params {
                reals: vec![(vr::ETA_N, 1.5)],
                ..Default::default()
            },
            "'eta_n'",
        ),
        (
            "aoa",
            Params {
                reals: vec![(vr::ANGLE_OF_ATTACK, 2.0)],
                ..Default::default()
            },
            "'angle_of_attack'",
        ),
        (
            "band",
            Params {
                reals: vec![(vr::BAND_HIGH, 40e3)],
                ..Default::default()
            },
            "'band_high'",
        ),
        (
            "rtol",
            Params {
                reals: vec![(vr::RTOL, 0.5)],
                ..Default::default()
            },
            "'rtol'",
        ),
        (
            "ds0",
            Params {
                reals: vec![(vr::DENSITY_SCALE, 0.0)],
                ..Default::default()
            },
            "'density_scale'",
        ),
        (
            "mass0",
            Params {
                reals: vec![(vr::MASS, 0.0)],
                strings: vec![(vr::SHAPE, "fixed_coefficients")],
            },
            "'mass'",
        ),
        (
            "planet",
            Params {
                strings: vec![(vr::PLANET, "mars")],
                ..Default::default()
            },
            "'planet'",
        ),
        (
            "shape",
            Params {
                strings: vec![(vr::SHAPE, "sphere")],
                ..Default::default()
            },
            "'shape'",
        ),
        (
            "trans",
            Params {
                strings: vec![(vr::TRANSITIONAL_MODEL, "cubic")],
                ..Default::default()
            },
            "'transitional_model'",
        ),
        (
            "upper",
            Params {
                strings: vec![(vr::UPPER_ATMOSPHERE, "dusk")],
                ..Default::default()
            },
            "'upper_atmosphere'",
        ),
        (
            "earth-night",
            Params {
                strings: vec![(vr::PLANET, "earth"), (vr::UPPER_ATMOSPHERE, "night")],
                ..Default::default()
            },
            "'upper_atmosphere'",
        ),
        (
            "nofile",
            Params {
                strings: vec![(vr::ATMOSPHERE_FILE, "/nonexistent/atm.csv")],
                ..Default::default()
            },
            "/nonexistent/atm.csv",
        ),
        (
            "custom-noradius",
            Params {
                reals: vec![(vr::SURFACE_GRAVITY, 3.71)],
                strings: vec![(vr::PLANET, "custom"), (vr::ATMOSPHERE_FILE, MARS_CSV)],
            },
            "not set: 'planet_radius'",
        ),
        (
            "custom-nog0",
            Params {
                reals: vec![(vr::PLANET_RADIUS, 3389.5e3)],
                strings: vec![(vr::PLANET, "custom"), (vr::ATMOSPHERE_FILE, MARS_CSV)],
            },
            "not set: 'surface_gravity'",
        ),
        (
            "custom-nofile",
            Params {
                reals: vec![(vr::PLANET_RADIUS, 3389.5e3), (vr::SURFACE_GRAVITY, 3.71)],
                strings: vec![(vr::PLANET, "custom")],
            },
            "not set: 'atmosphere_file'",
        ),
    ];
    for (name, p, want) in cases {
        let mut i = instantiate(&imp, name);
        let r = init(&mut i, &p);
        assert!(matches!(r, Err(Fmi2Error::Error)), "{name}: {r:?}");
        // Outside the declared [min, max]: refused by fmi2SetReal; inside it but invalid
        // (an exclusive bound, a relation between parameters, a keyword): at exit.
        assert!(
            logged(name, &["fmi2ExitInitializationMode", want])
                || logged(name, &["fmi2SetReal", want, "is outside"]),
            "{name}: {:#?}",
            messages(name)
        );
    }

    // density_scale <= 0 during the simulation
    // (0 is inside the declared min and refused by the model; -1 by the declared min)
    for (k, (bad, why)) in [(0.0, "> 0"), (-1.0, "is outside")].into_iter().enumerate() {
        let name = format!("ds-step{k}");
        let mut i = started(&imp, &name, &Params::default());
        i.do_step(0.0, 60.0, true).unwrap();
        assert!(matches!(
            Common::set_real(&mut i, &[vr::DENSITY_SCALE], &[bad]),
            Err(Fmi2Error::Error)
        ));
        assert_logged(&name, &["'density_scale'", why]);
    }
    let mut i = started(&imp, "ds-nan", &Params::default());
    assert!(matches!(
        Common::set_real(&mut i, &[vr::DENSITY_SCALE], &[f64::NAN]),
        Err(Fmi2Error::Error)
    ));
    assert_logged("ds-nan", &["'density_scale'", "finite"]);

    // doStep with a wrong communication point or a non-positive step
    let i = started(&imp, "badstep", &Params::default());
    i.do_step(0.0, 60.0, true).unwrap();
    assert!(matches!(i.do_step(0.0, 60.0, true), Err(Fmi2Error::Error)));
    assert_logged("badstep", &["currentCommunicationPoint 0"]);
    for (k, h) in [0.0, -60.0, f64::NAN].into_iter().enumerate() {
        let name = format!("badh{k}");
        let i = started(&imp, &name, &Params::default());
        assert!(matches!(i.do_step(0.0, h, true), Err(Fmi2Error::Error)));
        assert_logged(&name, &["communicationStepSize"]);
    }

    // a malformed atmosphere table: the message names file, line and column
    let dir = std::env::temp_dir().join(format!("aem-entry-fmu-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("bad_atmosphere.csv");
    let mut f = std::fs::File::create(&csv).unwrap();
    writeln!(
        f,
        "altitude_km,temperature_K,pressure_Pa,density_kg_m3,mean_free_path_m"
    )
    .unwrap();
    writeln!(f, "0,735.3,9.21e+06,64.79,1.61e-09").unwrap();
    writeln!(f, "10,658.2,4.74e+06,oops,3.1e-09").unwrap();
    drop(f);
    let p = Params {
        strings: vec![(vr::ATMOSPHERE_FILE, csv.to_str().unwrap())],
        ..Default::default()
    };
    let mut i = instantiate(&imp, "badcsv");
    assert!(matches!(init(&mut i, &p), Err(Fmi2Error::Error)));
    assert_logged(
        "badcsv",
        &[csv.to_str().unwrap(), ":3:", "density_kg_m3", "'oops'"],
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn user_atmosphere_file_and_other_options_run() {
    // a user table = the built-in Venus table copied to a file gives the same descent
    let imp = import();
    let dir = std::env::temp_dir().join(format!("aem-entry-fmu-atm-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("vira.csv");
    std::fs::copy(workspace().join("model/data/vira_venus.csv"), &csv).unwrap();
    let p = Params {
        strings: vec![(vr::ATMOSPHERE_FILE, csv.to_str().unwrap())],
        ..Default::default()
    };
    let mut a = started(&imp, "userfile", &p);
    let mut b = started(&imp, "builtin", &Params::default());
    let ra = run_fmu(&mut a, 0.0, 3600.0, 3e5, |_| true);
    let rb = run_fmu(&mut b, 0.0, 3600.0, 3e5, |_| true);
    assert_eq!(bits(&ra), bits(&rb));
    let _ = std::fs::remove_dir_all(&dir);

    // night side, sine-squared bridge, Earth and the ARD all initialize and land
    let cases: Vec<(&str, Params)> = vec![
        (
            "night",
            Params {
                strings: vec![(vr::UPPER_ATMOSPHERE, "night")],
                ..Default::default()
            },
        ),
        (
            "bridge",
            Params {
                strings: vec![(vr::TRANSITIONAL_MODEL, "sine_squared_bridge")],
                ..Default::default()
            },
        ),
        (
            "earth",
            Params {
                reals: vec![(vr::H0, 350e3), (vr::V0, 7697.0)],
                strings: vec![(vr::PLANET, "earth")],
            },
        ),
        (
            "ard",
            Params {
                reals: vec![
                    (vr::H0, 120e3),
                    (vr::V0, 7500.0),
                    (vr::GAMMA0, 1.4f64.to_radians()),
                ],
                strings: vec![(vr::PLANET, "earth"), (vr::SHAPE, "fixed_coefficients")],
            },
        ),
    ];
    for (name, p) in cases {
        let mut i = started(&imp, name, &p);
        let r = run_fmu(&mut i, 0.0, 60.0, 1e6, |_| false);
        let last = &r.last().unwrap().1;
        assert_eq!(last[24], 1.0, "{name} did not land");
    }
    // the ARD against the library case
    let mut i = started(
        &imp,
        "ard-lib",
        &Params {
            reals: vec![
                (vr::H0, 120e3),
                (vr::V0, 7500.0),
                (vr::GAMMA0, 1.4f64.to_radians()),
            ],
            strings: vec![(vr::PLANET, "earth"), (vr::SHAPE, "fixed_coefficients")],
        },
    );
    let r = run_fmu(&mut i, 0.0, 10.0, 1e6, |_| false);
    let mut sim = EntrySim::new(&EntryConfig::ard_earth()).unwrap();
    sim.advance_to(1e6).unwrap();
    assert_rows_close("ARD impact", r[0].0, &r[0].1, &lib_row(&sim), 1e-9);
}

const MARS_CSV: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/model/data/mars_exponential.csv"
);

/// planet = "custom" with Mars's constants and the coarse Mars table: the FMU lands where the
/// library does with `Planet::custom`; `surface_gravity` < 0 is refused by fmi2SetReal (min 0);
/// the same table on the default planet (Venus's constants, the old behaviour) lands far sooner.
#[test]
fn a_custom_planet_flies_its_constants() {
    let imp = import();
    let mars = Params {
        reals: vec![
            (vr::PLANET_RADIUS, 3389.5e3),
            (vr::SURFACE_GRAVITY, 3.71),
            (vr::V0, 3470.0),
        ],
        strings: vec![(vr::PLANET, "custom"), (vr::ATMOSPHERE_FILE, MARS_CSV)],
    };
    let mut i = started(&imp, "mars", &mars);
    assert_logged(
        "mars",
        &["planet custom: R0 = 3389500 m, g0 = 3.71 m/s2", MARS_CSV],
    );
    let r = run_fmu(&mut i, 0.0, 60.0, 1e6, |_| false);
    let cfg = EntryConfig {
        planet: aem_model::Planet::custom("custom", 3389.5e3, 3.71),
        atmosphere: std::sync::Arc::new(
            aem_model::Atmosphere::from_csv_file(Path::new(MARS_CSV)).unwrap(),
        ),
        v0_m_s: 3470.0,
        ..EntryConfig::chipsat_venus()
    };
    let mut sim = EntrySim::new(&cfg).unwrap();
    assert!(matches!(sim.advance_to(1e6).unwrap(), Advance::Impact(_)));
    assert_rows_close("Mars impact", r[0].0, &r[0].1, &lib_row(&sim), 1e-9);
    let t_mars = r[0].1[18];
    assert!(t_mars > 1.4 * 3600.0 && t_mars < 1.8 * 3600.0, "{t_mars}");

    let mut venus = started(
        &imp,
        "mars-on-venus",
        &Params {
            reals: vec![(vr::V0, 3470.0)],
            strings: vec![(vr::ATMOSPHERE_FILE, MARS_CSV)],
        },
    );
    assert_logged(
        "mars-on-venus",
        &["planet venus: R0 = 6051800 m, g0 = 8.87 m/s2"],
    );
    let rv = run_fmu(&mut venus, 0.0, 60.0, 1e6, |_| false);
    assert!(rv[0].1[18] < 0.7 * t_mars, "{} vs {t_mars}", rv[0].1[18]);

    let mut bad = instantiate(&imp, "mars-g-");
    Common::setup_experiment(&mut bad, None, 0.0, None).unwrap();
    <_ as Common>::enter_initialization_mode(&mut bad).unwrap();
    assert!(matches!(
        Common::set_real(&mut bad, &[vr::SURFACE_GRAVITY], &[-3.71]),
        Err(Fmi2Error::Error)
    ));
    assert_logged("mars-g-", &["'surface_gravity'"]);
}

#[test]
fn four_threads_match_serial_runs() {
    let imp = import();
    let th = [15e-6, 25e-6, 50e-6, 100e-6];
    let one = |k: usize| {
        let p = Params {
            reals: vec![(vr::THICKNESS, th[k])],
            ..Default::default()
        };
        let mut i = started(&imp, &format!("thread{k}"), &p);
        run_fmu(&mut i, 0.0, 120.0, 1e6, |_| true)
    };
    let serial: Vec<Run> = (0..4).map(one).collect();
    let parallel: Vec<Run> = std::thread::scope(|s| {
        let hs: Vec<_> = (0..4).map(|k| s.spawn(move || one(k))).collect();
        hs.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for k in 0..4 {
        assert_eq!(bits(&serial[k]), bits(&parallel[k]), "thickness {}", th[k]);
        // and each is the library's descent for that thickness
        let mut sim = EntrySim::new(&venus_with_thickness(th[k])).unwrap();
        sim.advance_to(1e6).unwrap();
        let (t, last) = serial[k].last().unwrap();
        assert_rows_close("thread impact", *t, last, &lib_row(&sim), 1e-9);
    }
    // thicker plates fall longer (ballistic coefficient)
    let t_end: Vec<f64> = serial.iter().map(|r| r.last().unwrap().0).collect();
    assert!(t_end.windows(2).all(|w| w[0] != w[1]), "{t_end:?}");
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
            Advance::Impact(ti) => {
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

#[test]
fn start_time_and_reset() {
    let imp = import();
    let mut inst = instantiate(&imp, "start1000");
    Common::setup_experiment(&mut inst, None, 1000.0, None).unwrap();
    <_ as Common>::enter_initialization_mode(&mut inst).unwrap();
    Common::exit_initialization_mode(&mut inst).unwrap();
    let mut cfg = EntryConfig::chipsat_venus();
    cfg.t0_s = 1000.0;
    let mut sim = EntrySim::new(&cfg).unwrap();
    let Advance::Impact(ti) = sim.advance_to(1e6).unwrap() else {
        panic!("no impact")
    };
    assert!(matches!(
        inst.do_step(1000.0, 1e6, true),
        Err(Fmi2Error::Discard)
    ));
    let lst = inst.last_successful_time().unwrap();
    assert!(close(lst, ti, 1e-9), "{lst} vs {ti}");
    let mut ttg = [0.0];
    Common::get_real(&mut inst, &[vr::TIME_TO_GROUND], &mut ttg).unwrap();
    assert!(
        close(ttg[0], ti - 1000.0, 1e-9),
        "time_to_ground {}",
        ttg[0]
    );

    // fmi2Reset: back to the start values, and the same descent again
    Common::reset(&mut inst).unwrap();
    init(&mut inst, &Params::default()).unwrap();
    let first = run_fmu(&mut inst, 0.0, 3600.0, 3e5, |_| true);
    Common::reset(&mut inst).unwrap();
    init(&mut inst, &Params::default()).unwrap();
    let second = run_fmu(&mut inst, 0.0, 3600.0, 3e5, |_| true);
    assert_eq!(bits(&first), bits(&second));
    assert_eq!(first.last().unwrap().1[24], 1.0);
}
