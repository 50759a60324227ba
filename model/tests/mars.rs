//! A custom planet (Mars) with a user atmosphere table: `model/data/mars_exponential.csv`, an
//! isothermal exponential profile (ρ = 0.020 exp(−h / 11.1 km) kg/m³, T = 210 K; see
//! `model/data/PROVENANCE.md`), R0 = 3389.5 km, g0 = 3.71 m/s² (NASA Mars Fact Sheet).

use std::path::Path;
use std::sync::Arc;

use aem_model::{simulate, Atmosphere, EntryConfig, Metrics, Planet, Regime};

const RHO0: f64 = 0.020;
const H: f64 = 11.1e3;
const R_MARS: f64 = 3_389_500.0;
const G_MARS: f64 = 3.71;

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

fn mars_table() -> Arc<Atmosphere> {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/mars_exponential.csv");
    Arc::new(Atmosphere::from_csv_file(&p).unwrap())
}

fn mars() -> Planet {
    Planet::custom("mars", R_MARS, G_MARS)
}

/// The paper's 25 µm × 1 cm silicon chip, face on, entering the Mars table on `planet` from
/// 150 km at about the circular speed there (3.47 km/s), γ0 = 0.
fn chip_on(planet: Planet) -> EntryConfig {
    EntryConfig {
        planet,
        atmosphere: mars_table(),
        v0_m_s: 3470.0,
        band_low_m: 5e3,
        band_high_m: 10e3,
        ..EntryConfig::chipsat_venus()
    }
}

#[test]
fn the_mars_table_is_the_exponential_profile() {
    let atm = mars_table();
    for h in [0.0, 2_500.0, 47_300.0, 100e3, 150e3, 170e3] {
        let s = atm.at(h).unwrap();
        // between the nodes too (log-linear interpolation of an exponential is exact), and
        // above the top (the top interval's scale height is H)
        let rho = RHO0 * (-h / H).exp();
        assert!(
            rel(s.density_kg_m3, rho) < 1e-9,
            "rho({h}) = {}",
            s.density_kg_m3
        );
        assert!(rel(s.pressure_Pa, rho * s.gas_constant_J_kgK * 210.0) < 1e-8);
        assert_eq!(s.temperature_K, 210.0);
        assert!(rel(s.sound_speed_m_s, 231.4771) < 1e-6);
        // hard-sphere CO2: λρ = M / (√2 π d² N_A) with d = 3.941e-10 m
        let lam_rho = 43.34e-3
            / (std::f64::consts::SQRT_2
                * std::f64::consts::PI
                * 3.941e-10f64.powi(2)
                * 6.02214076e23);
        assert!(rel(s.mean_free_path_m * s.density_kg_m3, lam_rho) < 1e-9);
    }
    // Kn = λ / 1 cm = 10 and 0.1 where ρ = λρ / 0.1 m and λρ / 1e-3 m.
    let lam_rho = atm.at(0.0).unwrap().mean_free_path_m * RHO0;
    let h10 = atm.altitude_of_ln_mean_free_path(0.1f64.ln(), 1e6).unwrap();
    let h01 = atm
        .altitude_of_ln_mean_free_path(1e-3f64.ln(), 1e6)
        .unwrap();
    assert!(
        (h10 - H * (RHO0 / (lam_rho / 0.1)).ln()).abs() < 1e-3,
        "{h10}"
    );
    assert!(
        (h01 - H * (RHO0 / (lam_rho / 1e-3)).ln()).abs() < 1e-3,
        "{h01}"
    );
    assert!((h10 - 109.5e3).abs() < 100.0 && (h01 - 58.3e3).abs() < 100.0);
}

/// Without drag (density × 1e-30) a vertical drop from 100 km keeps v²/2 − g0 R0²/(R0 + h):
/// the speed at 50 and 10 km is the energy result with Mars's constants. The same drop on
/// Venus's constants (the old behaviour of a Mars table without planet constants) is faster by
/// about √(g_venus / g_mars).
#[test]
fn a_vacuum_drop_obeys_the_custom_gravity() {
    let drop = |planet: Planet| {
        let cfg = EntryConfig {
            h0_m: 100e3,
            v0_m_s: 1.0,
            gamma0_rad: std::f64::consts::FRAC_PI_2,
            density_scale: 1e-30,
            rtol: 1e-10,
            event_altitudes_m: vec![50e3, 10e3],
            ..chip_on(planet)
        };
        let (m, _) = simulate(&cfg, 1e4, None, |_| {}).unwrap();
        let mu = cfg.planet.g0_m_s2 * cfg.planet.radius_m.powi(2);
        let r = |h: f64| cfg.planet.radius_m + h;
        for (k, h) in [50e3, 10e3].into_iter().enumerate() {
            let c = m.altitude_crossings[k].expect("crossed");
            let v = (1.0 + 2.0 * mu * (1.0 / r(h) - 1.0 / r(100e3))).sqrt();
            assert!(
                rel(c.speed_m_s, v) < 1e-7,
                "{}: {} vs {v}",
                cfg.planet.name,
                c.speed_m_s
            );
        }
        m.altitude_crossings[1].unwrap().speed_m_s
    };
    let v_mars = drop(mars());
    let v_venus = drop(Planet::venus());
    assert!((v_mars - 804.2).abs() < 0.1, "{v_mars}");
    assert!(v_venus / v_mars > 1.5, "{v_venus} vs {v_mars}");
}

/// The terminal speed of a continuum-regime plate: v_t(h) = √(2 m g(h) / (ρ(h) C_D A)).
fn terminal_speed(cfg: &EntryConfig, h: f64) -> f64 {
    let (m, a) = (cfg.vehicle.mass_kg(), cfg.vehicle.reference_area_m2());
    let rho = RHO0 * (-h / H).exp();
    (2.0 * m * cfg.planet.gravity_m_s2(h) / (rho * cfg.cd_continuum * a)).sqrt()
}

fn run(cfg: &EntryConfig) -> Metrics {
    let mut last_regime = None;
    let (m, _) = simulate(cfg, 1e6, None, |o| last_regime = Some(o.regime)).unwrap();
    assert_eq!(last_regime, Some(Regime::Continuum));
    m
}

/// Near the ground the chip falls at the terminal speed of Mars's gravity and density (4.1 m/s
/// at the surface); 40 km → ground takes ∫ dh / v_t(h); on Venus's
/// constants the same table gives √(g_venus / g_mars) ≈ 1.55 × the speed.
#[test]
fn terminal_descent_uses_the_custom_gravity() {
    let mut cfg = chip_on(mars());
    cfg.event_altitudes_m = vec![40e3, 1e3];
    let m = run(&cfg);
    let c1 = m.altitude_crossings[1].unwrap();
    let vt1 = terminal_speed(&cfg, 1e3);
    assert!(rel(c1.speed_m_s, vt1) < 1e-3, "{} vs {vt1}", c1.speed_m_s);
    assert!((terminal_speed(&cfg, 0.0) - 4.11).abs() < 0.01);
    // 1/v_t(h) = (1 + h/R0) exp(-h/2H) / v_t(0): the integral from 0 to 40 km in closed form
    let (l, a) = (2.0 * H, 40e3 / (2.0 * H));
    let fall = (l * (1.0 - (-a).exp()) + l * l * (1.0 - (-a).exp() * (1.0 + a)) / R_MARS)
        / terminal_speed(&cfg, 0.0);
    let c40 = m.altitude_crossings[0].unwrap();
    let t_descent = m.time_to_ground_s.unwrap() - c40.time_s;
    assert!(rel(t_descent, fall) < 2e-3, "{t_descent} vs {fall}");
    // Kn = 0.1 of the 1 cm plate is where the table puts it.
    assert!((m.kn01_altitude_m.unwrap() - 58.3e3).abs() < 200.0);

    let mut venus = chip_on(Planet::venus());
    venus.event_altitudes_m = vec![40e3, 1e3];
    let mv = run(&venus);
    let ratio = mv.altitude_crossings[1].unwrap().speed_m_s / c1.speed_m_s;
    let want = (venus.planet.gravity_m_s2(1e3) / cfg.planet.gravity_m_s2(1e3)).sqrt();
    assert!(rel(ratio, want) < 2e-3, "{ratio} vs {want}");
    assert!(mv.time_to_ground_s.unwrap() < 0.7 * m.time_to_ground_s.unwrap());
}
