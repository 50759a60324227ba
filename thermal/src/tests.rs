//! Tests of the thermal model against analytic and independent numerical references.

use super::*;

fn fm_inputs(density: f64, velocity: f64, gas_t: f64) -> ThermalInputs {
    ThermalInputs {
        density_kg_m3: density,
        velocity_m_s: velocity,
        temperature_K: gas_t,
        pressure_Pa: 1e-3,
        knudsen: 100.0,
    }
}

fn bare_fixed_sink(sink: f64) -> ThermalConfig {
    ThermalConfig {
        sink_mode: SinkMode::Fixed,
        sink_temperature_K: sink,
        ..ThermalConfig::default()
    }
}

#[test]
fn model_is_send() {
    fn assert_send<T: Send>() {}
    assert_send::<ThermalModel>();
}

#[test]
fn bare_chip_reaches_radiative_equilibrium_and_heat_load_is_q_t() {
    for (sink_mode, sink) in [(SinkMode::Fixed, 3.0f64), (SinkMode::Ambient, 200.0)] {
        let cfg = ThermalConfig {
            sink_mode,
            sink_temperature_K: 3.0,
            ..ThermalConfig::default()
        };
        let mut m = ThermalModel::new(cfg).unwrap();
        let inp = fm_inputs(1e-6, 5000.0, 200.0);
        m.set_inputs(inp).unwrap();
        let q = 0.5 * 1e-6 * 5000f64.powi(3);
        assert!((m.heat_flux_W_m2() - q).abs() < 1e-9 * q);
        assert_eq!(m.flow_regime(), FlowRegime::FreeMolecular);
        // Carry the integrator over many calls with unchanged inputs.
        for k in 1..=100 {
            m.advance_to(k as f64 * 2.0).unwrap();
        }
        // The step size carries over the calls: 100 calls cost at most the one-call run's
        // steps plus one landing step per call.
        let steps = m.solver_stats().steps;
        let mut one = ThermalModel::new(m.config().clone()).unwrap();
        one.set_inputs(inp).unwrap();
        one.advance_to(200.0).unwrap();
        let single = one.solver_stats().steps;
        assert!(
            steps <= single + 100,
            "{steps} steps in 100 calls, {single} in one"
        );
        assert!((one.chip_temperature_K() - m.chip_temperature_K()).abs() < 1e-6 * 1000.0);
        let eps = 0.8;
        let t_eq = (q / (2.0 * eps * STEFAN_BOLTZMANN) + sink.powi(4)).powf(0.25);
        let tc = m.chip_temperature_K();
        assert!((tc - t_eq).abs() < 1e-6 * t_eq, "T = {tc}, T_eq = {t_eq}");
        assert_eq!(m.surface_temperature_K(), tc);
        assert!((m.heat_load_J_m2() - q * 200.0).abs() < 1e-9 * q * 200.0);
        assert!((m.peak_chip_temperature_K() - t_eq).abs() < 1e-5 * t_eq);
        assert!(m.chip_over_limit() && !m.melted());
    }
}

/// Independent reference: time for a bare chip under constant flux q (fixed sink 0 K) to heat
/// from T0 to T1, t = integral of rho d cp(T) / (q - 2 eps sigma T^4) dT (Simpson).
fn heating_time(q: f64, eps: f64, t0: f64, t1: f64) -> f64 {
    let n = 200_000;
    let h = (t1 - t0) / n as f64;
    let f = |t: f64| {
        2330.0 * 25e-6 * silicon::specific_heat_J_kgK(t)
            / (q - 2.0 * eps * STEFAN_BOLTZMANN * t.powi(4))
    };
    let mut s = f(t0) + f(t1);
    for i in 1..n {
        s += if i % 2 == 1 { 4.0 } else { 2.0 } * f(t0 + i as f64 * h);
    }
    s * h / 3.0
}

#[test]
fn limit_and_melting_flags_are_located_exactly() {
    let cfg = ThermalConfig {
        sink_temperature_K: 0.0,
        ..bare_fixed_sink(0.0)
    };
    let mut m = ThermalModel::new(cfg).unwrap();
    // T_eq = 1900 K > melting point.
    let q = 2.0 * 0.8 * STEFAN_BOLTZMANN * 1900f64.powi(4);
    let v = 7000.0;
    let rho = q / (0.5 * v * v * v);
    m.set_inputs(fm_inputs(rho, v, 200.0)).unwrap();
    assert!(!m.chip_over_limit());
    let o = m.advance_to(10.0).unwrap();
    assert_eq!(o.limit_crossings, 1);
    assert!(o.melted_in_step && m.melted() && m.chip_over_limit());
    let t_melt_ref = heating_time(q, 0.8, 300.0, 1687.0);
    let t_melt = m.melt_time_s().unwrap();
    assert!(
        (t_melt - t_melt_ref).abs() < 1e-5 * t_melt_ref,
        "melt at {t_melt}, reference {t_melt_ref}"
    );
    // Switch the flux off: the chip cools below the limit again; melted stays latched.
    m.set_inputs(ThermalInputs::vacuum(200.0)).unwrap();
    let o = m.advance_to(2000.0).unwrap();
    assert_eq!(o.limit_crossings, 1);
    assert!(!m.chip_over_limit() && m.melted());
    assert!(m.chip_temperature_K() < 398.15);
    assert!(
        m.peak_chip_temperature_K() > 1899.0 && m.peak_chip_temperature_K() < 1900.001,
        "{}",
        m.peak_chip_temperature_K()
    );
}

#[test]
fn limit_crossing_time_matches_reference() {
    let mut m = ThermalModel::new(bare_fixed_sink(0.0)).unwrap();
    let q = 1.0e4; // 1 W/cm^2, T_eq ~ 727 K
    let v = 7000.0;
    m.set_inputs(fm_inputs(q / (0.5 * v * v * v), v, 200.0))
        .unwrap();
    // Advance in small communication steps; find the step where the flag flips.
    let t_ref = heating_time(q, 0.8, 300.0, 398.15);
    let mut t_flip = None;
    for k in 1..=100 {
        let o = m.advance_to(k as f64 * 0.05).unwrap();
        if o.limit_crossings > 0 {
            t_flip = Some(k as f64 * 0.05);
            break;
        }
    }
    let t_flip = t_flip.expect("limit never crossed");
    assert!(
        t_ref <= t_flip && t_ref > t_flip - 0.05,
        "reference {t_ref}, flag flipped in step ending {t_flip}"
    );
}

#[test]
fn energy_balance_closes_over_a_varying_history() {
    for aerogel in [0.0, 2e-3] {
        let cfg = ThermalConfig {
            aerogel_thickness_m: aerogel,
            aerogel_nodes: 8,
            ..ThermalConfig::default()
        };
        let mut m = ThermalModel::new(cfg).unwrap();
        // Free molecular pulse, transitional, continuum at speed, slow hot descent, vacuum.
        let history = [
            (
                ThermalInputs {
                    density_kg_m3: 1e-7,
                    velocity_m_s: 7000.0,
                    temperature_K: 250.0,
                    pressure_Pa: 0.01,
                    knudsen: 50.0,
                },
                30.0,
            ),
            (
                ThermalInputs {
                    density_kg_m3: 5e-6,
                    velocity_m_s: 3000.0,
                    temperature_K: 220.0,
                    pressure_Pa: 0.1,
                    knudsen: 3.0,
                },
                30.0,
            ),
            (
                ThermalInputs {
                    density_kg_m3: 1e-4,
                    velocity_m_s: 300.0,
                    temperature_K: 190.0,
                    pressure_Pa: 3.0,
                    knudsen: 0.5,
                },
                30.0,
            ),
            (
                ThermalInputs {
                    density_kg_m3: 2e-3,
                    velocity_m_s: 50.0,
                    temperature_K: 180.0,
                    pressure_Pa: 50.0,
                    knudsen: 0.02,
                },
                60.0,
            ),
            (
                ThermalInputs {
                    density_kg_m3: 1.6,
                    velocity_m_s: 1.0,
                    temperature_K: 350.0,
                    pressure_Pa: 1e5,
                    knudsen: 1e-5,
                },
                300.0,
            ),
            (
                ThermalInputs {
                    density_kg_m3: 40.0,
                    velocity_m_s: 0.2,
                    temperature_K: 700.0,
                    pressure_Pa: 8e6,
                    knudsen: 1e-7,
                },
                300.0,
            ),
            (ThermalInputs::vacuum(150.0), 300.0),
        ];
        let mut t = 0.0;
        for (inp, dur) in history {
            m.set_inputs(inp).unwrap();
            for _ in 0..10 {
                t += dur / 10.0;
                m.advance_to(t).unwrap();
            }
            let scale = m.absorbed_energy_J_m2().abs()
                + m.radiated_energy_J_m2().abs()
                + m.convected_energy_J_m2().abs();
            let r = m.energy_balance_residual_J_m2();
            assert!(
                r.abs() < 1e-6 * scale,
                "aerogel {aerogel}: residual {r} J/m^2 of {scale}"
            );
        }
        // The hot Venus gas heated the chip by convection.
        assert!(m.convected_energy_J_m2() < m.radiated_energy_J_m2());
        assert!(m.absorbed_energy_J_m2() > 0.0 && m.radiated_energy_J_m2() > 0.0);
    }
}

#[test]
fn slow_descent_in_hot_gas_reaches_the_convective_radiative_balance() {
    // Venus 50 km (VIRA T1-3 row): T = 350.5 K, rho = 1.594 kg/m3, mu = 2.01e-5, k = 2.43e-2,
    // cp = 904; chip falling at 1 m/s, Kn = 6.5e-8 / 0.01.
    let mut m = ThermalModel::new(ThermalConfig::default()).unwrap();
    let inp = ThermalInputs {
        density_kg_m3: 1.594,
        velocity_m_s: 1.0,
        temperature_K: 350.5,
        pressure_Pa: 1.066e5,
        knudsen: 6.54e-6,
    };
    m.set_inputs(inp).unwrap();
    let re: f64 = 1.594 * 1.0 * 0.01 / 2.01e-5;
    let pr: f64 = 2.01e-5 * 904.0 / 2.43e-2;
    let h = (8.0 / std::f64::consts::PI + 0.664 * re.sqrt() * pr.cbrt()) * 2.43e-2 / 0.01;
    assert!(
        (m.heat_transfer_coefficient_W_m2K() - h).abs() < 1e-9 * h,
        "{} vs {h}",
        m.heat_transfer_coefficient_W_m2K()
    );
    assert_eq!(m.flow_regime(), FlowRegime::Continuum);
    let q = 1.896e-4 * (1.594f64 / 0.01).sqrt();
    assert!((m.heat_flux_W_m2() - q).abs() < 1e-12);
    m.advance_to(600.0).unwrap();
    // Steady state: q + 2 h (Tg - T) - 2 eps sigma (T^4 - Tg^4) = 0, by Newton.
    let es = 0.8 * STEFAN_BOLTZMANN;
    let mut t = 350.0;
    for _ in 0..50 {
        let f = q + 2.0 * h * (350.5 - t) - 2.0 * es * (t.powi(4) - 350.5f64.powi(4));
        let df = -2.0 * h - 8.0 * es * t.powi(3);
        t -= f / df;
    }
    assert!(
        (m.chip_temperature_K() - t).abs() < 1e-6,
        "{} vs {t}",
        m.chip_temperature_K()
    );
    assert!(m.chip_temperature_K() > 350.5);
}

/// Chip temperature with an aerogel shield of N elements, at time t_end.
fn aerogel_chip_temperature(n: usize, t_end: f64) -> f64 {
    let cfg = ThermalConfig {
        aerogel_thickness_m: 1e-3,
        aerogel_nodes: n,
        rtol: 1e-11,
        atol_temperature_K: 1e-10,
        ..bare_fixed_sink(3.0)
    };
    let mut m = ThermalModel::new(cfg).unwrap();
    let v = 7000.0;
    m.set_inputs(fm_inputs(1e4 / (0.5 * v * v * v), v, 200.0))
        .unwrap();
    m.advance_to(t_end).unwrap();
    assert!(m.surface_temperature_K() > m.chip_temperature_K());
    m.chip_temperature_K()
}

#[test]
fn aerogel_conduction_converges_at_second_order() {
    for t_end in [2.0, 500.0] {
        let t: Vec<f64> = [4, 8, 16, 32]
            .iter()
            .map(|&n| aerogel_chip_temperature(n, t_end))
            .collect();
        let p1 = ((t[1] - t[0]).abs() / (t[2] - t[1]).abs()).log2();
        let p2 = ((t[2] - t[1]).abs() / (t[3] - t[2]).abs()).log2();
        let extrapolated = t[3] + (t[3] - t[2]) / (2f64.powf(p2) - 1.0);
        eprintln!("t = {t_end} s: T_chip(N=4,8,16,32) = {t:?}, observed orders {p1:.3}, {p2:.3}, Richardson {extrapolated:.6} K");
        assert!(p1 >= 1.5 && p2 >= 1.5, "observed orders {p1}, {p2}");
        assert!((t[3] - extrapolated).abs() < 0.05);
    }
}

#[test]
fn aerogel_shield_steady_state_matches_conduction_integral() {
    // Steady state: the flux through the aerogel equals the chip's back-face radiation,
    // F = eps sigma (Tc^4 - Ts^4) = (1/L) int_{Tc}^{T0} k(T) dT, and q = F + eps sigma (T0^4 - Ts^4).
    let cfg = ThermalConfig {
        aerogel_thickness_m: 1e-3,
        aerogel_nodes: 32,
        rtol: 1e-10,
        ..bare_fixed_sink(3.0)
    };
    let mut m = ThermalModel::new(cfg.clone()).unwrap();
    let v = 7000.0;
    let q = 1e4;
    m.set_inputs(fm_inputs(q / (0.5 * v * v * v), v, 200.0))
        .unwrap();
    m.advance_to(1000.0).unwrap();
    let (t0, tc) = (m.surface_temperature_K(), m.chip_temperature_K());
    let es = 0.8 * STEFAN_BOLTZMANN;
    let ts4 = 3f64.powi(4);
    let f_back = es * (tc.powi(4) - ts4);
    let k_int = cfg.aerogel_conductivity_W_mK * (t0 - tc)
        + 16.0 * STEFAN_BOLTZMANN / (3.0 * cfg.aerogel_extinction_1_m) * (t0.powi(4) - tc.powi(4))
            / 4.0;
    let f_cond = k_int / 1e-3;
    assert!(
        (f_cond - f_back).abs() < 1e-3 * f_back,
        "conduction {f_cond} vs back radiation {f_back}"
    );
    assert!((q - f_back - es * (t0.powi(4) - ts4)).abs() < 1e-6 * q);
}

#[test]
fn bad_parameters_are_rejected_by_name() {
    let cases: Vec<(ThermalConfig, &str)> = vec![
        (
            ThermalConfig {
                chip_thickness_m: -1.0,
                ..Default::default()
            },
            "parameter 'chip_thickness_m' must be > 0, got -1",
        ),
        (
            ThermalConfig {
                emissivity: 1.5,
                ..Default::default()
            },
            "emissivity",
        ),
        (
            ThermalConfig {
                nose_radius_m: 0.0,
                ..Default::default()
            },
            "nose_radius_m",
        ),
        (
            ThermalConfig {
                energy_accommodation: f64::NAN,
                ..Default::default()
            },
            "energy_accommodation",
        ),
        (
            ThermalConfig {
                aerogel_thickness_m: 1e-3,
                aerogel_nodes: 0,
                ..Default::default()
            },
            "aerogel_nodes",
        ),
        (
            ThermalConfig {
                aerogel_thickness_m: -1e-3,
                ..Default::default()
            },
            "aerogel_thickness_m",
        ),
        (
            ThermalConfig {
                initial_temperature_K: 2000.0,
                ..Default::default()
            },
            "initial_temperature_K",
        ),
        (
            ThermalConfig {
                rtol: 0.0,
                ..Default::default()
            },
            "rtol",
        ),
    ];
    for (cfg, needle) in cases {
        let e = ThermalModel::new(cfg).err().expect("must be rejected");
        assert!(e.to_string().contains(needle), "{e} does not name {needle}");
    }
    let mut m = ThermalModel::new(ThermalConfig::default()).unwrap();
    let e = m
        .set_inputs(ThermalInputs {
            density_kg_m3: -1.0,
            ..ThermalInputs::vacuum(300.0)
        })
        .unwrap_err();
    assert!(e.to_string().contains("density_kg_m3"), "{e}");
    let e = m
        .set_inputs(ThermalInputs {
            knudsen: f64::NAN,
            ..ThermalInputs::vacuum(300.0)
        })
        .unwrap_err();
    assert!(e.to_string().contains("knudsen"), "{e}");
    assert!(m.advance_to(-1.0).is_err());
    // Config parsing with an unknown field fails; a partial config fills defaults.
    let cfg: ThermalConfig =
        serde_json::from_str(r#"{"gas":"earth","aerogel_thickness_m":0.001}"#).unwrap();
    assert_eq!(cfg.gas, Gas::Earth);
    assert_eq!(cfg.emissivity, 0.8);
    assert!(serde_json::from_str::<ThermalConfig>(r#"{"chip_thicknes_m":1}"#).is_err());
}

fn outputs(m: &ThermalModel) -> Vec<u64> {
    let mut v: Vec<f64> = m.node_temperatures_K().to_vec();
    v.extend([
        m.time_s(),
        m.heat_load_J_m2(),
        m.peak_chip_temperature_K(),
        m.radiated_energy_J_m2(),
        m.convected_energy_J_m2(),
        m.stored_energy_J_m2(),
        m.heat_flux_W_m2(),
    ]);
    v.iter().map(|x| x.to_bits()).collect()
}

#[test]
fn snapshot_restore_continues_bit_identically() {
    let cfg = ThermalConfig {
        aerogel_thickness_m: 5e-4,
        aerogel_nodes: 6,
        ..ThermalConfig::default()
    };
    let steps = [
        ThermalInputs {
            density_kg_m3: 2e-7,
            velocity_m_s: 7000.0,
            temperature_K: 240.0,
            pressure_Pa: 0.01,
            knudsen: 30.0,
        },
        ThermalInputs {
            density_kg_m3: 3e-6,
            velocity_m_s: 4000.0,
            temperature_K: 230.0,
            pressure_Pa: 0.1,
            knudsen: 2.0,
        },
        ThermalInputs {
            density_kg_m3: 1e-4,
            velocity_m_s: 200.0,
            temperature_K: 200.0,
            pressure_Pa: 3.0,
            knudsen: 0.05,
        },
    ];
    let run = |m: &mut ThermalModel, t0: f64| -> Vec<Vec<u64>> {
        let mut out = Vec::new();
        for (k, inp) in steps.iter().enumerate() {
            m.set_inputs(*inp).unwrap();
            m.advance_to(t0 + 7.0 * (k + 1) as f64).unwrap();
            out.push(outputs(m));
        }
        out
    };
    let mut a = ThermalModel::new(cfg.clone()).unwrap();
    a.set_inputs(steps[0]).unwrap();
    a.advance_to(13.0).unwrap();
    let snap = a.snapshot();
    let json = serde_json::to_string(&snap).unwrap();
    let continued = run(&mut a, 13.0);
    a.restore(&snap).unwrap();
    assert_eq!(
        outputs(&a)[..],
        outputs(&{
            let mut b = ThermalModel::new(cfg.clone()).unwrap();
            b.restore(&snap).unwrap();
            b
        })[..]
    );
    let restored = run(&mut a, 13.0);
    assert_eq!(continued, restored, "restore on the same instance");
    let mut b = ThermalModel::new(cfg).unwrap();
    let snap2: ThermalSnapshot = serde_json::from_str(&json).unwrap();
    assert_eq!(snap2, snap);
    b.restore(&snap2).unwrap();
    let deserialized = run(&mut b, 13.0);
    assert_eq!(
        continued, deserialized,
        "restore of the deserialized snapshot in a new instance"
    );
}

#[test]
fn earth_air_properties_are_used_for_earth() {
    let cfg = ThermalConfig {
        gas: Gas::Earth,
        ..ThermalConfig::default()
    };
    let mut m = ThermalModel::new(cfg).unwrap();
    m.set_inputs(ThermalInputs {
        density_kg_m3: 1.2,
        velocity_m_s: 2.0,
        temperature_K: 300.0,
        pressure_Pa: 1e5,
        knudsen: 1e-5,
    })
    .unwrap();
    let q = 1.7415e-4 * (1.2f64 / 0.01).sqrt() * 8.0;
    assert!((m.heat_flux_W_m2() - q).abs() < 1e-12);
    let p = GasModel::new(Gas::Earth).properties(300.0);
    let re = 1.2 * 2.0 * 0.01 / p.viscosity_Pa_s;
    let h = (8.0 / std::f64::consts::PI + 0.664 * re.sqrt() * p.prandtl().cbrt())
        * p.conductivity_W_mK
        / 0.01;
    assert!((m.heat_transfer_coefficient_W_m2K() - h).abs() < 1e-12 * h);
}

#[test]
fn interior_peak_of_the_chip_temperature_is_found_inside_a_long_step() {
    // A shielded chip keeps heating after the pulse ends (heat soaks through the aerogel); its
    // maximum falls inside one long communication step.
    let cfg = ThermalConfig {
        aerogel_thickness_m: 2e-3,
        aerogel_nodes: 8,
        ..bare_fixed_sink(3.0)
    };
    let pulse = fm_inputs(2e4 / (0.5 * 7000f64.powi(3)), 7000.0, 200.0);
    let mut a = ThermalModel::new(cfg.clone()).unwrap();
    a.set_inputs(pulse).unwrap();
    a.advance_to(5.0).unwrap();
    a.set_inputs(ThermalInputs::vacuum(200.0)).unwrap();
    let t_end_pulse = a.chip_temperature_K();
    a.advance_to(200.0).unwrap();
    // Reference: the same history sampled every 1 ms around the peak.
    let mut b = ThermalModel::new(cfg).unwrap();
    b.set_inputs(pulse).unwrap();
    b.advance_to(5.0).unwrap();
    b.set_inputs(ThermalInputs::vacuum(200.0)).unwrap();
    let mut sampled = b.chip_temperature_K();
    for k in 1..=195_000 {
        b.advance_to(5.0 + k as f64 * 1e-3).unwrap();
        sampled = sampled.max(b.chip_temperature_K());
    }
    let peak = a.peak_chip_temperature_K();
    assert!(
        peak > t_end_pulse + 1.0,
        "peak {peak} should be after the pulse ({t_end_pulse})"
    );
    assert!(a.chip_temperature_K() < peak - 1.0);
    assert!(
        (peak - sampled).abs() < 1e-4,
        "peak {peak}, densely sampled {sampled}"
    );
}

/// CO2 as a custom gas (for Mars): M = 0.04401 kg/mol, gamma = 1.29, White's Sutherland
/// constants (1.370e-5 Pa s at 273 K, S = 222 K), Sutton-Graves k = 1.898e-4 kg^0.5/m (Sutton and
/// Graves 1971, CO2).
fn custom_co2() -> ThermalConfig {
    ThermalConfig {
        gas: Gas::Custom,
        gas_molar_mass_kg_mol: 0.04401,
        gas_heat_capacity_ratio: 1.29,
        gas_viscosity_ref_Pa_s: 1.370e-5,
        gas_viscosity_ref_temperature_K: 273.0,
        gas_sutherland_constant_K: 222.0,
        sutton_graves_k: 1.898e-4,
        ..ThermalConfig::default()
    }
}

/// The custom CO2 against the built-in Venus CO2 (VIRA) in each regime:
/// - free molecular: q = alpha rho v^3 / 2 does not depend on the gas, and there is no
///   convection (w_c = 0 at Kn >= 10): flux and chip temperatures are bit-identical;
/// - continuum heating: Sutton-Graves with k = 1.898e-4 instead of 1.896e-4: exactly their ratio
///   (+0.105 %); transitional (Matting's bridge of the same two): between 1 and that ratio;
/// - convection at the Venus cloud level (50 km: 350.5 K, 1.594 kg/m3, 0.7 m/s): h is 17 % lower
///   with the custom gas (ratio 0.825, asserted in (0.8, 0.9)), because VIRA's tabulated
///   transport coefficients at 350 K are above handbook CO2's (mu 2.01e-5 vs 1.72e-5 Pa s,
///   k 0.0243 vs 0.0186 W/(m K) here): h ~ k (Nu_min + 0.664 Re^1/2 Pr^1/3), Re ~ 1/mu.
#[test]
fn custom_co2_heats_like_the_built_in_venus_co2() {
    let venus = ThermalConfig::default();
    let mut a = ThermalModel::new(custom_co2()).unwrap();
    let mut b = ThermalModel::new(venus).unwrap();
    let both = |a: &mut ThermalModel, b: &mut ThermalModel, i: ThermalInputs| {
        a.set_inputs(i).unwrap();
        b.set_inputs(i).unwrap();
    };
    // free molecular, with a 10 s heat pulse
    both(&mut a, &mut b, fm_inputs(1e-6, 5000.0, 200.0));
    assert_eq!(a.heat_flux_W_m2(), b.heat_flux_W_m2());
    assert_eq!(a.heat_transfer_coefficient_W_m2K(), 0.0);
    assert_eq!(b.heat_transfer_coefficient_W_m2K(), 0.0);
    a.advance_to(10.0).unwrap();
    b.advance_to(10.0).unwrap();
    assert_eq!(a.chip_temperature_K(), b.chip_temperature_K());
    assert!(a.chip_temperature_K() > 600.0);
    // continuum and transitional heating
    let k_ratio = 1.898e-4 / 1.896e-4;
    for (kn, lo, hi) in [(0.01, k_ratio, k_ratio), (1.0, 1.0, k_ratio)] {
        both(
            &mut a,
            &mut b,
            ThermalInputs {
                knudsen: kn,
                ..fm_inputs(1e-4, 3000.0, 200.0)
            },
        );
        let r = a.heat_flux_W_m2() / b.heat_flux_W_m2();
        assert!(
            r >= lo * (1.0 - 1e-12) && r <= hi * (1.0 + 1e-12) && r > 1.0,
            "Kn = {kn}: {r}"
        );
    }
    // convection in the Venus cloud layer
    both(
        &mut a,
        &mut b,
        ThermalInputs {
            density_kg_m3: 1.594,
            velocity_m_s: 0.7,
            temperature_K: 350.5,
            pressure_Pa: 1.066e5,
            knudsen: 1e-5,
        },
    );
    let r = a.heat_transfer_coefficient_W_m2K() / b.heat_transfer_coefficient_W_m2K();
    assert!(r > 0.8 && r < 0.9, "h ratio {r}");
}

#[test]
fn a_custom_gas_needs_every_constant_and_a_built_in_gas_takes_none() {
    let msg = |c: ThermalConfig| ThermalModel::new(c).err().unwrap().to_string();
    // nothing set: the first field is named
    let e = msg(ThermalConfig {
        gas: Gas::Custom,
        ..ThermalConfig::default()
    });
    assert!(
        e.starts_with("parameter 'gas_molar_mass_kg_mol' must be set"),
        "{e}"
    );
    // each one missing in turn
    type Unset = fn(&mut ThermalConfig);
    let missing: [(&str, Unset); 6] = [
        ("gas_molar_mass_kg_mol", |c| c.gas_molar_mass_kg_mol = 0.0),
        ("gas_heat_capacity_ratio", |c| {
            c.gas_heat_capacity_ratio = 0.0
        }),
        ("gas_viscosity_ref_Pa_s", |c| c.gas_viscosity_ref_Pa_s = 0.0),
        ("gas_viscosity_ref_temperature_K", |c| {
            c.gas_viscosity_ref_temperature_K = 0.0
        }),
        ("gas_sutherland_constant_K", |c| {
            c.gas_sutherland_constant_K = 0.0
        }),
        ("sutton_graves_k", |c| c.sutton_graves_k = 0.0),
    ];
    for (name, unset) in missing {
        let mut c = custom_co2();
        unset(&mut c);
        let e = msg(c);
        assert!(
            e.starts_with(&format!("parameter '{name}' must be set")),
            "{e}"
        );
        assert!(e.contains("gas = custom"), "{e}");
    }
    // nonphysical values
    for (name, set) in [
        ("gas_heat_capacity_ratio", 1.0),
        ("gas_heat_capacity_ratio", 1.8),
        ("gas_molar_mass_kg_mol", -0.044),
        ("sutton_graves_k", f64::NAN),
    ] {
        let mut c = custom_co2();
        match name {
            "gas_heat_capacity_ratio" => c.gas_heat_capacity_ratio = set,
            "gas_molar_mass_kg_mol" => c.gas_molar_mass_kg_mol = set,
            _ => c.sutton_graves_k = set,
        }
        let e = msg(c);
        assert!(e.starts_with(&format!("parameter '{name}' must be")), "{e}");
    }
    // a custom constant with a built-in gas would be ignored: refused
    let e = msg(ThermalConfig {
        gas_molar_mass_kg_mol: 0.044,
        ..ThermalConfig::default()
    });
    assert!(
        e.starts_with("parameter 'gas_molar_mass_kg_mol' applies only to gas = custom"),
        "{e}"
    );
    // the custom CO2 is valid, and parses from serde
    ThermalModel::new(custom_co2()).unwrap();
    let cfg: ThermalConfig = serde_json::from_str(
        r#"{"gas":"custom","gas_molar_mass_kg_mol":0.04401,"gas_heat_capacity_ratio":1.29,
            "gas_viscosity_ref_Pa_s":1.37e-5,"gas_viscosity_ref_temperature_K":273.0,
            "gas_sutherland_constant_K":222.0,"sutton_graves_k":1.898e-4}"#,
    )
    .unwrap();
    assert_eq!(cfg, custom_co2());
}

/// Peak heating of a hot gas (issue #14's reproducers: 3000 K).
fn hot_peak() -> ThermalInputs {
    ThermalInputs {
        density_kg_m3: 3.6e-5,
        velocity_m_s: 7000.0,
        temperature_K: 3000.0,
        pressure_Pa: 2.0,
        knudsen: 1.0,
    }
}

fn shield(thickness_m: f64, nodes: usize) -> ThermalConfig {
    ThermalConfig {
        aerogel_thickness_m: thickness_m,
        aerogel_nodes: nodes,
        ..ThermalConfig::default()
    }
}

#[test]
fn a_call_past_its_step_budget_fails_with_a_message_and_changes_nothing() {
    let mut m = ThermalModel::new(shield(1e-3, 8)).unwrap();
    m.set_inputs(hot_peak()).unwrap();
    let before = m.snapshot();
    m.set_max_steps_per_call(10);
    let e = m.advance_to(0.1).unwrap_err();
    assert!(matches!(e, ThermalError::Budget(_)), "{e:?}");
    let msg = e.to_string();
    assert!(
        msg.starts_with("thermal integrator: the step [0, 0.1] needed more than 10 internal steps: the integrator had reached t = ")
            && msg.ends_with("(take shorter communication steps, or loosen the tolerances)"),
        "{msg}"
    );
    assert_eq!(m.snapshot(), before);
    // With the default budget the same call completes, exactly as on a fresh model.
    m.set_max_steps_per_call(MAX_STEPS_PER_CALL);
    m.advance_to(0.1).unwrap();
    let mut fresh = ThermalModel::new(shield(1e-3, 8)).unwrap();
    fresh.set_inputs(hot_peak()).unwrap();
    fresh.advance_to(0.1).unwrap();
    assert_eq!(m.snapshot(), fresh.snapshot());
}

#[test]
fn parameters_the_integrator_cannot_handle_are_refused_and_the_limits_integrate() {
    let refused = |c: ThermalConfig| ThermalModel::new(c).err().unwrap().to_string();
    assert_eq!(
        refused(shield(1e-3, 300)),
        "parameter 'aerogel_nodes' must be in 1..=50, got 300"
    );
    for t in [1e-20, 9.99e-7] {
        assert_eq!(
            refused(shield(t, 8)),
            format!("parameter 'aerogel_thickness_m' must be 0 (a bare chip) or >= 1e-6 (a shield thinner than a micrometre is not a continuum), got {t}")
        );
    }
    assert_eq!(
        refused(ThermalConfig {
            rtol: 1e-20,
            ..ThermalConfig::default()
        }),
        "parameter 'rtol' must be in [1e-12, 0.1) (a smaller one is below what f64 steps resolve), got 0.00000000000000000001"
    );
    // The corners of the accepted ranges complete a 0.1 s step at peak heating within budget.
    for c in [
        shield(MIN_AEROGEL_THICKNESS_M, MAX_AEROGEL_NODES),
        shield(0.1, MAX_AEROGEL_NODES),
        ThermalConfig {
            rtol: MIN_RTOL,
            ..shield(MIN_AEROGEL_THICKNESS_M, 8)
        },
    ] {
        let mut m = ThermalModel::new(c).unwrap();
        m.set_inputs(hot_peak()).unwrap();
        m.advance_to(0.1).unwrap();
        assert_eq!(m.time_s(), 0.1);
        assert!(m.solver_stats().steps <= MAX_STEPS_PER_CALL);
    }
}

/// The smallest internal step is 4 eps |t|, not a fraction of the interval: one call over
/// 1e15 s behaves like one over 1e12 s (both reach the same radiative equilibrium), and a call
/// to DBL_MAX fails at once (the step overflows the temperatures) and changes nothing.
#[test]
fn the_minimum_internal_step_does_not_depend_on_the_interval() {
    let run = |t: f64| {
        let mut m = ThermalModel::new(ThermalConfig::default()).unwrap();
        m.set_inputs(hot_peak()).unwrap();
        m.advance_to(t).map(|_| m.chip_temperature_K())
    };
    let (a, b) = (run(1e12).unwrap(), run(1e15).unwrap());
    assert!((a - b).abs() <= 1e-9 * a, "{a} vs {b}");
    let mut m = ThermalModel::new(ThermalConfig::default()).unwrap();
    m.set_inputs(hot_peak()).unwrap();
    let before = m.snapshot();
    let e = m.advance_to(f64::MAX).unwrap_err().to_string();
    assert!(
        e.contains("the right-hand side failed") && e.contains("a state left the model's domain"),
        "{e}"
    );
    assert_eq!(m.snapshot(), before);
}

// ----- incidence, attitude, sunlight, pressure-dependent aerogel (issue 15, section 5) -----

fn with_aoa(deg: f64) -> ThermalConfig {
    ThermalConfig {
        angle_of_attack_rad: deg.to_radians(),
        ..ThermalConfig::default()
    }
}

#[test]
fn incidence_30_deg_halves_the_free_molecular_flux() {
    // q = 1/2 alpha rho v^3 sin(theta) (Schaaf and Chambre): sin 30 deg = 1/2.
    let inp = fm_inputs(2.6e-7, 4176.0, 194.0);
    let flux = |c: ThermalConfig| {
        let mut m = ThermalModel::new(c).unwrap();
        m.set_inputs(inp).unwrap();
        m.heat_flux_W_m2()
    };
    let q90 = flux(ThermalConfig::default());
    let q30 = flux(with_aoa(30.0));
    assert_eq!(q90, 0.5 * 2.6e-7 * 4176f64.powi(3));
    assert!((q30 / q90 - 0.5).abs() < 1e-12, "{q30} / {q90}");
    // pi/2 itself is the default, bit for bit.
    assert_eq!(
        flux(ThermalConfig {
            angle_of_attack_rad: std::f64::consts::FRAC_PI_2,
            ..ThermalConfig::default()
        })
        .to_bits(),
        q90.to_bits()
    );
    // Tumbling: the mean projected area, half the broadside flux, in every regime.
    let tumbling = ThermalConfig {
        attitude: Attitude::Tumbling,
        ..ThermalConfig::default()
    };
    assert_eq!(flux(tumbling.clone()), 0.5 * q90);
    for kn in [50.0, 5.0, 1.0, 0.3, 0.01] {
        let inp = ThermalInputs {
            knudsen: kn,
            ..fm_inputs(1e-4, 2000.0, 200.0)
        };
        let f = |c: ThermalConfig| {
            let mut m = ThermalModel::new(c).unwrap();
            m.set_inputs(inp).unwrap();
            m.heat_flux_W_m2()
        };
        let (b, a) = (f(ThermalConfig::default()), f(with_aoa(30.0)));
        // Matting's bridge and the smooth blend are homogeneous of degree 1 in (q_fm, q_c).
        assert!((a / b - 0.5).abs() < 1e-12, "Kn = {kn}: {a} / {b}");
        assert!((f(tumbling.clone()) / b - 0.5).abs() < 1e-12, "Kn = {kn}");
    }
}

#[test]
fn a_tumbling_bare_chip_equilibrates_at_half_the_flux_shared_by_its_faces() {
    // Bare chip, fixed sink: 2 eps sigma (T^4 - Ts^4) = q / 2. With a shield the two faces
    // take q / 4 each: the chip's own face is heated directly.
    let q = 2e4;
    let v = 7000.0;
    let inp = fm_inputs(q / (0.5 * v * v * v), v, 200.0);
    let cfg = ThermalConfig {
        attitude: Attitude::Tumbling,
        ..bare_fixed_sink(3.0)
    };
    let mut m = ThermalModel::new(cfg).unwrap();
    m.set_inputs(inp).unwrap();
    m.advance_to(200.0).unwrap();
    let t_eq = (0.5 * q / (2.0 * 0.8 * STEFAN_BOLTZMANN) + 3f64.powi(4)).powf(0.25);
    assert!((m.chip_temperature_K() / t_eq - 1.0).abs() < 1e-6);
    assert!((m.heat_load_J_m2() - 0.5 * q * 200.0).abs() < 1e-9 * q * 200.0);
    // Shielded: steady state q/2 = eps sigma (T0^4 + Tc^4 - 2 Ts^4). Tumbling, each face
    // takes q/4: the steady state is symmetric (no conduction through the shield) and both
    // faces sit at the bare tumbling chip's equilibrium.
    let shielded = |attitude| {
        let cfg = ThermalConfig {
            attitude,
            aerogel_thickness_m: 1e-3,
            ..bare_fixed_sink(3.0)
        };
        let mut m = ThermalModel::new(cfg).unwrap();
        m.set_inputs(inp).unwrap();
        m.advance_to(3000.0).unwrap();
        let (t0, tc) = (m.surface_temperature_K(), m.chip_temperature_K());
        let rad = 0.8 * STEFAN_BOLTZMANN * (t0.powi(4) + tc.powi(4) - 2.0 * 3f64.powi(4));
        let qa = m.heat_flux_W_m2();
        assert!((rad / qa - 1.0).abs() < 1e-6, "{rad} vs {qa}");
        assert!(m.energy_balance_residual_J_m2().abs() < 1e-6 * m.heat_load_J_m2());
        (t0, tc)
    };
    let (t0b, tcb) = shielded(Attitude::Broadside);
    let (t0t, tct) = shielded(Attitude::Tumbling);
    assert!(t0b > tcb + 50.0, "{t0b} {tcb}");
    for t in [t0t, tct] {
        assert!((t / t_eq - 1.0).abs() < 1e-6, "{t} vs {t_eq}");
    }
}

#[test]
fn sunlight_heats_the_chip_to_its_radiative_equilibrium_and_closes_the_energy_balance() {
    // Vacuum, fixed sink: alpha_s S cos(z) = 2 eps sigma (T^4 - Ts^4).
    for (s, z_deg) in [(2600.0, 0.0), (2600.0, 60.0), (1361.0, 30.0)] {
        let cfg = ThermalConfig {
            solar_flux_W_m2: s,
            solar_zenith_angle_rad: f64::to_radians(z_deg),
            ..bare_fixed_sink(3.0)
        };
        let mut m = ThermalModel::new(cfg).unwrap();
        let absorbed = 0.7 * s * f64::to_radians(z_deg).cos();
        assert!((m.solar_flux_absorbed_W_m2() - absorbed).abs() < 1e-12 * s);
        m.advance_to(2000.0).unwrap();
        let t_eq = (absorbed / (2.0 * 0.8 * STEFAN_BOLTZMANN) + 3f64.powi(4)).powf(0.25);
        let tc = m.chip_temperature_K();
        assert!(
            (tc / t_eq - 1.0).abs() < 1e-6,
            "S = {s}, z = {z_deg}: {tc} vs {t_eq}"
        );
        assert!((m.solar_energy_J_m2() - absorbed * 2000.0).abs() < 1e-9 * absorbed * 2000.0);
        assert_eq!(m.heat_load_J_m2(), 0.0);
        let r = m.energy_balance_residual_J_m2();
        assert!(r.abs() < 1e-6 * m.radiated_energy_J_m2(), "residual {r}");
    }
    // With a shield the sun falls on the chip's (leeward) face: the chip is hotter than the
    // shield's surface in vacuum.
    let cfg = ThermalConfig {
        solar_flux_W_m2: 2600.0,
        aerogel_thickness_m: 1e-3,
        ..bare_fixed_sink(3.0)
    };
    let mut m = ThermalModel::new(cfg).unwrap();
    m.advance_to(5000.0).unwrap();
    assert!(m.chip_temperature_K() > m.surface_temperature_K() + 1.0);
    assert!(m.energy_balance_residual_J_m2().abs() < 1e-6 * m.solar_energy_J_m2());
    // No sun, no effect: absorptivity and zenith angle leave the default bit-identical.
    let run = |c: ThermalConfig| {
        let mut m = ThermalModel::new(c).unwrap();
        m.set_inputs(fm_inputs(1e-7, 6000.0, 200.0)).unwrap();
        m.advance_to(10.0).unwrap();
        m.snapshot()
    };
    assert_eq!(
        run(ThermalConfig {
            solar_absorptivity: 0.3,
            solar_zenith_angle_rad: 1.0,
            ..ThermalConfig::default()
        }),
        run(ThermalConfig::default())
    );
}

#[test]
fn the_pressure_model_takes_the_aerogel_conductivity_from_the_pressure_input() {
    let fit = KnudsenFit::published();
    let cfg = ThermalConfig {
        aerogel_conductivity_model: AerogelConductivityModel::Pressure,
        aerogel_thickness_m: 1e-3,
        aerogel_nodes: 32,
        rtol: 1e-10,
        ..bare_fixed_sink(3.0)
    };
    for p in [0.0, 1e3, aerogel::ATM_PA] {
        let mut m = ThermalModel::new(cfg.clone()).unwrap();
        let v = 7000.0;
        let q = 1e4;
        let inp = ThermalInputs {
            pressure_Pa: p,
            ..fm_inputs(q / (0.5 * v * v * v), v, 200.0)
        };
        m.set_inputs(inp).unwrap();
        let k = m.aerogel_solid_gas_conductivity_W_mK();
        assert_eq!(k, fit.conductivity_W_mK(p));
        if p == aerogel::ATM_PA {
            assert!((k / 9.3e-3 - 1.0).abs() < 1e-12);
        }
        // The steady conduction integral with this k (as for the constant model).
        m.advance_to(1000.0).unwrap();
        let (t0, tc) = (m.surface_temperature_K(), m.chip_temperature_K());
        let es = 0.8 * STEFAN_BOLTZMANN;
        let f_back = es * (tc.powi(4) - 3f64.powi(4));
        let k_int = k * (t0 - tc)
            + 16.0 * STEFAN_BOLTZMANN / (3.0 * 2400.0) * (t0.powi(4) - tc.powi(4)) / 4.0;
        assert!(
            (k_int / 1e-3 - f_back).abs() < 1e-3 * f_back,
            "p = {p}: conduction {} vs back radiation {f_back}",
            k_int / 1e-3
        );
    }
    // The constant model ignores the pressure.
    let mut m = ThermalModel::new(shield(1e-3, 8)).unwrap();
    m.set_inputs(fm_inputs(1e-7, 6000.0, 200.0)).unwrap();
    assert_eq!(m.aerogel_solid_gas_conductivity_W_mK(), 9.3e-3);
}

#[test]
fn bad_environment_parameters_are_refused_by_name() {
    let refused = |c: ThermalConfig| ThermalModel::new(c).err().unwrap().to_string();
    assert_eq!(
        refused(with_aoa(-1.0)),
        format!("parameter 'angle_of_attack_rad' must be in [0, pi/2] rad ([0, 90] deg; pi/2 = broadside), got {}", f64::to_radians(-1.0))
    );
    assert!(
        refused(with_aoa(91.0)).starts_with("parameter 'angle_of_attack_rad' must be in [0, pi/2]")
    );
    assert_eq!(
        refused(ThermalConfig {
            attitude: Attitude::Tumbling,
            ..with_aoa(30.0)
        }),
        format!("parameter 'angle_of_attack_rad' applies only to attitude = broadside (a tumbling plate averages over every orientation), got {} rad with attitude = tumbling", f64::to_radians(30.0))
    );
    assert_eq!(
        refused(ThermalConfig {
            solar_flux_W_m2: -1.0,
            ..ThermalConfig::default()
        }),
        "parameter 'solar_flux_W_m2' must be in [0, 1e5] W/m2 (Venus above the clouds: about 2600), got -1"
    );
    assert!(refused(ThermalConfig {
        solar_flux_W_m2: f64::NAN,
        ..ThermalConfig::default()
    })
    .contains("'solar_flux_W_m2'"));
    assert_eq!(
        refused(ThermalConfig {
            solar_absorptivity: 1.5,
            ..ThermalConfig::default()
        }),
        "parameter 'solar_absorptivity' must be in [0, 1], got 1.5"
    );
    assert!(refused(ThermalConfig {
        solar_zenith_angle_rad: 2.0,
        ..ThermalConfig::default()
    })
    .starts_with("parameter 'solar_zenith_angle_rad' must be in [0, pi/2]"));
    assert_eq!(
        refused(ThermalConfig {
            aerogel_conductivity_model: AerogelConductivityModel::Pressure,
            aerogel_conductivity_W_mK: 5e-3,
            ..ThermalConfig::default()
        }),
        "parameter 'aerogel_conductivity_W_mK' applies only to aerogel_conductivity_model = constant (the pressure model is the fit to the published points), got 0.005 W/(m K)"
    );
    // The ends of the ranges integrate: the largest solar flux at normal incidence, edge-on
    // flow, the sun at grazing incidence.
    for c in [
        ThermalConfig {
            solar_flux_W_m2: MAX_SOLAR_FLUX_W_M2,
            solar_absorptivity: 1.0,
            ..shield(1e-3, 8)
        },
        ThermalConfig {
            solar_flux_W_m2: MAX_SOLAR_FLUX_W_M2,
            solar_absorptivity: 1.0,
            ..ThermalConfig::default()
        },
        with_aoa(0.0),
        ThermalConfig {
            solar_flux_W_m2: 2600.0,
            solar_zenith_angle_rad: std::f64::consts::FRAC_PI_2,
            ..ThermalConfig::default()
        },
    ] {
        let mut m = ThermalModel::new(c).unwrap();
        m.set_inputs(hot_peak()).unwrap();
        m.advance_to(100.0).unwrap();
        assert!(m.chip_temperature_K().is_finite());
    }
    // Keywords.
    assert_eq!("Tumbling".parse::<Attitude>(), Ok(Attitude::Tumbling));
    assert_eq!(
        "sideways".parse::<Attitude>().unwrap_err().to_string(),
        r#"must be "broadside" or "tumbling""#
    );
    assert_eq!(
        "pressure".parse::<AerogelConductivityModel>(),
        Ok(AerogelConductivityModel::Pressure)
    );
    assert!("vacuum".parse::<AerogelConductivityModel>().is_err());
}

#[test]
fn an_me_event_exactly_on_the_limit_follows_the_heating_rate() {
    // CVODE often locates the limit's root where the indicator is exactly 0.0.
    let cfg = bare_fixed_sink(0.0);
    let limit = cfg.temperature_limit_K;
    let mut m = ThermalModel::new(cfg).unwrap();
    let q = 2.0 * 0.8 * STEFAN_BOLTZMANN * 1900f64.powi(4);
    let v = 7000.0;
    let rho = q / (0.5 * v * v * v);
    // Heating through the limit: over it from the event on.
    m.me_set_time_and_inputs(10.0, fm_inputs(rho, v, 200.0))
        .unwrap();
    m.me_set_states(&[limit, 0.0, 0.0, 0.0]).unwrap();
    assert_eq!(m.me_event_indicators().unwrap()[1], 0.0);
    assert!(m.me_derivatives().unwrap()[0] > 0.0);
    assert!(!m.chip_over_limit());
    assert_eq!(m.me_event(), (true, false));
    assert!(m.chip_over_limit());
    // Cooling through it (no flux, radiating): under it from the event on.
    m.me_set_time_and_inputs(20.0, ThermalInputs::vacuum(200.0))
        .unwrap();
    m.me_set_states(&[limit, 0.0, 0.0, 0.0]).unwrap();
    assert!(m.me_derivatives().unwrap()[0] < 0.0);
    assert_eq!(m.me_event(), (true, false));
    assert!(!m.chip_over_limit());
    // Off the limit the temperature decides, whatever the rate.
    m.me_set_states(&[limit + 1e-9, 0.0, 0.0, 0.0]).unwrap();
    assert_eq!(m.me_event(), (true, false));
    assert!(m.chip_over_limit());
}
