//! How a ChipSatEntry run ends besides impact: an escape (the Boolean output `escaped`, a
//! discarded step with termination and a log line saying why) and a start above the top of
//! the atmosphere table (a logged warning; an error past 3 scale heights).

mod common;
use std::path::Path;
use std::sync::Arc;

use aem_chipsat_entry::vr;
use aem_model::{Advance, Atmosphere, EntryConfig, EntrySim, ModelError, Planet, Vehicle};
use common::*;

/// The chip (100 µm × 1 cm) over the Earth from 200 km at 11 km/s, climbing at 5°.
fn escaping_chip() -> EntryConfig {
    let mut cfg = EntryConfig::chipsat_earth();
    if let Vehicle::FlatPlate { thickness_m, .. } = &mut cfg.vehicle {
        *thickness_m = 100e-6;
    }
    cfg.h0_m = 200e3;
    cfg.v0_m_s = 11e3;
    cfg.gamma0_rad = (-5.0f64).to_radians();
    cfg
}

fn initialized(reals: &[(u32, f64)], strings: &[(u32, &str)]) -> (Fmu, u32) {
    let fmu = Fmu::instantiate();
    assert_eq!(fmu.setup_experiment(None, 0.0, None), OK);
    assert_eq!(fmu.enter(), OK);
    for (v, x) in reals {
        assert_eq!(fmu.set_real(*v, *x), OK);
    }
    for (v, s) in strings {
        assert_eq!(fmu.set_string(*v, s), OK);
    }
    let st = fmu.exit();
    (fmu, st)
}

#[test]
fn an_escape_ends_the_run_like_impact_with_escaped_true() {
    let cfg = escaping_chip();
    let mut sim = EntrySim::new(&cfg).unwrap();
    let Advance::Escaped(t_lib) = sim.advance_to(1e6).unwrap() else {
        panic!("the library's run does not escape")
    };
    let why = sim.metrics().escape.as_ref().unwrap().reason();

    take_log();
    let (fmu, st) = initialized(
        &[
            (vr::THICKNESS, 100e-6),
            (vr::H0, 200e3),
            (vr::V0, 11e3),
            (vr::GAMMA0, cfg.gamma0_rad),
        ],
        &[(vr::PLANET, "earth")],
    );
    assert_eq!(st, OK, "{:#?}", take_log());
    assert!(!fmu.boolean(vr::ESCAPED));
    let mut t = 0.0;
    loop {
        match fmu.step(t, 60.0) {
            OK => t += 60.0,
            DISCARD => break,
            s => panic!("doStep({t}): {s}: {:#?}", take_log()),
        }
        assert!(!fmu.boolean(vr::ESCAPED), "escaped before the end, at {t}");
        assert!(t < 1e4, "no end");
    }
    assert_eq!(fmu.terminated(), (OK, true));
    let (st, lst) = fmu.last_successful_time();
    assert_eq!(st, OK);
    assert!((lst - t_lib).abs() <= 1e-9 * t_lib, "{lst} vs {t_lib}");
    assert!(fmu.boolean(vr::ESCAPED));
    assert!(!fmu.boolean(vr::IMPACT));
    assert_eq!(fmu.real(vr::TIME_TO_GROUND), -1.0);
    assert!((fmu.real(vr::ALTITUDE) - 1000e3).abs() < 1e-3);
    assert_logged(&[&format!("escaped at t = {t_lib} s: {why}")]);
    assert!(
        why.starts_with("climbing above the atmosphere towards an apoapsis of "),
        "{why}"
    );
    // no further step
    take_log();
    assert_eq!(fmu.step(lst, 60.0), ERROR);
    assert_logged(&["fmi2DoStep", "terminated"]);
}

#[test]
fn the_paper_descent_is_not_an_escape() {
    let (fmu, st) = initialized(&[], &[]);
    assert_eq!(st, OK);
    let mut t = 0.0;
    while fmu.step(t, 3600.0) == OK {
        t += 3600.0;
    }
    assert_eq!(fmu.terminated(), (OK, true));
    assert!(fmu.boolean(vr::IMPACT));
    assert!(!fmu.boolean(vr::ESCAPED));
}

/// Mars's exponential table: 0–150 km, scale height 11.1 km (the library's reading of it).
fn mars_table() -> Arc<Atmosphere> {
    Arc::new(Atmosphere::from_csv_file(Path::new(MARS_CSV)).unwrap())
}

#[test]
fn a_start_above_the_table_is_warned_at_initialization_and_refused_past_the_limit() {
    let atm = mars_table();
    assert!((atm.top_scale_height_m() / 11.1e3 - 1.0).abs() < 1e-6);
    let mars = |h0: f64| EntryConfig {
        planet: Planet::custom("custom", 3389.5e3, 3.71),
        atmosphere: atm.clone(),
        h0_m: h0,
        v0_m_s: 3470.0,
        ..EntryConfig::chipsat_venus()
    };
    let reals = |h0: f64| {
        vec![
            (vr::PLANET_RADIUS, 3389.5e3),
            (vr::SURFACE_GRAVITY, 3.71),
            (vr::V0, 3470.0),
            (vr::H0, h0),
        ]
    };
    let strings = [(vr::PLANET, "custom"), (vr::ATMOSPHERE_FILE, MARS_CSV)];
    // 20 km above the top (1.8 scale heights): a warning, the library's
    let warning = EntrySim::new(&mars(170e3)).unwrap().metrics().warnings[0].clone();
    assert!(
        warning.starts_with("the chip starts 20 km above the top of atmosphere table '")
            && warning.ends_with(
                "mars_exponential.csv' (150 km): density, pressure and mean free path there are extrapolated exponentially with the top interval's scale height 11.1 km (1.8 scale heights)"
            ),
        "{warning}"
    );
    take_log();
    let (_fmu, st) = initialized(&reals(170e3), &strings);
    assert_eq!(st, OK, "{:#?}", take_log());
    let log = take_log();
    let warned: Vec<_> = log
        .iter()
        .filter(|(_, m)| m.contains(warning.as_str()))
        .collect();
    assert_eq!(warned.len(), 1, "{log:#?}");
    assert_eq!(warned[0].1, format!("ChipSatEntry: {warning}"));
    // 50 km above it (4.5 scale heights): fmi2Error, with the library's message
    let ModelError::Extrapolation(x) = EntrySim::new(&mars(200e3)).err().unwrap() else {
        panic!("no extrapolation error")
    };
    assert_eq!(x.above_top_m, 50e3);
    take_log();
    let (_fmu, st) = initialized(&reals(200e3), &strings);
    assert_eq!(st, ERROR);
    assert_logged(&[
        "the chip starts 50 km above the top",
        "more than the limit of 3 scale heights (33.3 km)",
    ]);
}

#[test]
fn a_start_that_escapes_says_so_at_initialization_and_ends_at_the_first_step() {
    // Venus from the top of VIRA (150 km), level at 10.5 km/s: above the escape speed there
    // (10.236 km/s).
    take_log();
    let (fmu, st) = initialized(&[(vr::V0, 10.5e3)], &[]);
    assert_eq!(st, OK, "{:#?}", take_log());
    assert!(fmu.boolean(vr::ESCAPED));
    assert_logged(&[
        "ChipSatEntry: the start escapes: climbing above the atmosphere with specific orbital energy ",
        " J/kg > 0 (unbound) at t = 0 s, h = 150 km, v = 10500 m/s; the first step ends at once",
    ]);
    assert_eq!(fmu.step(0.0, 60.0), DISCARD);
    assert_eq!(fmu.terminated(), (OK, true));
    assert_eq!(fmu.last_successful_time(), (OK, 0.0));
    assert_eq!(fmu.real(vr::ALTITUDE), 150e3);
}
