//! The aerodynamic options beyond the paper (issue #15, sections 2–4): attitude, the
//! flow-dependent continuum drag and re-emission at the wall temperature, on whole entries.

use std::path::Path;
use std::sync::Arc;

use aem_model::aero::{thermal_velocity_m_s, AeroOptions, Reemission};
use aem_model::attitude::tumbling_storch_cd;
use aem_model::continuum::{disc_drag_coefficient, GasViscosity};
use aem_model::{
    Atmosphere, Attitude, ContinuumDrag, EntryConfig, EntryOutputs, EntrySim, Planet, Regime,
    TransitionalModel,
};

/// The paper's chip entering the isothermal Mars table (T = 210 K at every altitude, R
/// constant): there the gas temperature is the same at every point of every step, so a wall
/// temperature held over each step at the gas temperature is the gas temperature everywhere.
fn isothermal_mars() -> EntryConfig {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/mars_exponential.csv");
    EntryConfig {
        planet: Planet::custom("mars", 3_389_500.0, 3.71),
        atmosphere: Arc::new(Atmosphere::from_csv_file(&p).unwrap()),
        v0_m_s: 3470.0,
        band_low_m: 5e3,
        band_high_m: 10e3,
        ..EntryConfig::chipsat_venus()
    }
}

/// Every output on a 1 s grid until impact, with `drive` called before each step.
fn run(cfg: &EntryConfig, mut drive: impl FnMut(&mut EntrySim)) -> Vec<EntryOutputs> {
    let mut sim = EntrySim::new(cfg).unwrap();
    let mut out = vec![sim.outputs()];
    let mut t = cfg.t0_s;
    while !sim.impacted() {
        drive(&mut sim);
        t += 1.0;
        sim.advance_to(t).unwrap();
        out.push(sim.outputs());
    }
    out
}

#[test]
fn wall_reemission_at_the_gas_temperature_is_bit_identical_to_gas() {
    for transitional in [
        TransitionalModel::LinearAltitude,
        TransitionalModel::SineSquaredBridge,
    ] {
        let gas = EntryConfig {
            transitional,
            ..isothermal_mars()
        };
        let want = run(&gas, |_| {});
        let wall = EntryConfig {
            aero_options: AeroOptions {
                reemission: Reemission::Wall,
                wall_temperature_K: 300.0,
                ..AeroOptions::default()
            },
            ..gas.clone()
        };
        // The input starts at 300 K and is driven with the gas temperature before every step
        // (the two-way coupling with a wall at the gas temperature): from the start on, the
        // first value set is the gas temperature of the initial state.
        let mut first = true;
        let got = run(&wall, |sim| {
            let t_gas = sim.outputs().temperature_K;
            if first {
                first = false;
                assert_eq!(t_gas, 210.0);
            }
            sim.set_wall_temperature(t_gas).unwrap();
        });
        // Differs at the first step only if the 300 K start were used: rebuild it at 210 K.
        let wall210 = EntryConfig {
            aero_options: AeroOptions {
                wall_temperature_K: 210.0,
                ..wall.aero_options
            },
            ..wall.clone()
        };
        let got210 = run(&wall210, |sim| {
            let t = sim.outputs().temperature_K;
            sim.set_wall_temperature(t).unwrap();
        });
        assert_eq!(got210.len(), want.len(), "{transitional:?}");
        for (a, b) in got210.iter().zip(&want) {
            assert_eq!(a, b, "{transitional:?} at t = {} s", b.time_s);
        }
        // From 300 K, set to the gas temperature before the first step: also identical (the
        // held 300 K never acts, it is replaced at the first communication point).
        assert_eq!(got.len(), want.len());
        for (a, b) in got.iter().zip(&want).skip(1) {
            assert_eq!(a, b, "{transitional:?} at t = {} s", b.time_s);
        }
    }
}

#[test]
fn the_wall_temperature_sets_the_reemission_speed() {
    // At the start (free molecular, face on, fully diffuse) C_D = 2 + 2 v_w / v, with v_w
    // from the wall temperature, the gas constant from the table.
    let venus = EntryConfig::chipsat_venus();
    let r = venus.atmosphere.at(venus.h0_m).unwrap().gas_constant_J_kgK;
    for t_w in [150.0, 456.0, 1500.0] {
        let cfg = EntryConfig {
            aero_options: AeroOptions {
                reemission: Reemission::Wall,
                wall_temperature_K: t_w,
                ..AeroOptions::default()
            },
            ..venus.clone()
        };
        let mut sim = EntrySim::new(&cfg).unwrap();
        let o = sim.outputs();
        let want = 2.0 + 2.0 * thermal_velocity_m_s(r, t_w) / venus.v0_m_s;
        assert!((o.drag_coefficient - want).abs() < 1e-14, "{t_w} K");
        // A new value acts from the current point.
        sim.advance_to(10.0).unwrap();
        sim.set_wall_temperature(2.0 * t_w).unwrap();
        let o = sim.outputs();
        let r_here = venus
            .atmosphere
            .at(o.altitude_m)
            .unwrap()
            .gas_constant_J_kgK;
        let want = 2.0 + 2.0 * thermal_velocity_m_s(r_here, 2.0 * t_w) / o.velocity_m_s;
        assert!((o.drag_coefficient - want).abs() < 1e-14);
        assert!(sim.set_wall_temperature(0.0).is_err());
        assert!(sim.set_wall_temperature(f64::NAN).is_err());
    }
    // A hotter wall re-emits faster: more drag high up, a shallower pulse (the peak load
    // falls, its altitude rises).
    let metrics = |t_w: f64| {
        let cfg = EntryConfig {
            aero_options: AeroOptions {
                reemission: Reemission::Wall,
                wall_temperature_K: t_w,
                ..AeroOptions::default()
            },
            ..EntryConfig::chipsat_venus()
        };
        aem_model::simulate(&cfg, 2000.0, None, |_| {}).unwrap().0
    };
    let (cold, hot) = (metrics(150.0), metrics(600.0));
    assert!(hot.peak_acceleration_altitude_m > cold.peak_acceleration_altitude_m);
}

#[test]
fn tumbling_coefficients_along_an_entry() {
    let cfg = EntryConfig {
        aero_options: AeroOptions {
            attitude: Attitude::Tumbling,
            ..AeroOptions::default()
        },
        ..EntryConfig::chipsat_venus()
    };
    let mut sim = EntrySim::new(&cfg).unwrap();
    let mut seen = [false; 3];
    while !sim.impacted() && sim.time_s() < 20_000.0 {
        sim.advance_to(sim.time_s() + 5.0).unwrap();
        let o = sim.outputs();
        let l = cfg.atmosphere.at(o.altitude_m).unwrap();
        assert_eq!(o.lift_coefficient, 0.0);
        match o.regime {
            Regime::FreeMolecular => {
                let r =
                    thermal_velocity_m_s(l.gas_constant_J_kgK, l.temperature_K) / o.velocity_m_s;
                assert_eq!(o.drag_coefficient, tumbling_storch_cd(1.0, 1.0, r));
                seen[0] = true;
            }
            Regime::Transitional => {
                // between the continuum average and the averaged Storch value
                assert!(o.drag_coefficient > 0.64 && o.drag_coefficient < 1.1);
                seen[1] = true;
            }
            Regime::Continuum => {
                assert_eq!(o.drag_coefficient, 1.28 / 2.0);
                seen[2] = true;
            }
        }
    }
    assert_eq!(seen, [true; 3]);
}

#[test]
fn disc_drag_follows_the_reynolds_number() {
    let cfg = EntryConfig {
        aero_options: AeroOptions {
            continuum_drag: ContinuumDrag::Disc,
            ..AeroOptions::default()
        },
        ..EntryConfig::chipsat_venus()
    };
    let mut sim = EntrySim::new(&cfg).unwrap();
    let mut checked = 0;
    while !sim.outputs().in_band {
        sim.advance_to(sim.time_s() + 10.0).unwrap();
        let o = sim.outputs();
        let l = cfg.atmosphere.at(o.altitude_m).unwrap();
        let mu = GasViscosity::Co2.viscosity_Pa_s(l.temperature_K);
        let re = l.density_kg_m3 * o.velocity_m_s * 0.01 / mu;
        assert!(
            (o.reynolds - re).abs() <= 1e-12 * re,
            "Re at {} m",
            o.altitude_m
        );
        if o.regime == Regime::Continuum && o.mach < 0.8 {
            assert_eq!(o.drag_coefficient, disc_drag_coefficient(o.reynolds));
            checked += 1;
        }
    }
    assert!(checked > 100);
    // In the band the chip settles at Re of several hundred: the high-Re 1.17.
    let o = sim.outputs();
    assert!(o.reynolds > 133.0 && o.reynolds < 2000.0, "{o:?}");
    assert_eq!(o.drag_coefficient, 1.17);
}
