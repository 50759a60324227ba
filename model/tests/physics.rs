//! Tests against analytic solutions and exact properties, needing no paper.

use aem_model::entry::Advance;
use aem_model::{
    simulate, EntryConfig, EntryOutputs, EntrySim, Regime, TransitionalModel, Vehicle,
};

fn set_thickness(cfg: &mut EntryConfig, t: f64) {
    if let Vehicle::FlatPlate { thickness_m, .. } = &mut cfg.vehicle {
        *thickness_m = t;
    }
}

/// With the atmosphere scaled away (ρ × 1e-30) the motion is Keplerian: specific energy
/// v²/2 − g0 R0²/R and angular momentum R v cos γ are conserved to the integration tolerance.
#[test]
fn vacuum_trajectory_conserves_energy_and_angular_momentum() {
    let mut cfg = EntryConfig::chipsat_venus();
    cfg.density_scale = 1e-30;
    cfg.rtol = 1e-11;
    cfg.h0_m = 150e3;
    cfg.v0_m_s = 7300.0; // just above circular speed at 150 km: an ellipse that stays up
    cfg.gamma0_rad = 0.01;
    let mu = cfg.planet.g0_m_s2 * cfg.planet.radius_m.powi(2);
    let r0 = cfg.planet.radius_m;
    let energy = |o: &EntryOutputs| 0.5 * o.velocity_m_s.powi(2) - mu / (r0 + o.altitude_m);
    let momentum =
        |o: &EntryOutputs| (r0 + o.altitude_m) * o.velocity_m_s * o.flight_path_angle_rad.cos();
    let mut rows = Vec::new();
    simulate(&cfg, 3000.0, Some(10.0), |o| rows.push(*o)).unwrap();
    let (e0, l0) = (energy(&rows[0]), momentum(&rows[0]));
    assert_eq!(rows.len(), 301);
    for o in &rows {
        assert!(
            ((energy(o) - e0) / e0).abs() < 1e-8,
            "energy drift at t = {}",
            o.time_s
        );
        assert!(
            ((momentum(o) - l0) / l0).abs() < 1e-8,
            "angular momentum drift at t = {}",
            o.time_s
        );
    }
}

/// In the dense layers the plate falls at its terminal speed sqrt(2 m g / (ρ C_D A)).
#[test]
fn dense_layers_reach_terminal_speed() {
    let cfg = EntryConfig::chipsat_venus();
    let mass = cfg.vehicle.mass_kg();
    let area = cfg.vehicle.reference_area_m2();
    let mut checked = 0;
    simulate(&cfg, 1e6, Some(600.0), |o| {
        if o.altitude_m < 60e3 && o.altitude_m > 5e3 {
            let g = cfg.planet.gravity_m_s2(o.altitude_m);
            let vt = (2.0 * mass * g / (o.density_kg_m3 * o.drag_coefficient * area)).sqrt();
            assert_eq!(o.regime, Regime::Continuum);
            assert!(
                ((o.velocity_m_s - vt) / vt).abs() < 2e-3,
                "v = {} vs terminal {} at h = {}",
                o.velocity_m_s,
                vt,
                o.altitude_m
            );
            checked += 1;
        }
    })
    .unwrap();
    assert!(checked > 100);
}

/// At terminal speed v ∝ sqrt(m) ∝ sqrt(thickness), so the band time scales as thickness^(-1/2).
#[test]
fn useful_time_scales_as_inverse_sqrt_thickness() {
    let band_time = |t: f64| {
        let mut cfg = EntryConfig::chipsat_venus();
        set_thickness(&mut cfg, t);
        simulate(&cfg, 2e6, None, |_| {}).unwrap().0.useful_time_s
    };
    let (t1, t2) = (25e-6, 2.5e-3);
    let ratio = band_time(t1) / band_time(t2);
    assert!(
        (ratio - (t2 / t1).sqrt()).abs() / 10.0 < 2e-3,
        "ratio {ratio}"
    );
}

/// The communication grid does not change the solution: states at common points of a 1 s,
/// 60 s and 3600 s grid agree to the integration tolerance.
#[test]
fn communication_grids_agree_at_common_points() {
    let cfg = EntryConfig::chipsat_venus();
    let grid = |dt: f64| {
        let mut sim = EntrySim::new(&cfg).unwrap();
        let mut at = Vec::new();
        let mut n = 0u64;
        loop {
            n += 1;
            let t = n as f64 * dt;
            let r = sim.advance_to(t).unwrap();
            if (t % 3600.0) == 0.0 {
                at.push(sim.state());
            }
            if let Advance::Impact(_) = r {
                return (at, sim.metrics().clone());
            }
        }
    };
    let (a1, m1) = grid(1.0);
    let (a60, m60) = grid(60.0);
    let (a3600, m3600) = grid(3600.0);
    assert_eq!(a1.len(), 68);
    for k in 0..a1.len() {
        for i in 0..4 {
            let scale = a3600[k][i].abs().max(1.0);
            assert!(
                (a1[k][i] - a3600[k][i]).abs() / scale < 1e-9,
                "state {i} at hour {}",
                k + 1
            );
            assert!(
                (a60[k][i] - a3600[k][i]).abs() / scale < 1e-9,
                "state {i} at hour {}",
                k + 1
            );
        }
    }
    assert_eq!(m1.time_to_ground_s, m3600.time_to_ground_s);
    assert_eq!(m1.useful_time_s, m60.useful_time_s);
    assert_eq!(m1.peak_acceleration_load, m3600.peak_acceleration_load);
}

/// A snapshot restarts the live integrator at the snapshot point, so continuing, restoring into
/// the same simulation and restoring into a fresh one give bit-identical paths.
#[test]
fn snapshot_and_restore_are_bit_identical() {
    let cfg = EntryConfig::chipsat_venus();
    let mut a = EntrySim::new(&cfg).unwrap();
    a.advance_to(400.0).unwrap(); // inside the free-molecular deceleration pulse
    let snap = a.snapshot().unwrap();
    let path = |sim: &mut EntrySim| {
        let mut out = Vec::new();
        for k in 1..=200 {
            sim.advance_to(400.0 + 50.0 * k as f64).unwrap();
            out.push((
                sim.state(),
                sim.outputs().drag_coefficient,
                sim.time_in_band_s(),
            ));
        }
        out
    };
    let pa = path(&mut a);
    a.restore(&snap).unwrap();
    let pa2 = path(&mut a);
    let mut b = EntrySim::new(&cfg).unwrap();
    let json = serde_json::to_string(&snap).unwrap();
    b.restore(&serde_json::from_str(&json).unwrap()).unwrap();
    let pb = path(&mut b);
    assert_eq!(pa, pa2);
    assert_eq!(pa, pb);
}

/// The paper's transitional rule: C_D is continuous at the Kn = 10 crossing and reaches the
/// continuum value at the Kn = 0.1 crossing; the alternative sine-squared bridge is also
/// continuous and changes the mission numbers only slightly. Checked on a 10 ms grid through
/// both crossings, where C_D changes by less than 1e-3 per sample away from them.
#[test]
fn transitional_bridges_are_continuous() {
    for model in [
        TransitionalModel::LinearAltitude,
        TransitionalModel::SineSquaredBridge,
    ] {
        let mut cfg = EntryConfig::chipsat_venus();
        cfg.transitional = model;
        let mut rows = Vec::new();
        simulate(&cfg, 700.0, Some(0.01), |o| rows.push(*o)).unwrap();
        let mut changes = 0;
        for w in rows.windows(2) {
            let jump = (w[1].drag_coefficient - w[0].drag_coefficient).abs();
            assert!(
                jump < 1e-3,
                "{model:?}: C_D jumps by {jump} at t = {} ({:?} -> {:?})",
                w[1].time_s,
                w[0].regime,
                w[1].regime
            );
            changes += (w[0].regime != w[1].regime) as usize;
        }
        assert_eq!(
            changes, 2,
            "{model:?}: both regime changes inside the window"
        );
        let cont = rows.iter().find(|o| o.regime == Regime::Continuum).unwrap();
        assert!((cont.drag_coefficient - 1.28).abs() < 1e-9);
        let (m, _) = simulate(&cfg, 1e6, None, |_| {}).unwrap();
        let hours = m.time_to_ground_s.unwrap() / 3600.0;
        assert!((hours - 68.95).abs() < 0.5, "{model:?}: {hours} h");
    }
}

/// Starting inside the transitional layer is well defined: the frozen Storch value is taken at
/// the initial state, and C_D then goes linearly to the continuum value.
#[test]
fn start_below_the_kn10_altitude() {
    let mut cfg = EntryConfig::chipsat_venus();
    cfg.h0_m = 105e3;
    cfg.v0_m_s = 200.0;
    cfg.gamma0_rad = 1.0;
    let sim = EntrySim::new(&cfg).unwrap();
    let o = sim.outputs();
    assert_eq!(o.regime, Regime::Transitional);
    let atm = cfg.atmosphere.at(105e3).unwrap();
    let vw = (std::f64::consts::PI * atm.gas_constant_J_kgK * atm.temperature_K / 2.0).sqrt();
    let storch = 2.0 + 2.0 * vw / 200.0;
    // Linear in altitude between h(Kn=10) (Storch value) and h(Kn=0.1) (1.28).
    let h10 = cfg
        .atmosphere
        .altitude_of_ln_mean_free_path((0.1f64).ln(), 400e3)
        .unwrap();
    let h01 = cfg
        .atmosphere
        .altitude_of_ln_mean_free_path((0.001f64).ln(), h10)
        .unwrap();
    let w = (105e3 - h01) / (h10 - h01);
    assert!((o.drag_coefficient - (1.28 + (storch - 1.28) * w)).abs() < 1e-12);
    let (m, _) = simulate(&cfg, 1e6, None, |_| {}).unwrap();
    assert!(m.kn10_altitude_m.is_none());
    assert!((m.kn01_altitude_m.unwrap() - h01).abs() < 1.0);
}

/// The density scale factor: a denser atmosphere decelerates higher up, and the change is
/// honoured mid-flight.
#[test]
fn density_scale_moves_the_deceleration_up() {
    let mut cfg = EntryConfig::chipsat_venus();
    let base = simulate(&cfg, 1e6, None, |_| {}).unwrap().0;
    cfg.density_scale = 2.0;
    let dense = simulate(&cfg, 1e6, None, |_| {}).unwrap().0;
    assert!(dense.peak_acceleration_altitude_m > base.peak_acceleration_altitude_m + 2e3);
    // Kn = λ / (s L): doubling the density lowers λ, so Kn = 10 is crossed higher.
    assert!(dense.kn10_altitude_m.unwrap() > base.kn10_altitude_m.unwrap());
    // At terminal speed the band time scales as sqrt(s).
    let r = dense.useful_time_s / base.useful_time_s;
    assert!((r - 2f64.sqrt()).abs() < 0.01, "{r}");

    let mut sim = EntrySim::new(&EntryConfig::chipsat_venus()).unwrap();
    sim.advance_to(1000.0).unwrap();
    assert!(sim.set_density_scale(f64::NAN).is_err());
    assert!(sim.set_density_scale(0.0).is_err());
    sim.set_density_scale(2.0).unwrap();
    assert!(
        (sim.outputs().density_kg_m3 / cfg.atmosphere.at(sim.state()[0]).unwrap().density_kg_m3
            - 2.0)
            .abs()
            < 1e-12
    );
}

/// A change of a configuration (one invalid parameter).
type Mutation = Box<dyn Fn(&mut EntryConfig)>;

#[test]
fn invalid_parameters_are_named() {
    let cases: Vec<(&str, Mutation)> = vec![
        ("thickness", Box::new(|c| set_thickness(c, 0.0))),
        ("thickness", Box::new(|c| set_thickness(c, f64::NAN))),
        ("v0", Box::new(|c| c.v0_m_s = -1.0)),
        ("h0", Box::new(|c| c.h0_m = -5.0)),
        ("band_high", Box::new(|c| c.band_high_m = 40e3)),
        (
            "density_scale",
            Box::new(|c| c.density_scale = f64::INFINITY),
        ),
        ("rtol", Box::new(|c| c.rtol = 0.0)),
    ];
    for (name, f) in cases {
        let mut cfg = EntryConfig::chipsat_venus();
        f(&mut cfg);
        match EntrySim::new(&cfg) {
            Err(aem_model::ModelError::InvalidParameter { name: n, .. }) => assert_eq!(n, name),
            Err(e) => panic!("{name}: unexpected error {e}"),
            Ok(_) => panic!("{name}: accepted"),
        }
    }
}

/// Solver statistics of the reference Venus descent, pinned (a snapshot test in the style of
/// diffsol): a change in the model or the wrapper that alters the integration shows up here.
#[test]
fn venus_descent_solver_statistics_are_pinned() {
    let (_, stats) = simulate(&EntryConfig::chipsat_venus(), 1e6, None, |_| {}).unwrap();
    assert_eq!((stats.steps, stats.rhs_evals), (3964, 6432), "{stats:?}");
}

/// A heat shield adds its areal mass m_s: the dynamics sees only (ρ t + m_s) per area, so a
/// shielded plate flies exactly like a bare one of density ρ + m_s / t; and it is heavier
/// than the bare chip, so it falls faster and decelerates lower.
#[test]
fn a_heat_shield_adds_its_areal_mass() {
    let m_s = 0.1; // 1 mm of 100 kg/m3 aerogel
    let mut shielded = EntryConfig::chipsat_venus();
    if let Vehicle::FlatPlate {
        shield_areal_mass_kg_m2,
        ..
    } = &mut shielded.vehicle
    {
        *shield_areal_mass_kg_m2 = m_s;
    }
    let mut dense = EntryConfig::chipsat_venus();
    if let Vehicle::FlatPlate {
        material_density_kg_m3,
        thickness_m,
        ..
    } = &mut dense.vehicle
    {
        *material_density_kg_m3 += m_s / *thickness_m;
    }
    assert!(
        (shielded.vehicle.mass_kg() - (2330.0 * 25e-6 + m_s) * 1e-4).abs() < 1e-18,
        "{}",
        shielded.vehicle.mass_kg()
    );
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
    let (a, _) = simulate(&shielded, 400_000.0, None, |_| {}).unwrap();
    let (b, _) = simulate(&dense, 400_000.0, None, |_| {}).unwrap();
    let (bare, _) = simulate(&EntryConfig::chipsat_venus(), 400_000.0, None, |_| {}).unwrap();
    let (ta, tb) = (a.time_to_ground_s.unwrap(), b.time_to_ground_s.unwrap());
    assert!(rel(ta, tb) < 1e-9, "{ta} vs {tb}");
    assert!(
        rel(
            a.peak_acceleration_altitude_m,
            b.peak_acceleration_altitude_m
        ) < 1e-9
    );
    assert!(ta < bare.time_to_ground_s.unwrap());
    assert!(a.peak_acceleration_altitude_m < bare.peak_acceleration_altitude_m);
    // A negative areal mass is refused by name.
    if let Vehicle::FlatPlate {
        shield_areal_mass_kg_m2,
        ..
    } = &mut shielded.vehicle
    {
        *shield_areal_mass_kg_m2 = -1.0;
    }
    let e = EntrySim::new(&shielded).err().expect("refused").to_string();
    assert!(e.contains("shield_areal_mass"), "{e}");
}
