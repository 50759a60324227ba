//! Tests of the power model against analytic references.

use super::*;

/// A store with only the given constant payload-mode load (no sleep power), no ESR, no leakage.
fn ideal(p_load: f64) -> PowerConfig {
    PowerConfig {
        esr_ohm: 0.0,
        leakage_conductance_S: 0.0,
        mcu_sleep_power_W: 0.0,
        mcu_active_power_W: p_load,
        payload_power_W: 0.0,
        radio_power_W: 0.0,
        ..PowerConfig::default()
    }
}

fn on() -> PowerInputs {
    PowerInputs {
        payload_enable: true,
        ..PowerInputs::default()
    }
}

/// Advances in communication steps of `dt` until brown-out or t_max; returns the outcome step end.
fn run_until_brownout(m: &mut PowerModel, dt: f64, t_max: f64) -> Option<f64> {
    let mut t = m.time_s();
    while t < t_max {
        t += dt;
        let o = m.advance_to(t).unwrap();
        if o.brownout_in_step {
            return Some(t);
        }
    }
    None
}

#[test]
fn model_is_send() {
    fn assert_send<T: Send>() {}
    assert_send::<PowerModel>();
}

#[test]
fn ideal_constant_load_browns_out_at_the_energy_time() {
    let p = 5e-3;
    let cfg = ideal(p);
    let c = cfg.nominal_capacitance_F();
    let t_ref = 0.5 * c * (2.7f64.powi(2) - 1.8f64.powi(2)) / p;
    let mut m = PowerModel::new(cfg).unwrap();
    m.set_inputs(on()).unwrap();
    let step_end = run_until_brownout(&mut m, 0.007, 1.0).expect("no brown-out");
    assert!(m.brownout());
    let tb = m.brownout_time_s();
    assert!(
        (tb - t_ref).abs() < 1e-7 * t_ref,
        "brown-out at {tb}, expected {t_ref}"
    );
    assert!(step_end >= tb && step_end - 0.007 < tb);
    // After brown-out nothing is drawn: the voltage stays at V_min, energy delivered is fixed.
    assert!((m.voltage_V() - 1.8).abs() < 1e-8);
    let e = m.energy_delivered_J();
    assert!((e - p * t_ref).abs() < 1e-7 * e);
    m.advance_to(10.0).unwrap();
    assert_eq!(m.energy_delivered_J(), e);
    assert!((m.voltage_V() - 1.8).abs() < 1e-8);
    assert_eq!(m.load_power_W(), 0.0);
    assert_eq!(m.state_of_charge(), 0.0);
    assert_eq!(m.brownout_count(), 1);
}

/// Analytic discharge through an ESR at constant power P: with the terminal voltage u,
/// v = u + P R / u, i = P / u, so t(u) = (C/P) [u^2/2 - P R ln u] from u to u0, and the ESR loss is
/// C R P [ln u + P R / (2 u^2)] from u to u0.
fn esr_reference(c: f64, r: f64, p: f64, v0: f64, u_end: f64) -> (f64, f64) {
    let u0 = 0.5 * (v0 + (v0 * v0 - 4.0 * p * r).sqrt());
    let f = |u: f64| u * u / 2.0 - p * r * u.ln();
    let g = |u: f64| u.ln() + p * r / (2.0 * u * u);
    ((c / p) * (f(u0) - f(u_end)), c * r * p * (g(u0) - g(u_end)))
}

#[test]
fn esr_discharge_matches_analytic_terminal_voltage_solution() {
    let p = 5e-3;
    let r = 50.0;
    let cfg = PowerConfig {
        esr_ohm: r,
        ..ideal(p)
    };
    let c = cfg.nominal_capacitance_F();
    let mut m = PowerModel::new(cfg).unwrap();
    m.set_inputs(on()).unwrap();
    // Initial terminal voltage.
    let u0 = 0.5 * (2.7 + (2.7f64 * 2.7 - 4.0 * p * r).sqrt());
    assert!((m.terminal_voltage_V() - u0).abs() < 1e-12);
    run_until_brownout(&mut m, 0.01, 1.0).expect("no brown-out");
    let (t_ref, esr_ref) = esr_reference(c, r, p, 2.7, 1.8);
    let tb = m.brownout_time_s();
    assert!(
        (tb - t_ref).abs() < 1e-6 * t_ref,
        "brown-out at {tb}, expected {t_ref}"
    );
    // Brown-out happens at the terminals: the capacitor is still at V_min + P R / V_min.
    assert!((m.voltage_V() - (1.8 + p * r / 1.8)).abs() < 1e-6);
    assert!(
        (m.esr_loss_J() - esr_ref).abs() < 1e-6 * esr_ref,
        "ESR loss {} vs {esr_ref}",
        m.esr_loss_J()
    );
    assert!(
        m.energy_balance_residual_J().abs() < 1e-7 * 0.5 * c * 2.7 * 2.7,
        "{}",
        m.energy_balance_residual_J()
    );
}

#[test]
fn voltage_collapse_is_a_brownout_when_it_comes_first() {
    // Large ESR and low V_min: the load collapses at u = sqrt(P R) (v^2 = 4 P R) before u = V_min.
    let p = 5e-3;
    let r = 200.0;
    let cfg = PowerConfig {
        esr_ohm: r,
        min_voltage_V: 0.5,
        restart_voltage_V: 1.0,
        ..ideal(p)
    };
    let c = cfg.nominal_capacitance_F();
    let mut m = PowerModel::new(cfg).unwrap();
    m.set_inputs(on()).unwrap();
    run_until_brownout(&mut m, 0.01, 1.0).expect("no brown-out");
    let u_c = (p * r).sqrt();
    assert!(u_c > 0.5);
    let (t_ref, _) = esr_reference(c, r, p, 2.7, u_c);
    let tb = m.brownout_time_s();
    assert!(
        (tb - t_ref).abs() < 1e-5 * t_ref,
        "collapse at {tb}, expected {t_ref}"
    );
    assert!((m.voltage_V() - 2.0 * u_c).abs() < 1e-5);
}

#[test]
fn load_that_cannot_be_supplied_browns_out_immediately() {
    let cfg = PowerConfig {
        esr_ohm: 1000.0,
        ..ideal(5e-3)
    };
    let mut m = PowerModel::new(cfg).unwrap();
    m.advance_to(1.0).unwrap();
    m.set_inputs(on()).unwrap();
    assert!(m.brownout());
    let o = m.advance_to(2.0).unwrap();
    assert!(o.brownout_in_step);
    assert_eq!(m.brownout_time_s(), 1.0);
    assert_eq!(m.bits_transmitted(), 0.0);
}

#[test]
fn leakage_only_decays_exponentially() {
    let g = 1e-6;
    let cfg = PowerConfig {
        leakage_conductance_S: g,
        ..ideal(0.0)
    };
    let c = cfg.nominal_capacitance_F();
    let mut m = PowerModel::new(cfg).unwrap();
    for k in 1..=20 {
        m.advance_to(k as f64 * 5.0).unwrap();
    }
    let v_ref = 2.7 * (-100.0 * g / c).exp();
    assert!(
        (m.voltage_V() - v_ref).abs() < 1e-8 * v_ref,
        "{} vs {v_ref}",
        m.voltage_V()
    );
    // The step size carries over the calls: 20 calls cost at most the one-call run's steps
    // plus one landing step per call.
    let mut one = PowerModel::new(m.config().clone()).unwrap();
    one.advance_to(100.0).unwrap();
    let (steps, single) = (m.solver_stats().steps, one.solver_stats().steps);
    assert!(
        steps <= single + 20,
        "{steps} steps in 20 calls, {single} in one"
    );
    let e_leak = 0.5 * c * (2.7f64.powi(2) - v_ref * v_ref);
    assert!((m.leakage_loss_J() - e_leak).abs() < 1e-8 * e_leak);
}

#[test]
fn energy_is_conserved_with_esr_leakage_harvest_and_switching() {
    let cfg = PowerConfig {
        leakage_conductance_S: 2e-6,
        allow_restart: true,
        ..PowerConfig::default()
    };
    let mut m = PowerModel::new(cfg).unwrap();
    let plan = [
        (
            PowerInputs {
                payload_enable: false,
                chip_temperature_K: 300.0,
                harvest_power_W: 0.0,
            },
            2.0,
        ),
        (
            PowerInputs {
                payload_enable: true,
                chip_temperature_K: 320.0,
                harvest_power_W: 0.0,
            },
            0.2,
        ),
        (
            PowerInputs {
                payload_enable: false,
                chip_temperature_K: 330.0,
                harvest_power_W: 1e-4,
            },
            10.0,
        ),
        (
            PowerInputs {
                payload_enable: true,
                chip_temperature_K: 310.0,
                harvest_power_W: 2e-3,
            },
            1.0,
        ),
        (
            PowerInputs {
                payload_enable: false,
                chip_temperature_K: 298.15,
                harvest_power_W: 5e-3,
            },
            5.0,
        ),
    ];
    let mut t = 0.0;
    for (inp, dur) in plan {
        m.set_inputs(inp).unwrap();
        for _ in 0..7 {
            t += dur / 7.0;
            m.advance_to(t).unwrap();
            let r = m.energy_balance_residual_J();
            assert!(
                r.abs() < 1e-6 * 0.5 * m.config().nominal_capacitance_F() * 2.7 * 2.7,
                "residual {r} J at t = {t}"
            );
        }
    }
    // The heavy payload browned the chip out, harvesting restarted it and finally held it at the
    // charging limit.
    assert!(m.brownout_count() >= 1, "no brown-out");
    assert!(!m.brownout());
    assert!(m.at_charge_limit(), "v = {}", m.voltage_V());
    assert!((m.voltage_V() - 2.7).abs() < 1e-6);
    assert!(m.esr_loss_J() > 0.0 && m.leakage_loss_J() > 0.0 && m.energy_harvested_J() > 0.0);
}

#[test]
fn capacitance_derating_conserves_charge_and_books_the_energy() {
    let cfg = PowerConfig {
        capacitance_temp_coeff_1_K: -2e-3,
        ..PowerConfig::default()
    };
    let mut m = PowerModel::new(cfg).unwrap();
    m.advance_to(1.0).unwrap();
    let q = m.charge_C();
    m.set_inputs(PowerInputs {
        chip_temperature_K: 398.15,
        ..PowerInputs::default()
    })
    .unwrap();
    assert!((m.capacitance_F() - 80.5e-6 * 0.8).abs() < 1e-15);
    assert_eq!(m.charge_C(), q);
    m.advance_to(3.0).unwrap();
    assert!(m.derating_energy_J() > 0.0);
    assert!(
        m.energy_balance_residual_J().abs() < 1e-6 * 0.5 * 80.5e-6 * 2.7 * 2.7,
        "{}",
        m.energy_balance_residual_J()
    );
}

#[test]
fn bits_accrue_at_rate_times_duty_while_payload_is_on_and_alive() {
    let cfg = PowerConfig::default();
    let rate_duty = cfg.data_rate_bit_s * cfg.radio_duty_cycle;
    let p_on = cfg.payload_mode_power_W();
    let mut m = PowerModel::new(cfg).unwrap();
    m.advance_to(1.0).unwrap();
    assert_eq!(m.bits_transmitted(), 0.0);
    assert_eq!(m.load_power_W(), 5e-6);
    m.set_inputs(on()).unwrap();
    assert_eq!(m.load_power_W(), p_on);
    m.advance_to(1.01).unwrap();
    assert!((m.bits_transmitted() - rate_duty * 0.01).abs() < 1e-9);
    m.set_inputs(PowerInputs::default()).unwrap();
    m.advance_to(2.0).unwrap();
    assert!((m.bits_transmitted() - rate_duty * 0.01).abs() < 1e-9);
    assert!((m.payload_on_time_s() - 0.01).abs() < 1e-12);
    // Payload on until brown-out: bits stop at the brown-out time.
    m.set_inputs(on()).unwrap();
    run_until_brownout(&mut m, 0.01, 10.0).expect("no brown-out");
    let on_time = 0.01 + (m.brownout_time_s() - 2.0);
    assert!((m.payload_on_time_s() - on_time).abs() < 1e-12);
    assert!((m.bits_transmitted() - rate_duty * on_time).abs() < 1e-6);
    m.advance_to(20.0).unwrap();
    assert!((m.bits_transmitted() - rate_duty * on_time).abs() < 1e-6);
    // The default 80.5 uF store runs the payload for well under a second.
    assert!(on_time < 0.1, "on-time {on_time} s");
}

#[test]
fn derating_is_neutral_at_the_reference_temperature() {
    let neutral = PowerConfig {
        capacitance_temp_coeff_1_K: 0.0,
        esr_temp_coeff_1_K: 0.0,
        leakage_doubling_K: 1e12,
        ..PowerConfig::default()
    };
    let derating = PowerConfig {
        capacitance_temp_coeff_1_K: -1e-3,
        esr_temp_coeff_1_K: -5e-3,
        leakage_doubling_K: 10.0,
        ..PowerConfig::default()
    };
    assert_eq!(neutral.derated(298.15), derating.derated(298.15));
    let (c, r, g) = derating.derated(308.15);
    assert!((g - 2e-7).abs() < 1e-20, "leakage doubles per 10 K");
    assert!((c - 80.5e-6 * 0.99).abs() < 1e-15 && (r - 10.0 * 0.95).abs() < 1e-12);
    let mut a = PowerModel::new(neutral).unwrap();
    let mut b = PowerModel::new(derating).unwrap();
    for m in [&mut a, &mut b] {
        m.set_inputs(PowerInputs {
            payload_enable: true,
            chip_temperature_K: 298.15,
            harvest_power_W: 0.0,
        })
        .unwrap();
        m.advance_to(0.02).unwrap();
    }
    assert_eq!(a.voltage_V().to_bits(), b.voltage_V().to_bits());
    assert_eq!(a.esr_loss_J().to_bits(), b.esr_loss_J().to_bits());
}

#[test]
fn dead_chip_does_not_restart_by_default_but_can_with_harvesting() {
    for allow in [false, true] {
        let cfg = PowerConfig {
            allow_restart: allow,
            ..PowerConfig::default()
        };
        let mut m = PowerModel::new(cfg).unwrap();
        m.set_inputs(on()).unwrap();
        run_until_brownout(&mut m, 0.01, 10.0).expect("no brown-out");
        m.set_inputs(PowerInputs {
            payload_enable: true,
            harvest_power_W: 1e-3,
            ..PowerInputs::default()
        })
        .unwrap();
        let t = m.time_s();
        let mut restarted = false;
        for k in 1..=100 {
            restarted |= m.advance_to(t + 0.01 * k as f64).unwrap().restart_in_step;
        }
        assert_eq!(restarted, allow);
        assert_eq!(m.brownout(), !allow || m.brownout_count() > 1);
        if !allow {
            // The capacitor still charges (up to the limit) but the loads stay off.
            assert!(m.at_charge_limit());
            assert_eq!(m.load_power_W(), 0.0);
        }
    }
}

#[test]
fn bad_parameters_are_rejected_by_name() {
    let cases: Vec<(PowerConfig, &str)> = vec![
        (
            PowerConfig {
                area_m2: -1.0,
                ..Default::default()
            },
            "parameter 'area_m2' must be > 0, got -1",
        ),
        (
            PowerConfig {
                esr_ohm: -1.0,
                ..Default::default()
            },
            "esr_ohm",
        ),
        (
            PowerConfig {
                min_voltage_V: 3.0,
                ..Default::default()
            },
            "initial_voltage_V",
        ),
        (
            PowerConfig {
                max_voltage_V: 2.0,
                ..Default::default()
            },
            "max_voltage_V",
        ),
        (
            PowerConfig {
                radio_duty_cycle: 1.5,
                ..Default::default()
            },
            "radio_duty_cycle",
        ),
        (
            PowerConfig {
                restart_voltage_V: 1.0,
                ..Default::default()
            },
            "restart_voltage_V",
        ),
        (
            PowerConfig {
                leakage_doubling_K: 0.0,
                ..Default::default()
            },
            "leakage_doubling_K",
        ),
        (
            PowerConfig {
                areal_capacitance_F_m2: f64::NAN,
                ..Default::default()
            },
            "areal_capacitance_F_m2",
        ),
    ];
    for (cfg, needle) in cases {
        let e = PowerModel::new(cfg).err().expect("must be rejected");
        assert!(e.to_string().contains(needle), "{e} does not name {needle}");
    }
    let mut m = PowerModel::new(PowerConfig::default()).unwrap();
    let e = m
        .set_inputs(PowerInputs {
            harvest_power_W: -1.0,
            ..PowerInputs::default()
        })
        .unwrap_err();
    assert!(e.to_string().contains("harvest_power_W"), "{e}");
    let e = m
        .set_inputs(PowerInputs {
            chip_temperature_K: 0.0,
            ..PowerInputs::default()
        })
        .unwrap_err();
    assert!(e.to_string().contains("chip_temperature_K"), "{e}");
    assert!(m.advance_to(-1.0).is_err());
    assert!(serde_json::from_str::<PowerConfig>(r#"{"esr":1}"#).is_err());
}

fn outputs(m: &PowerModel) -> Vec<u64> {
    [
        m.time_s(),
        m.voltage_V(),
        m.terminal_voltage_V(),
        m.esr_loss_J(),
        m.leakage_loss_J(),
        m.energy_delivered_J(),
        m.energy_harvested_J(),
        m.bits_transmitted(),
        m.brownout_time_s(),
        if m.brownout() { 1.0 } else { 0.0 },
    ]
    .iter()
    .map(|x| x.to_bits())
    .collect()
}

#[test]
fn snapshot_restore_continues_bit_identically() {
    let cfg = PowerConfig {
        leakage_conductance_S: 1e-6,
        allow_restart: true,
        ..PowerConfig::default()
    };
    let plan = [
        PowerInputs {
            payload_enable: true,
            chip_temperature_K: 330.0,
            harvest_power_W: 0.0,
        },
        PowerInputs {
            payload_enable: true,
            chip_temperature_K: 340.0,
            harvest_power_W: 0.0,
        },
        PowerInputs {
            payload_enable: true,
            chip_temperature_K: 340.0,
            harvest_power_W: 3e-3,
        },
        PowerInputs {
            payload_enable: false,
            chip_temperature_K: 300.0,
            harvest_power_W: 3e-3,
        },
    ];
    let run = |m: &mut PowerModel, t0: f64| -> Vec<Vec<u64>> {
        let mut out = Vec::new();
        for (k, inp) in plan.iter().enumerate() {
            m.set_inputs(*inp).unwrap();
            for j in 0..5 {
                m.advance_to(t0 + 0.1 * (k as f64) + 0.02 * (j + 1) as f64)
                    .unwrap();
                out.push(outputs(m));
            }
        }
        out
    };
    let mut a = PowerModel::new(cfg.clone()).unwrap();
    a.set_inputs(on()).unwrap();
    a.advance_to(0.013).unwrap();
    let snap = a.snapshot();
    let json = serde_json::to_string(&snap).unwrap();
    let continued = run(&mut a, 0.013);
    assert!(
        a.brownout_count() >= 1,
        "the history should include a brown-out"
    );
    a.restore(&snap).unwrap();
    let restored = run(&mut a, 0.013);
    assert_eq!(continued, restored);
    let snap2: PowerSnapshot = serde_json::from_str(&json).unwrap();
    assert_eq!(snap2, snap);
    let mut b = PowerModel::new(cfg).unwrap();
    b.restore(&snap2).unwrap();
    assert_eq!(continued, run(&mut b, 0.013));
}

#[test]
fn a_call_past_its_step_budget_fails_with_a_message_and_changes_nothing() {
    let mut m = PowerModel::new(PowerConfig::default()).unwrap();
    m.set_inputs(on()).unwrap();
    let before = m.snapshot();
    m.set_max_steps_per_call(10);
    let e = m.advance_to(600.0).unwrap_err();
    assert!(matches!(e, PowerError::Budget(_)), "{e:?}");
    let msg = e.to_string();
    assert!(
        msg.starts_with("power integrator: the step [0, 600] needed more than 10 internal steps: the integrator had reached t = "),
        "{msg}"
    );
    assert_eq!(m.snapshot(), before);
    m.set_max_steps_per_call(MAX_STEPS_PER_CALL);
    m.advance_to(600.0).unwrap();
    let mut fresh = PowerModel::new(PowerConfig::default()).unwrap();
    fresh.set_inputs(on()).unwrap();
    fresh.advance_to(600.0).unwrap();
    assert_eq!(m.snapshot(), fresh.snapshot());
}

/// atol_charge = 1e12 made a 1 ms step run for ever (the charge chattered across the charging
/// limit); tolerances the integrator cannot use are refused, the loosest accepted one runs a
/// whole mission in one call within the budget, and so does a 1e15 s call.
#[test]
fn tolerances_the_integrator_cannot_use_are_refused() {
    let refused = |c: PowerConfig| PowerModel::new(c).err().unwrap().to_string();
    assert_eq!(
        refused(PowerConfig {
            atol_charge_C: 1e12,
            ..PowerConfig::default()
        }),
        "parameter 'atol_charge_C' must be in (0, 1e-9] (a looser one lets the charge chatter across the charging limit), got 1000000000000"
    );
    assert_eq!(
        refused(PowerConfig {
            rtol: 1e-13,
            ..PowerConfig::default()
        }),
        "parameter 'rtol' must be in [1e-12, 0.1) (a smaller one is below what f64 steps resolve), got 0.0000000000001"
    );
    for (c, t) in [
        (
            PowerConfig {
                atol_charge_C: MAX_ATOL_CHARGE_C,
                ..PowerConfig::default()
            },
            600.0,
        ),
        (
            PowerConfig {
                rtol: MIN_RTOL,
                ..PowerConfig::default()
            },
            600.0,
        ),
        (PowerConfig::default(), 1e15),
    ] {
        let mut m = PowerModel::new(c).unwrap();
        m.set_inputs(on()).unwrap();
        m.advance_to(t).unwrap();
        assert_eq!(m.time_s(), t);
    }
}
