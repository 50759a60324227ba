//! How a run ends (impact, escape, time limit) and the atmosphere table's extrapolation limit.

use std::sync::Arc;

use aem_model::{
    simulate, Atmosphere, EntryConfig, EntryOutputs, ModelError, Outcome, Vehicle,
    ESCAPE_CEILING_RADII,
};

/// The user's chip of the issue: a 100 µm × 1 cm silicon plate over the Earth from 200 km
/// with speed `v0_m_s` and flight-path angle `gamma0_deg` (positive below the horizontal).
fn earth_chip(v0_m_s: f64, gamma0_deg: f64) -> EntryConfig {
    let mut cfg = EntryConfig::chipsat_earth();
    if let Vehicle::FlatPlate { thickness_m, .. } = &mut cfg.vehicle {
        *thickness_m = 100e-6;
    }
    cfg.h0_m = 200e3;
    cfg.v0_m_s = v0_m_s;
    cfg.gamma0_rad = gamma0_deg.to_radians();
    cfg
}

/// The planet's radius R0 and gravitational parameter μ = g0 R0².
fn r0_mu(cfg: &EntryConfig) -> (f64, f64) {
    let r0 = cfg.planet.radius_m;
    (r0, cfg.planet.g0_m_s2 * r0 * r0)
}

/// v²/2 − μ/(R0 + h) at the state of `o` [J/kg].
fn specific_energy(cfg: &EntryConfig, o: &EntryOutputs) -> f64 {
    let (r0, mu) = r0_mu(cfg);
    0.5 * o.velocity_m_s.powi(2) - mu / (r0 + o.altitude_m)
}

/// Altitude of the apoapsis of the Kepler orbit through the state of `o` [m].
fn kepler_apoapsis_altitude_m(cfg: &EntryConfig, o: &EntryOutputs) -> f64 {
    let (r0, mu) = r0_mu(cfg);
    let r = r0 + o.altitude_m;
    let energy = specific_energy(cfg, o);
    let l = r * o.velocity_m_s * o.flight_path_angle_rad.cos();
    let a = -mu / (2.0 * energy);
    let e = (1.0 + 2.0 * energy * l * l / (mu * mu)).sqrt();
    a * (1.0 + e) - r0
}

fn run(cfg: &EntryConfig, t_max_s: f64) -> (aem_model::Metrics, Vec<EntryOutputs>) {
    let mut rows = Vec::new();
    let (m, _) = simulate(cfg, t_max_s, None, |o| rows.push(*o)).unwrap();
    (m, rows)
}

#[test]
fn the_users_chip_climbing_at_11_km_s_escapes_at_the_table_top() {
    // γ0 = −5°: climbing (γ is positive below the horizontal); +5° dives in first.
    let cfg = earth_chip(11e3, -5.0);
    let (m, rows) = run(&cfg, 1e6);
    assert_eq!(m.outcome, Some(Outcome::Escaped));
    let e = m.escape.clone().expect("the escape is recorded");
    // it stops where it climbs through the top of USSA 1976 (1000 km), not at 4.2e9 m
    let last = rows.last().unwrap();
    assert!(
        (last.altitude_m - 1000e3).abs() < 1e-3,
        "{}",
        last.altitude_m
    );
    assert_eq!(e.altitude_m, last.altitude_m);
    assert_eq!(e.time_s, last.time_s);
    assert_eq!(m.time_to_ground_s, None);
    // bound (E < 0) but its apoapsis is beyond the ceiling of 100 Earth radii
    assert!(e.specific_energy_J_kg < 0.0, "{}", e.specific_energy_J_kg);
    assert_eq!(e.ceiling_altitude_m, ESCAPE_CEILING_RADII * 6371e3);
    let apo = e.apoapsis_altitude_m.unwrap();
    assert!(
        (apo - kepler_apoapsis_altitude_m(&cfg, last)).abs() < 1e-6 * apo,
        "{apo}"
    );
    assert!(apo > 5.0 * e.ceiling_altitude_m, "{apo}");
    assert!((apo / 3.2251e9 - 1.0).abs() < 1e-4, "{apo}");
    assert_eq!(
        e.reason(),
        "climbing above the atmosphere towards an apoapsis of 3225000 km, beyond the escape ceiling of 637100 km (100 planet radii) at t = 341.721 s, h = 1000 km, v = 10380.7 m/s"
    );
    assert!(m.warnings.is_empty(), "{:?}", m.warnings);
}

#[test]
fn in_vacuum_the_escape_apoapsis_is_keplers_from_the_start() {
    let mut cfg = earth_chip(11e3, -5.0);
    cfg.density_scale = 1e-30;
    cfg.rtol = 1e-11;
    let (m, rows) = run(&cfg, 1e6);
    assert_eq!(m.outcome, Some(Outcome::Escaped));
    let apo = m.escape.unwrap().apoapsis_altitude_m.unwrap();
    let from_start = kepler_apoapsis_altitude_m(&cfg, &rows[0]);
    // 5.188e9 m: r v cos γ and the energy at 200 km, 11 km/s, −5°
    assert!((from_start / 5.18806e9 - 1.0).abs() < 1e-5, "{from_start}");
    assert!(
        (apo / from_start - 1.0).abs() < 1e-6,
        "{apo} vs {from_start}"
    );
}

#[test]
fn an_unbound_chip_escapes_by_its_positive_energy() {
    let cfg = earth_chip(12e3, -5.0);
    let (m, rows) = run(&cfg, 1e6);
    assert_eq!(m.outcome, Some(Outcome::Escaped));
    let e = m.escape.unwrap();
    assert_eq!(e.apoapsis_altitude_m, None);
    let energy = specific_energy(&cfg, rows.last().unwrap());
    assert!((e.specific_energy_J_kg - energy).abs() < 1e-9 * energy.abs());
    assert!(energy > 0.0);
    assert!((energy / 1.137e7 - 1.0).abs() < 1e-3, "{energy}");
    assert_eq!(
        e.reason(),
        "climbing above the atmosphere with specific orbital energy 11370000 J/kg > 0 (unbound) at t = 294.881 s, h = 1000 km, v = 11434.3 m/s"
    );
}

#[test]
fn a_bound_skip_out_below_escape_speed_comes_back_and_is_not_escaped() {
    // 10 km/s at 200 km is below the escape speed there (11.0 km/s): up to ~23600 km above
    // the table's top and back.
    let cfg = earth_chip(10e3, -5.0);
    let (m, rows) = run(&cfg, 1e6);
    assert_eq!(m.outcome, Some(Outcome::Impact));
    assert_eq!(m.escape, None);
    assert!(m.time_to_ground_s.unwrap() > 20e3);
    let top_m = rows.iter().map(|o| o.altitude_m).fold(0.0, f64::max);
    let from_start = kepler_apoapsis_altitude_m(&cfg, &rows[0]);
    // drag at 200–1000 km lowers it a little (0.6 %)
    assert!(
        top_m < from_start && top_m > 0.99 * from_start,
        "{top_m} vs {from_start}"
    );
    // warned once, with the apoapsis above the table's top and its scale height
    assert_eq!(m.warnings.len(), 1, "{:?}", m.warnings);
    assert_eq!(
        m.warnings,
        ["the chip climbs to 23610 km above the top of atmosphere table 'ussa1976_earth.csv' (1000 km, the apoapsis of its orbit): density, pressure and mean free path there are extrapolated exponentially with the top interval's scale height 240.2 km (98.3 scale heights)"]
    );
}

#[test]
fn the_time_limit_is_an_outcome_and_an_unreached_band_is_none() {
    let cfg = EntryConfig::chipsat_venus();
    let (m, _) = run(&cfg, 100.0);
    assert_eq!(m.outcome, Some(Outcome::TimeLimit));
    assert_eq!(m.final_time_s, 100.0);
    assert_eq!(m.band_entry_time_s, None);
    assert_eq!(m.useful_time_s, 0.0);
    let json = serde_json::to_value(&m).unwrap();
    assert_eq!(json["outcome"], "time_limit");
    let (full, _) = run(&cfg, 1e6);
    assert_eq!(full.outcome, Some(Outcome::Impact));
    assert_eq!(serde_json::to_value(&full).unwrap()["outcome"], "impact");
    let entry = full.band_entry_time_s.unwrap();
    // the band's top (51 km) is reached after the entry pulse, before the 1.61 h in the band
    assert!(entry > 400.0 && entry < full.time_to_ground_s.unwrap() - full.useful_time_s);
}

/// An isothermal exponential table 0–10 km with scale height 8 km (Earth-like).
fn low_table() -> Arc<Atmosphere> {
    let mut csv =
        String::from("altitude_km,temperature_K,pressure_Pa,density_kg_m3,mean_free_path_m\n");
    for h in [0.0f64, 5.0, 10.0] {
        let f = (-h / 8.0).exp();
        csv += &format!("{h},288,{},{},{}\n", 101325.0 * f, 1.225 * f, 6.6e-8 / f);
    }
    Arc::new(Atmosphere::from_csv_str("low.csv", &csv).unwrap())
}

#[test]
fn a_start_above_the_table_warns_once_and_errs_past_three_scale_heights() {
    let atm = low_table();
    assert!((atm.top_scale_height_m() - 8e3).abs() < 1e-9);
    let mut cfg = EntryConfig::chipsat_earth();
    cfg.atmosphere = atm;
    cfg.h0_m = 150e3;
    cfg.v0_m_s = 7800.0;
    let e = simulate(&cfg, 10.0, None, |_| {}).unwrap_err();
    let ModelError::Extrapolation(x) = &e else {
        panic!("{e}")
    };
    assert_eq!((x.above_top_m, x.climbing), (140e3, false));
    assert_eq!(
        e.to_string(),
        "the chip starts 140 km above the top of atmosphere table 'low.csv' (10 km): density, pressure and mean free path there are extrapolated exponentially with the top interval's scale height 8 km (17.5 scale heights), more than the limit of 3 scale heights (24 km): extend the table upwards or start lower"
    );
    // 20 km above the top (2.5 H): a warning
    cfg.h0_m = 30e3;
    cfg.v0_m_s = 100.0;
    let (m, _) = simulate(&cfg, 1.0, None, |_| {}).unwrap();
    assert_eq!(
        m.warnings,
        ["the chip starts 20 km above the top of atmosphere table 'low.csv' (10 km): density, pressure and mean free path there are extrapolated exponentially with the top interval's scale height 8 km (2.5 scale heights)"]
    );
    // inside the table: none
    cfg.h0_m = 9e3;
    assert!(simulate(&cfg, 1.0, None, |_| {})
        .unwrap()
        .0
        .warnings
        .is_empty());
}

#[test]
fn a_start_at_the_top_on_an_escape_orbit_escapes_at_once() {
    // Venus from the top of VIRA (150 km) level at 10.5 km/s: above the escape speed there,
    // sqrt(2 g0 R0^2 / (R0 + h)) = 10.236 km/s; no root could see it (h − top starts at 0).
    let mut cfg = EntryConfig::chipsat_venus();
    cfg.v0_m_s = 10.5e3;
    let (m, rows) = run(&cfg, 1e6);
    assert_eq!(m.outcome, Some(Outcome::Escaped));
    assert_eq!(rows.len(), 1);
    let e = m.escape.unwrap();
    assert_eq!(
        (e.time_s, e.altitude_m, e.apoapsis_altitude_m),
        (0.0, 150e3, None)
    );
    let mu = 8.87 * 6051.8e3f64.powi(2);
    let energy = 0.5 * 10.5e3f64.powi(2) - mu / 6201.8e3;
    assert!(
        (e.specific_energy_J_kg - energy).abs() < 1e-12 * energy,
        "{e:?}"
    );
    // the same start descending (γ0 = 1°) dips into the atmosphere first, losing speed to
    // drag, and escapes when it climbs back through the top
    cfg.gamma0_rad = 1f64.to_radians();
    let (m, _) = run(&cfg, 1e6);
    let e = m.escape.as_ref().expect("it skips out, faster than escape");
    assert!(e.time_s > 30.0 && e.time_s < 50.0, "{e:?}");
    assert!((e.altitude_m - 150e3).abs() < 1e-3, "{e:?}");
    assert!(
        e.speed_m_s < 10.45e3 && e.specific_energy_J_kg > 0.0,
        "{e:?}"
    );
}

/// A call that runs out of its internal-step budget changes nothing (issue #14): in orbit (a
/// 10⁶ kg body with 0.01 m2 of area at 140 km over Venus, horizontal at the circular speed), a
/// 1e15 s advance fails with the budget error, the time and the state are those before the
/// call, and the next advance is bit for bit that of a simulation that never tried.
#[test]
fn a_call_past_the_step_budget_changes_nothing() {
    let mut cfg = EntryConfig::chipsat_venus();
    cfg.vehicle = Vehicle::FixedCoefficients {
        mass_kg: 1e6,
        reference_area_m2: 0.01,
        cd: 2.2,
        cl: 0.0,
    };
    cfg.h0_m = 140e3;
    let (r0, mu) = r0_mu(&cfg);
    cfg.v0_m_s = (mu / (r0 + cfg.h0_m)).sqrt();
    cfg.gamma0_rad = 0.0;
    let mut tried = aem_model::EntrySim::new(&cfg).unwrap();
    let mut fresh = aem_model::EntrySim::new(&cfg).unwrap();
    let (t0, y0) = (tried.time_s(), tried.state());
    let e = tried.advance_to(1e15).unwrap_err();
    assert!(matches!(e, ModelError::StepBudget(_)), "{e}");
    assert_eq!((tried.time_s(), tried.state()), (t0, y0));
    tried.advance_to(100.0).unwrap();
    fresh.advance_to(100.0).unwrap();
    assert_eq!(tried.state(), fresh.state());
    assert_eq!(tried.outputs(), fresh.outputs());
}
