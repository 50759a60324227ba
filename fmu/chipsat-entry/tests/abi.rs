//! ChipSatEntry through its generated fmi2* functions, in-process, against the `aem-model`
//! library: bad inputs and their statuses, FMU states, the density_scale input, the master's
//! tolerance, start time and reset, threads, a heat shield, user atmosphere tables and
//! options, a custom planet, communication grids. (The packaged FMU through the `fmi` crate
//! and FMPy: the workspace's tests/entry_fmu.rs.)

mod common;
use std::io::Write;
use std::path::Path;

use aem_chipsat_entry::vr;
use aem_model::{Advance, EntryConfig, EntrySim, Vehicle};
use common::descent::{
    assert_rows_close, bits, close, lib_row, real_vrs, Run, IMPACT, TIME_TO_GROUND,
};
use common::*;

/// Parameters to set in Initialization Mode, by value reference.
#[derive(Default, Clone)]
struct Params<'a> {
    reals: Vec<(u32, f64)>,
    strings: Vec<(u32, &'a str)>,
}

/// setup (start 0, no tolerance, no stop time) + enter.
fn entered(fmu: &Fmu) {
    assert_eq!(fmu.setup_experiment(None, 0.0, None), OK);
    assert_eq!(fmu.enter(), OK);
}

/// Sets the parameters and initializes: the status of the first refused set, else of
/// fmi2ExitInitializationMode.
fn init(fmu: &Fmu, p: &Params) -> u32 {
    entered(fmu);
    for (v, x) in &p.reals {
        let st = fmu.set_real(*v, *x);
        if st != OK {
            return st;
        }
    }
    for (v, s) in &p.strings {
        let st = fmu.set_string(*v, s);
        if st != OK {
            return st;
        }
    }
    fmu.exit()
}

fn started(p: &Params) -> Fmu {
    let fmu = Fmu::instantiate();
    assert_eq!(init(&fmu, p), OK, "init: {:#?}", take_log());
    fmu
}

/// All outputs of the FMU, in the order of [`common::descent::names`].
fn row(fmu: &Fmu) -> Vec<f64> {
    common::descent::fmu_row(
        real_vrs().into_iter().map(|v| fmu.real(v)).collect(),
        fmu.integer(vr::REGIME),
        fmu.boolean(vr::IN_BAND),
        fmu.boolean(vr::IMPACT),
    )
}

/// Steps `fmu` from `t0` on a grid of `h` until impact (Discard) or `t_end`, recording the
/// points where `keep(t)` holds and the impact point.
fn run_fmu(fmu: &Fmu, t0: f64, h: f64, t_end: f64, keep: impl Fn(f64) -> bool) -> Run {
    let mut out = vec![];
    let mut n: u64 = 0;
    loop {
        let t = t0 + n as f64 * h;
        if t >= t_end {
            break;
        }
        match fmu.step(t, h) {
            OK => {
                n += 1;
                let tn = t0 + n as f64 * h;
                if keep(tn) {
                    out.push((tn, row(fmu)));
                }
            }
            DISCARD => {
                assert_eq!(fmu.terminated(), (OK, true), "Discard without termination");
                let (st, ti) = fmu.last_successful_time();
                assert_eq!(st, OK);
                out.push((ti, row(fmu)));
                break;
            }
            st => panic!("doStep({t}, {h}): {st}: {:#?}", take_log()),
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

/// Some message logged on this thread since the last take contains all of `all_of`.
fn logged<L>(log: &[(L, String)], all_of: &[&str]) -> bool {
    log.iter()
        .any(|(_, m)| all_of.iter().all(|w| m.contains(w)))
}

/// shield_thickness x shield_density is added to the mass per area: vehicle_mass and the
/// descent follow the library's shielded plate; a negative thickness is refused at the set.
#[test]
fn a_heat_shield_adds_its_mass() {
    let p = Params {
        reals: vec![(vr::SHIELD_THICKNESS, 2e-3), (vr::SHIELD_DENSITY, 120.0)],
        ..Params::default()
    };
    let fmu = started(&p);
    let m = fmu.real(vr::VEHICLE_MASS);
    let areal = 2330.0 * 25e-6 + 120.0 * 2e-3;
    assert!(close(m, areal * 1e-4, 1e-15), "{m}");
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
    assert_eq!(fmu.step(0.0, 3600.0), OK);
    assert_rows_close("t = 3600 s", 3600.0, &row(&fmu), &lib_row(&sim), 1e-9);

    let bad = Fmu::instantiate();
    entered(&bad);
    take_log();
    assert_eq!(bad.set_real(vr::SHIELD_THICKNESS, -1e-3), ERROR);
    assert_logged(&["shield_thickness"]);
}

#[test]
fn one_60_and_3600_s_communication_steps_agree() {
    let keep = |t: f64| t % 3600.0 == 0.0;
    let runs: Vec<Run> = [1.0, 60.0, 3600.0]
        .into_iter()
        .map(|h| run_fmu(&started(&Params::default()), 0.0, h, 3e5, keep))
        .collect();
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

#[test]
fn fmu_state_get_set_and_serialized_continue_bit_identically() {
    let every = |_t: f64| true;
    // 480 s: in the entry pulse, free molecular; 30000 s: subsonic, above the band
    for ts in [480.0, 30_000.0] {
        let a = started(&Params::default());
        run_fmu(&a, 0.0, 60.0, ts, every);
        let s = a.get_state();
        let blob = a.serialize(s);
        let cont = run_fmu(&a, ts, 60.0, 3e5, every);
        assert!(cont.last().unwrap().1[IMPACT] == 1.0, "reaches the ground");

        // same instance: back to the state and again
        assert_eq!(a.set_state(s), OK, "{:#?}", take_log());
        let again = run_fmu(&a, ts, 60.0, 3e5, every);
        assert_eq!(
            bits(&cont),
            bits(&again),
            "set_fmu_state at {ts}: different continuation"
        );
        a.free_state(s);

        // a fresh instance (never initialized) from the serialized state
        let b = Fmu::instantiate();
        let sb = b.deserialize(&blob).unwrap();
        assert_eq!(b.set_state(sb), OK, "{:#?}", take_log());
        b.free_state(sb);
        let from_b = run_fmu(&b, ts, 60.0, 3e5, every);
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
        let c = started(&thick);
        run_fmu(&c, 0.0, 600.0, 6000.0, every);
        let sc = c.deserialize(&blob).unwrap();
        assert_eq!(c.set_state(sc), OK, "{:#?}", take_log());
        c.free_state(sc);
        assert_eq!(c.real(vr::THICKNESS), 25e-6);
        let from_c = run_fmu(&c, ts, 60.0, 3e5, every);
        assert_eq!(
            bits(&cont),
            bits(&from_c),
            "state into another config at {ts}: different continuation"
        );

        // a corrupt state is rejected
        let mut bad = blob.clone();
        let k = bad.len() / 2;
        bad[k] ^= 0x55;
        assert!(c.deserialize(&bad).is_err());
    }
}

#[test]
fn density_scale_input_applies_from_the_current_point() {
    let fmu = started(&Params::default());
    let mut sim = EntrySim::new(&EntryConfig::chipsat_venus()).unwrap();
    let h = 60.0;
    for n in 0..50u32 {
        let t = n as f64 * h;
        if n == 10 {
            assert_eq!(fmu.set_real(vr::DENSITY_SCALE, 1.3), OK);
            sim.set_density_scale(1.3).unwrap();
        }
        if n == 20 {
            assert_eq!(fmu.set_real(vr::DENSITY_SCALE, 0.7), OK);
            sim.set_density_scale(0.7).unwrap();
        }
        assert_eq!(fmu.step(t, h), OK);
        sim.advance_to(t + h).unwrap();
        assert_rows_close("density_scale", t + h, &row(&fmu), &lib_row(&sim), 1e-9);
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
    let fmu = Fmu::instantiate();
    assert_eq!(fmu.setup_experiment(Some(1e-6), 0.0, None), OK);
    assert_eq!(fmu.enter(), OK);
    assert_eq!(fmu.exit(), OK);
    let mut cfg = EntryConfig::chipsat_venus();
    cfg.rtol = 1e-6;
    let mut sim = EntrySim::new(&cfg).unwrap();
    let mut sim8 = EntrySim::new(&EntryConfig::chipsat_venus()).unwrap();
    for n in 0..20 {
        let t = n as f64 * 300.0;
        assert_eq!(fmu.step(t, 300.0), OK);
        sim.advance_to(t + 300.0).unwrap();
        sim8.advance_to(t + 300.0).unwrap();
    }
    let r = row(&fmu);
    assert_rows_close("rtol 1e-6", 6000.0, &r, &lib_row(&sim), 1e-9);
    assert_ne!(r[0], lib_row(&sim8)[0], "tolerance had no effect");
}

#[test]
fn every_bad_input_gets_its_status() {
    // wrong GUID: fmi2Instantiate returns NULL and says why
    take_log();
    let wrong = Fmu::try_instantiate(
        c"{00000000-0000-0000-0000-000000000000}",
        sys::fmi2Type_fmi2CoSimulation,
    );
    assert!(wrong.is_none(), "instantiated with a wrong GUID");
    assert_logged(&["wrong GUID"]);

    // doStep before initialization
    let i = Fmu::instantiate();
    assert_eq!(i.step(0.0, 1.0), ERROR);
    assert_logged(&["fmi2DoStep"]);

    // a fixed parameter after initialization; unknown value references
    let i = started(&Params::default());
    take_log();
    assert_eq!(i.set_real(vr::THICKNESS, 50e-6), ERROR);
    assert_logged(&["'thickness'", "cannot be set"]);
    let i = started(&Params::default());
    take_log();
    assert_eq!(i.try_real(9999).0, ERROR);
    assert_logged(&["unknown value reference 9999"]);
    let i = started(&Params::default());
    take_log();
    assert_eq!(i.set_real(9999, 1.0), ERROR);
    assert_logged(&["unknown value reference 9999"]);

    // non-finite values are refused when set, naming the variable
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let i = Fmu::instantiate();
        entered(&i);
        take_log();
        assert_eq!(i.set_real(vr::THICKNESS, bad), ERROR);
        assert_logged(&["'thickness'", "finite"]);
    }

    // physical ranges: fmi2Error at exitInitializationMode naming the variable
    let reals = |v: u32, x: f64| Params {
        reals: vec![(v, x)],
        ..Default::default()
    };
    let strings = |s: Vec<(u32, &'static str)>| Params {
        strings: s,
        ..Default::default()
    };
    let cases: Vec<(&str, Params, &str)> = vec![
        ("thickness0", reals(vr::THICKNESS, 0.0), "'thickness'"),
        ("thickness-", reals(vr::THICKNESS, -25e-6), "'thickness'"),
        ("v0-", reals(vr::V0, -1.0), "'v0'"),
        ("h0-", reals(vr::H0, -10.0), "'h0'"),
        ("side0", reals(vr::SIDE_LENGTH, 0.0), "'side_length'"),
        ("eta", reals(vr::ETA_N, 1.5), "'eta_n'"),
        ("aoa", reals(vr::ANGLE_OF_ATTACK, 2.0), "'angle_of_attack'"),
        ("band", reals(vr::BAND_HIGH, 40e3), "'band_high'"),
        ("rtol", reals(vr::RTOL, 0.5), "'rtol'"),
        ("ds0", reals(vr::DENSITY_SCALE, 0.0), "'density_scale'"),
        (
            "mass0",
            Params {
                reals: vec![(vr::MASS, 0.0)],
                strings: vec![(vr::SHAPE, "fixed_coefficients")],
            },
            "'mass'",
        ),
        ("planet", strings(vec![(vr::PLANET, "mars")]), "'planet'"),
        ("shape", strings(vec![(vr::SHAPE, "sphere")]), "'shape'"),
        (
            "trans",
            strings(vec![(vr::TRANSITIONAL_MODEL, "cubic")]),
            "'transitional_model'",
        ),
        (
            "upper",
            strings(vec![(vr::UPPER_ATMOSPHERE, "dusk")]),
            "'upper_atmosphere'",
        ),
        (
            "earth-night",
            strings(vec![(vr::PLANET, "earth"), (vr::UPPER_ATMOSPHERE, "night")]),
            "'upper_atmosphere'",
        ),
        (
            "nofile",
            strings(vec![(vr::ATMOSPHERE_FILE, "/nonexistent/atm.csv")]),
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
        let i = Fmu::instantiate();
        take_log();
        assert_eq!(init(&i, &p), ERROR, "{name}");
        // Outside the declared [min, max]: refused by fmi2SetReal; inside it but invalid
        // (an exclusive bound, a relation between parameters, a keyword): at exit.
        let log = take_log();
        assert!(
            logged(&log, &["fmi2ExitInitializationMode", want])
                || logged(&log, &["fmi2SetReal", want, "is outside"]),
            "{name}: {log:#?}"
        );
    }

    // density_scale outside its declared range [1e-30, 1e3] during the simulation
    for (bad, why) in [
        (0.0, "is outside"),
        (-1.0, "is outside"),
        (1e-308, "is outside"),
        (1e20, "is outside"),
    ] {
        let i = started(&Params::default());
        assert_eq!(i.step(0.0, 60.0), OK);
        take_log();
        assert_eq!(i.set_real(vr::DENSITY_SCALE, bad), ERROR);
        assert_logged(&["'density_scale'", why]);
    }
    let i = started(&Params::default());
    take_log();
    assert_eq!(i.set_real(vr::DENSITY_SCALE, f64::NAN), ERROR);
    assert_logged(&["'density_scale'", "finite"]);

    // doStep with a wrong communication point or a non-positive step
    let i = started(&Params::default());
    assert_eq!(i.step(0.0, 60.0), OK);
    take_log();
    assert_eq!(i.step(0.0, 60.0), ERROR);
    assert_logged(&["currentCommunicationPoint 0"]);
    for h in [0.0, -60.0, f64::NAN] {
        let i = started(&Params::default());
        take_log();
        assert_eq!(i.step(0.0, h), ERROR);
        assert_logged(&["communicationStepSize"]);
    }

    // a malformed atmosphere table: the message names file, line and column
    let dir = std::env::temp_dir().join(format!("aem-entry-abi-{}", std::process::id()));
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
    let i = Fmu::instantiate();
    take_log();
    assert_eq!(init(&i, &p), ERROR);
    assert_logged(&[csv.to_str().unwrap(), ":3:", "density_kg_m3", "'oops'"]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn user_atmosphere_file_and_other_options_run() {
    // a user table = the built-in Venus table copied to a file gives the same descent
    let dir = std::env::temp_dir().join(format!("aem-entry-abi-atm-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("vira.csv");
    std::fs::copy(
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../model/data/vira_venus.csv"
        ),
        &csv,
    )
    .unwrap();
    let p = Params {
        strings: vec![(vr::ATMOSPHERE_FILE, csv.to_str().unwrap())],
        ..Default::default()
    };
    let ra = run_fmu(&started(&p), 0.0, 3600.0, 3e5, |_| true);
    let rb = run_fmu(&started(&Params::default()), 0.0, 3600.0, 3e5, |_| true);
    assert_eq!(bits(&ra), bits(&rb));
    let _ = std::fs::remove_dir_all(&dir);

    // night side, sine-squared bridge, Earth and the ARD all initialize and land
    let ard = Params {
        reals: vec![
            (vr::H0, 120e3),
            (vr::V0, 7500.0),
            (vr::GAMMA0, 1.4f64.to_radians()),
        ],
        strings: vec![(vr::PLANET, "earth"), (vr::SHAPE, "fixed_coefficients")],
    };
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
        ("ard", ard.clone()),
    ];
    for (name, p) in cases {
        let r = run_fmu(&started(&p), 0.0, 60.0, 1e6, |_| false);
        let last = &r.last().unwrap().1;
        assert_eq!(last[IMPACT], 1.0, "{name} did not land");
    }
    // the ARD against the library case
    let r = run_fmu(&started(&ard), 0.0, 10.0, 1e6, |_| false);
    let mut sim = EntrySim::new(&EntryConfig::ard_earth()).unwrap();
    sim.advance_to(1e6).unwrap();
    assert_rows_close("ARD impact", r[0].0, &r[0].1, &lib_row(&sim), 1e-9);
}

/// planet = "custom" with Mars's constants and the coarse Mars table: the FMU lands where the
/// library does with `Planet::custom`; `surface_gravity` < 0 is refused by fmi2SetReal (min 0);
/// the same table on the default planet (Venus's constants, the old behaviour) lands far sooner.
#[test]
fn a_custom_planet_flies_its_constants() {
    let mars = Params {
        reals: vec![
            (vr::PLANET_RADIUS, 3389.5e3),
            (vr::SURFACE_GRAVITY, 3.71),
            (vr::V0, 3470.0),
        ],
        strings: vec![(vr::PLANET, "custom"), (vr::ATMOSPHERE_FILE, MARS_CSV)],
    };
    take_log();
    let i = started(&mars);
    assert_logged(&["planet custom: R0 = 3389500 m, g0 = 3.71 m/s2", MARS_CSV]);
    let r = run_fmu(&i, 0.0, 60.0, 1e6, |_| false);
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
    let t_mars = r[0].1[TIME_TO_GROUND];
    assert!(t_mars > 1.4 * 3600.0 && t_mars < 1.8 * 3600.0, "{t_mars}");

    take_log();
    let venus = started(&Params {
        reals: vec![(vr::V0, 3470.0)],
        strings: vec![(vr::ATMOSPHERE_FILE, MARS_CSV)],
    });
    assert_logged(&["planet venus: R0 = 6051800 m, g0 = 8.87 m/s2"]);
    let rv = run_fmu(&venus, 0.0, 60.0, 1e6, |_| false);
    assert!(
        rv[0].1[TIME_TO_GROUND] < 0.7 * t_mars,
        "{} vs {t_mars}",
        rv[0].1[TIME_TO_GROUND]
    );

    let bad = Fmu::instantiate();
    entered(&bad);
    take_log();
    assert_eq!(bad.set_real(vr::SURFACE_GRAVITY, -3.71), ERROR);
    assert_logged(&["'surface_gravity'"]);
}

#[test]
fn four_threads_match_serial_runs() {
    let th = [15e-6, 25e-6, 50e-6, 100e-6];
    let one = |k: usize| {
        let p = Params {
            reals: vec![(vr::THICKNESS, th[k])],
            ..Default::default()
        };
        run_fmu(&started(&p), 0.0, 120.0, 1e6, |_| true)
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

#[test]
fn start_time_and_reset() {
    let fmu = Fmu::instantiate();
    assert_eq!(fmu.setup_experiment(None, 1000.0, None), OK);
    assert_eq!(fmu.enter(), OK);
    assert_eq!(fmu.exit(), OK);
    let mut cfg = EntryConfig::chipsat_venus();
    cfg.t0_s = 1000.0;
    let mut sim = EntrySim::new(&cfg).unwrap();
    let Advance::Impact(ti) = sim.advance_to(1e6).unwrap() else {
        panic!("no impact")
    };
    assert_eq!(fmu.step(1000.0, 1e6), DISCARD);
    let (st, lst) = fmu.last_successful_time();
    assert_eq!(st, OK);
    assert!(close(lst, ti, 1e-9), "{lst} vs {ti}");
    let ttg = fmu.real(vr::TIME_TO_GROUND);
    assert!(close(ttg, ti - 1000.0, 1e-9), "time_to_ground {ttg}");

    // fmi2Reset: back to the start values, and the same descent again
    assert_eq!(fmu.reset(), OK);
    assert_eq!(init(&fmu, &Params::default()), OK);
    let first = run_fmu(&fmu, 0.0, 3600.0, 3e5, |_| true);
    assert_eq!(fmu.reset(), OK);
    assert_eq!(init(&fmu, &Params::default()), OK);
    let second = run_fmu(&fmu, 0.0, 3600.0, 3e5, |_| true);
    assert_eq!(bits(&first), bits(&second));
    assert_eq!(first.last().unwrap().1[IMPACT], 1.0);
}
