//! Winds in the entry model (issue #15, section 1) against independent references: the
//! quasi-steady band time ∫ dh / (v_t(h) − w) and drift ∫ W(h) dh / v_t(h) by quadrature over
//! the same atmosphere, the force-free state at zero airspeed, and bit-identity of the
//! wind-free path.

use aem_model::wind::{venus_zonal_mean_speed_m_s, Turbulence};
use aem_model::{
    simulate, Advance, EntryConfig, EntryOutputs, EntrySim, Outcome, TurbulenceConfig, Vehicle,
    WindConfig, WindModel,
};

/// The paper's chip: mass, area and continuum C_D, from the configuration.
fn chip(cfg: &EntryConfig) -> (f64, f64, f64) {
    (
        cfg.vehicle.mass_kg(),
        cfg.vehicle.reference_area_m2(),
        cfg.cd_continuum,
    )
}

/// Terminal speed relative to the air at altitude `h`: drag = weight in continuum flow,
/// v_t = √(2 m g(h) / (ρ(h) C_D A)), g = g0 R0² / (R0 + h)².
fn terminal_speed(cfg: &EntryConfig, h: f64) -> f64 {
    let (m, a, cd) = chip(cfg);
    let p = &cfg.planet;
    let g = p.g0_m_s2 * (p.radius_m / (p.radius_m + h)).powi(2);
    let rho = cfg.atmosphere.at(h).unwrap().density_kg_m3 * cfg.density_scale;
    (2.0 * m * g / (rho * cd * a)).sqrt()
}

/// Composite Simpson's rule of `f` over [a, b] with `n` (even) intervals.
fn simpson(a: f64, b: f64, n: usize, f: impl Fn(f64) -> f64) -> f64 {
    let dx = (b - a) / n as f64;
    let mut sum = f(a) + f(b);
    for i in 1..n {
        let w = if i % 2 == 1 { 4.0 } else { 2.0 };
        sum += w * f(a + i as f64 * dx);
    }
    sum * dx / 3.0
}

/// Runs until the chip is below `h_stop` or `t_max`: (metrics, the outputs at every step).
fn run_until_below(
    cfg: &EntryConfig,
    h_stop: f64,
    t_max: f64,
) -> (aem_model::Metrics, Vec<EntryOutputs>) {
    let mut sim = EntrySim::new(cfg).unwrap();
    let mut out = vec![sim.outputs()];
    loop {
        let a = sim.advance_one_step(t_max).unwrap();
        let o = sim.outputs();
        out.push(o);
        if o.altitude_m < h_stop || sim.time_s() >= t_max || !matches!(a, Advance::Reached) {
            break;
        }
    }
    (sim.metrics().clone(), out)
}

fn with_updraft(w: f64) -> EntryConfig {
    let mut cfg = EntryConfig::chipsat_venus();
    cfg.wind.vertical_m_s = w;
    cfg
}

fn assert_finite(out: &[EntryOutputs]) {
    for o in out {
        let fields = [
            o.altitude_m,
            o.velocity_m_s,
            o.flight_path_angle_rad,
            o.downrange_m,
            o.mach,
            o.drag_coefficient,
            o.acceleration_load,
            o.dynamic_pressure_Pa,
            o.airspeed_m_s,
        ];
        assert!(
            fields.iter().all(|x| x.is_finite()),
            "non-finite output at t = {}: {o:?}",
            o.time_s
        );
    }
}

#[test]
fn a_constant_updraft_stretches_the_band_time_as_the_quasi_steady_integral() {
    let (low, high) = (47e3, 51e3);
    for w in [0.0, 0.1, 0.3, 0.5] {
        let cfg = with_updraft(w);
        let v_low = terminal_speed(&cfg, low);
        assert!(w < v_low, "w = {w} must stay below v_t(47 km) = {v_low}");
        let expected = simpson(low, high, 4000, |h| 1.0 / (terminal_speed(&cfg, h) - w));
        let (m, out) = run_until_below(&cfg, low - 100.0, 1e6);
        assert_finite(&out);
        assert!(
            m.kn01_altitude_m.unwrap() > high,
            "continuum flow in the band"
        );
        let got = m.useful_time_s;
        assert!(
            (got / expected - 1.0).abs() < 0.01,
            "w = {w} m/s: band time {got} s, quasi-steady integral {expected} s"
        );
        eprintln!("w = {w} m/s: band time {got:.1} s, integral {expected:.1} s");
    }
}

#[test]
fn an_updraft_faster_than_the_fall_holds_the_chip_in_the_band_until_the_stop_time() {
    let cfg = EntryConfig::chipsat_venus();
    // Between v_t(47 km) and v_t(51 km): the chip hovers where v_t(h) = w.
    let w = 0.5 * (terminal_speed(&cfg, 47e3) + terminal_speed(&cfg, 51e3));
    let cfg = with_updraft(w);
    let t_max = 400_000.0;
    let mut out = Vec::new();
    let (m, _) = simulate(&cfg, t_max, Some(60.0), |o| out.push(*o)).unwrap();
    assert_finite(&out);
    assert_eq!(m.outcome, Some(Outcome::TimeLimit));
    let entry = m.band_entry_time_s.expect("the band is reached");
    assert!(
        (m.useful_time_s - (t_max - entry)).abs() < 1e-6,
        "band time {} s, limited by the stop time: {} s",
        m.useful_time_s,
        t_max - entry
    );
    // Where it hovers: v_t(h*) = w, by bisection on the same atmosphere.
    let (mut a, mut b) = (47e3, 51e3);
    for _ in 0..60 {
        let c = 0.5 * (a + b);
        if terminal_speed(&cfg, c) < w {
            a = c;
        } else {
            b = c;
        }
    }
    let last = out.last().unwrap();
    assert!(
        (last.altitude_m - a).abs() < 10.0 && last.velocity_m_s < 1e-3,
        "hovers at {} m ({} m/s), v_t = w at {a} m",
        last.altitude_m,
        last.velocity_m_s
    );
}

#[test]
fn a_strong_updraft_lifts_the_chip_out_of_the_band_without_a_nan() {
    // From 47.5 km falling at 0.5 m/s into a 1.5 m/s updraft: the ground velocity turns
    // from down (gamma = 90 deg) to up (-90 deg) through zero, and the chip rises to where
    // v_t = 1.5 m/s, above the band.
    let cfg = EntryConfig {
        h0_m: 47.5e3,
        v0_m_s: 0.5,
        gamma0_rad: std::f64::consts::FRAC_PI_2,
        ..with_updraft(1.5)
    };
    let mut out = Vec::new();
    let (m, _) = simulate(&cfg, 20_000.0, Some(10.0), |o| out.push(*o)).unwrap();
    assert_finite(&out);
    assert_eq!(m.outcome, Some(Outcome::TimeLimit));
    let last = out.last().unwrap();
    assert!(last.altitude_m > 51e3, "rose to {} m", last.altitude_m);
    assert!(
        out.iter().all(|o| o.velocity_m_s >= 0.0),
        "the ground speed is >= 0"
    );
    let rising = out.iter().find(|o| o.altitude_m > 48e3).unwrap();
    assert!(
        (rising.flight_path_angle_rad + std::f64::consts::FRAC_PI_2).abs() < 1e-6,
        "rising vertically: gamma = {}",
        rising.flight_path_angle_rad
    );
    // The band time is the time to climb from 47.5 to 51 km.
    assert!(m.useful_time_s > 0.0 && m.useful_time_s < 20_000.0);
}

#[test]
fn a_horizontal_wind_at_the_ground_speed_leaves_no_airspeed_and_no_aerodynamic_force() {
    // Level flight at 200 m/s in continuum flow at 60 km with a 200 m/s tailwind.
    let cfg = EntryConfig {
        h0_m: 60e3,
        v0_m_s: 200.0,
        gamma0_rad: 0.0,
        wind: WindConfig {
            horizontal_m_s: 200.0,
            ..WindConfig::default()
        },
        ..EntryConfig::chipsat_venus()
    };
    let mut sim = EntrySim::new(&cfg).unwrap();
    let o = sim.outputs();
    assert_eq!(o.airspeed_m_s, 0.0);
    assert_eq!(o.dynamic_pressure_Pa, 0.0);
    assert_eq!(o.acceleration_load, 0.0);
    assert_eq!(o.mach, 0.0);
    assert_eq!(o.wind_horizontal_total_m_s, 200.0);
    assert_eq!(o.velocity_m_s, 200.0, "the ground speed");
    // Gravity alone: dv/dt = g sin(gamma) = 0, d(gamma)/dt = g/v - v/R (the regularization
    // changes 1/v by (1e-6/200)^2).
    let p = &cfg.planet;
    let r = p.radius_m + cfg.h0_m;
    let g = p.g0_m_s2 * (p.radius_m / r).powi(2);
    let d = sim.state_rate();
    assert_eq!(d[1], 0.0, "no drag: dv/dt = {}", d[1]);
    let gamma_rate = g / 200.0 - 200.0 / r;
    assert!(
        (d[2] / gamma_rate - 1.0).abs() < 1e-12,
        "d(gamma)/dt = {}, gravity alone {gamma_rate}",
        d[2]
    );
    // Without the wind the same state has the drag of 200 m/s.
    let still = EntrySim::new(&EntryConfig {
        wind: WindConfig::default(),
        ..cfg.clone()
    })
    .unwrap();
    assert!(still.outputs().acceleration_load > 1.0);
}

#[test]
fn the_zonal_mean_wind_carries_the_chip_through_the_band_without_changing_its_band_time() {
    let (low, high) = (47e3, 51e3);
    let mut cfg = EntryConfig::chipsat_venus();
    cfg.wind.model = WindModel::VenusZonalMean;
    let (m, out) = run_until_below(&cfg, low - 100.0, 1e6);
    assert_finite(&out);
    let band_time = simpson(low, high, 4000, |h| 1.0 / terminal_speed(&cfg, h));
    // Downrange is the ground track at the reference radius: the drift at altitude h times
    // R0 / (R0 + h).
    let r0 = cfg.planet.radius_m;
    let drift = simpson(low, high, 4000, |h| {
        venus_zonal_mean_speed_m_s(h, 0.0) / terminal_speed(&cfg, h) * r0 / (r0 + h)
    });
    assert!(
        (m.useful_time_s / band_time - 1.0).abs() < 0.01,
        "band time {} s, quasi-steady {band_time} s",
        m.useful_time_s
    );
    // The downrange covered inside the band (interpolated at its edges).
    let at = |h: f64| {
        let i = out.iter().position(|o| o.altitude_m <= h).unwrap();
        let (a, b) = (&out[i - 1], &out[i]);
        let s = (a.altitude_m - h) / (a.altitude_m - b.altitude_m);
        a.downrange_m + s * (b.downrange_m - a.downrange_m)
    };
    let got = at(low) - at(high);
    assert!(
        (got / drift - 1.0).abs() < 0.002,
        "drift in the band {got} m, quasi-steady {drift} m"
    );
    eprintln!(
        "zonal mean: band time {:.1} s (integral {band_time:.1} s), drift {:.1} km (integral {:.1} km)",
        m.useful_time_s,
        got / 1e3,
        drift / 1e3
    );
    // In the band the chip moves with the air: its airspeed is the vertical fall.
    let o = out
        .iter()
        .find(|o| o.altitude_m < 49e3)
        .expect("in the band");
    assert!((o.velocity_m_s - o.wind_horizontal_total_m_s).abs() < 0.01 * o.velocity_m_s);
    assert!((o.airspeed_m_s / terminal_speed(&cfg, o.altitude_m) - 1.0).abs() < 1e-3);
}

/// The whole default Venus run, at every integrator step.
fn trajectory(cfg: &EntryConfig) -> Vec<String> {
    let mut rows = Vec::new();
    simulate(cfg, 3e5, None, |o| rows.push(format!("{o:?}"))).unwrap();
    rows
}

#[test]
fn without_wind_the_run_is_bit_identical_whatever_the_idle_wind_parameters() {
    let paper = EntryConfig::chipsat_venus();
    let idle = EntryConfig {
        wind: WindConfig {
            model: WindModel::None,
            latitude_rad: 0.7,
            azimuth_rad: 2.0,
            horizontal_m_s: 0.0,
            vertical_m_s: 0.0,
            turbulence: TurbulenceConfig {
                sigma_m_s: 0.0,
                time_s: 77.0,
                low_m: 0.0,
                high_m: 150e3,
                seed: 99,
            },
        },
        ..paper.clone()
    };
    let (a, b) = (trajectory(&paper), trajectory(&idle));
    assert!(a.len() > 1000, "{} steps", a.len());
    assert_eq!(a, b);
    // Airspeed is the speed, and no wind is applied.
    let mut sim = EntrySim::new(&paper).unwrap();
    for t in [100.0, 400.0, 5000.0, 80_000.0] {
        sim.advance_to(t).unwrap();
        let o = sim.outputs();
        assert_eq!(
            o.airspeed_m_s.to_bits(),
            o.velocity_m_s.to_bits(),
            "t = {t}"
        );
        assert_eq!(
            (o.wind_horizontal_total_m_s, o.wind_vertical_total_m_s),
            (0.0, 0.0)
        );
        // Setting the inputs to what they are is no change (no restart).
        sim.set_wind_inputs(0.0, 0.0).unwrap();
    }
    let mut restarted = EntrySim::new(&paper).unwrap();
    restarted.advance_to(80_000.0).unwrap();
    assert_eq!(
        format!("{:?}", sim.outputs()),
        format!("{:?}", restarted.outputs())
    );
}

#[test]
fn the_applied_turbulence_is_the_process_inside_its_layer() {
    let turbulence = TurbulenceConfig {
        sigma_m_s: 1.0,
        time_s: 300.0,
        ..TurbulenceConfig::default()
    };
    let cfg = EntryConfig {
        h0_m: 56e3,
        v0_m_s: 2.0,
        gamma0_rad: std::f64::consts::FRAC_PI_2,
        t0_s: 10.0,
        wind: WindConfig {
            vertical_m_s: 0.1,
            turbulence,
            ..WindConfig::default()
        },
        ..EntryConfig::chipsat_venus()
    };
    let process = Turbulence::new(&turbulence, cfg.t0_s).unwrap();
    let mut out = Vec::new();
    simulate(&cfg, 40_000.0, Some(7.0), |o| out.push(*o)).unwrap();
    assert_finite(&out);
    let mut inside = 0;
    for o in &out {
        let expected = 0.1 + process.at(o.time_s, o.altitude_m);
        assert_eq!(
            o.wind_vertical_total_m_s.to_bits(),
            expected.to_bits(),
            "t = {}",
            o.time_s
        );
        if o.altitude_m > 48.5e3 && o.altitude_m < 54.5e3 {
            inside += 1;
            assert_eq!(process.layer_weight(o.altitude_m), 1.0);
        } else if o.altitude_m < 48e3 || o.altitude_m > 55e3 {
            assert_eq!(o.wind_vertical_total_m_s, 0.1);
        }
    }
    assert!(inside > 500, "{inside} samples inside the layer");
}

#[test]
fn bad_wind_parameters_are_errors_naming_them() {
    let bad = |wind: WindConfig| {
        EntryConfig {
            wind,
            ..EntryConfig::chipsat_venus()
        }
        .validate()
        .unwrap_err()
        .to_string()
    };
    let t = TurbulenceConfig::default();
    assert_eq!(
        bad(WindConfig {
            vertical_m_s: 301.0,
            ..WindConfig::default()
        }),
        "parameter 'wind_vertical' must be in [-300, 300] m/s, got 301 m/s"
    );
    assert_eq!(
        bad(WindConfig {
            turbulence: TurbulenceConfig { time_s: 5.0, ..t },
            ..WindConfig::default()
        }),
        "parameter 'turbulence_time' must be >= 10 s, got 5 s"
    );
    assert_eq!(
        bad(WindConfig {
            turbulence: TurbulenceConfig { high_m: 40e3, ..t },
            ..WindConfig::default()
        }),
        "parameter 'turbulence_high' must be > turbulence_low (48000 m), got 40000 m"
    );
    assert!(bad(WindConfig {
        latitude_rad: 2.0,
        ..WindConfig::default()
    })
    .starts_with("parameter 'latitude' must be in [-pi/2, pi/2] rad"));
    let mut sim = EntrySim::new(&EntryConfig::chipsat_venus()).unwrap();
    assert!(sim.set_wind_inputs(f64::NAN, 0.0).is_err());
    // A flat plate is not needed for winds: the ARD capsule flies them too.
    let ard = EntryConfig {
        wind: WindConfig {
            model: WindModel::VenusZonalMean,
            ..WindConfig::default()
        },
        ..EntryConfig::ard_earth()
    };
    assert!(matches!(ard.vehicle, Vehicle::FixedCoefficients { .. }));
    let (m, _) = simulate(&ard, 2000.0, None, |_| {}).unwrap();
    assert_eq!(m.outcome, Some(Outcome::Impact));
}
