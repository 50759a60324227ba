//! ChipSatPower as a Model Exchange FMU, in-process: the states and the right-hand side
//! against the ideal capacitor's analytic solution, the brown-out as a state event, bad state
//! vectors and FMU states in Model Exchange.

mod common;
use aem_chipsat_power::vr;
use common::*;

const C: f64 = 0.805 * 1e-4; // default areal capacitance x area, F
const P_PAYLOAD: f64 = 3e-3 + 1e-3 + 0.1 * 25e-3; // active + payload + duty x radio, W
const N: usize = 6; // continuous states
const NZ: usize = 5; // event indicators

/// Model Exchange instance of the ideal capacitor (no ESR, no leakage) with the payload on,
/// in Continuous-Time Mode at t = 0.
fn ideal_me() -> Fmu {
    let fmu = Fmu::instantiate_me();
    assert_eq!(fmu.setup(0.0, 0.05), OK);
    assert_eq!(fmu.enter(), OK);
    assert_eq!(fmu.set_real(vr::ESR, 0.0), OK);
    assert_eq!(fmu.set_real(vr::LEAKAGE_CONDUCTANCE, 0.0), OK);
    assert_eq!(fmu.set_boolean(vr::PAYLOAD_ENABLE, true), OK);
    assert_eq!(fmu.exit(), OK);
    let (st, e) = fmu.new_discrete_states();
    assert_eq!(
        (st, e.newDiscreteStatesNeeded, e.terminateSimulation),
        (OK, 0, 0)
    );
    assert_eq!(fmu.enter_continuous_time_mode(), OK);
    fmu
}

fn rhs(fmu: &Fmu, t: f64, x: &[f64]) -> Vec<f64> {
    assert_eq!(fmu.set_time(t), OK);
    assert_eq!(fmu.set_states(x), OK, "{:?}", take_log());
    let (st, dx) = fmu.derivatives(N);
    assert_eq!(st, OK, "{:?}", take_log());
    dx
}

/// One classical Runge-Kutta step through fmi2SetTime / fmi2SetContinuousStates /
/// fmi2GetDerivatives.
fn rk4(fmu: &Fmu, t: f64, x: &[f64], h: f64) -> Vec<f64> {
    let add = |a: &[f64], b: &[f64], s: f64| -> Vec<f64> {
        a.iter().zip(b).map(|(a, b)| a + s * b).collect()
    };
    let k1 = rhs(fmu, t, x);
    let k2 = rhs(fmu, t + h / 2.0, &add(x, &k1, h / 2.0));
    let k3 = rhs(fmu, t + h / 2.0, &add(x, &k2, h / 2.0));
    let k4 = rhs(fmu, t + h, &add(x, &k3, h));
    (0..N)
        .map(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
        .collect()
}

#[test]
fn the_states_and_their_derivatives_are_the_ideal_capacitors() {
    let fmu = ideal_me();
    let q0 = C * 2.7;
    assert_eq!(fmu.states(N), (OK, vec![q0, 0.0, 0.0, 0.0, 0.0, 0.0]));
    assert_eq!(
        fmu.nominals(N),
        (OK, vec![2e-4, 1e-9, 1e-4, 1e-4, 1e-4, 1.0])
    );
    // constant power P from q/C: q' = -P C / q; the load and the payload-on time run
    let (st, dx) = fmu.derivatives(N);
    assert_eq!(st, OK);
    let want = [-P_PAYLOAD * C / q0, 0.0, 0.0, P_PAYLOAD, 0.0, 1.0];
    for (a, b) in dx.iter().zip(want) {
        assert!((a - b).abs() <= 1e-15 * b.abs(), "{dx:?} vs {want:?}");
    }
    // the derivative variables hold the same values
    assert_eq!(fmu.real(vr::DER_CHARGE), dx[0]);
    assert_eq!(fmu.real(vr::DER_ENERGY_DELIVERED), P_PAYLOAD);
    // brownout_margin = v - 1.8 at the start
    let (st, z) = fmu.event_indicators(NZ);
    assert_eq!(st, OK);
    assert!((z[0] - 0.9).abs() < 1e-15, "{z:?}");
    assert_eq!(&z[2..], &[-1.0, -1.0, 1.0]); // no harvest, no restart, not floating
}

#[test]
fn the_brown_out_is_a_state_event_at_the_analytic_time() {
    // q(t)^2 = q0^2 - 2 P C t: the terminal voltage reaches 1.8 V at C (2.7^2 - 1.8^2) / (2 P)
    let t_bo = 0.5 * C * (2.7f64.powi(2) - 1.8f64.powi(2)) / P_PAYLOAD;
    let fmu = ideal_me();
    let (h, mut t) = (1e-5, 0.0);
    let mut x = fmu.states(N).1;
    let z = |x: &[f64]| {
        assert_eq!(fmu.set_states(x), OK);
        fmu.event_indicators(NZ).1[0]
    };
    let mut z0 = z(&x);
    let (t_event, x_event) = loop {
        let x1 = rk4(&fmu, t, &x, h);
        let z1 = z(&x1);
        assert_eq!(fmu.completed_integrator_step(), (OK, false, false));
        if z1 <= 0.0 {
            // the master's root: linear in the indicator over the step, states at the step end
            break (t + h * z0 / (z0 - z1), x1);
        }
        (t, x, z0) = (t + h, x1, z1);
        assert!(t < 0.05, "no brown-out");
    };
    let err = (t_event - t_bo).abs() / t_bo;
    assert!(err < 1e-6, "t_event {t_event} vs {t_bo}: {err:e}");
    assert_eq!(fmu.set_time(t_event), OK);
    assert_eq!(fmu.set_states(&x_event), OK);
    assert!(!fmu.boolean(vr::BROWNOUT));
    assert_eq!(fmu.enter_event_mode(), OK);
    let (st, e) = fmu.new_discrete_states();
    assert_eq!(
        (st, e.newDiscreteStatesNeeded, e.terminateSimulation),
        (OK, 0, 0)
    );
    assert_logged(&["ChipSatPower: brown-out at t = "]);
    assert!(fmu.boolean(vr::BROWNOUT));
    assert_eq!(fmu.integer(vr::BROWNOUT_COUNT), 1);
    assert_eq!(fmu.real(vr::BROWNOUT_TIME), t_event);
    assert_eq!(fmu.real(vr::LOAD_POWER), 0.0);
    // the bits: data rate x duty x the payload-on time, which the state carries
    assert!((fmu.real(vr::BITS_TRANSMITTED) - 84e3 * 0.1 * x_event[5]).abs() < 1e-9);
    // dead chip: the charge holds, the indicator stays on its quiet side
    assert_eq!(fmu.enter_continuous_time_mode(), OK);
    let (_, dx) = fmu.derivatives(N);
    assert_eq!(dx, vec![0.0; N]);
    assert_eq!(fmu.event_indicators(NZ).1[0], 1.0);
}

#[test]
fn bad_state_vectors_are_refused_with_a_message() {
    let fmu = ideal_me();
    let good = fmu.states(N).1;
    let mut nan = good.clone();
    nan[0] = f64::NAN;
    let mut negative = good.clone();
    negative[1] = -1e-9;
    let mut empty = good.clone();
    empty[0] = -1e-6;
    for (x, msg) in [
        (
            nan,
            "fmi2SetContinuousStates: x[0] (variable 'charge' (vr=56)) must be finite, got NaN",
        ),
        (
            negative,
            "fmi2SetContinuousStates: power model: the state is outside the model's domain: state esr_loss_J = -0.000000001 must be finite and >= 0",
        ),
        (
            empty,
            "fmi2SetContinuousStates: power model: the state is outside the model's domain: state charge_C = -0.000001 C (voltage -0.012422360248447204 V) cannot supply the load of 0.006500000000000001 W",
        ),
        (
            good[..5].to_vec(),
            "fmi2SetContinuousStates: nx = 5, but ChipSatPower has 6",
        ),
    ] {
        assert_eq!(fmu.set_states(&x), ERROR, "{x:?}");
        assert_logged(&[msg]);
        assert_eq!(fmu.states(N), (OK, good.clone()));
    }
    assert_eq!(fmu.derivatives(N).0, OK);
}

#[test]
fn fmu_states_in_model_exchange_restore_the_modes_and_states() {
    let fmu = ideal_me();
    let x = fmu.states(N).1;
    let x1 = rk4(&fmu, 0.0, &x, 1e-3);
    assert_eq!(fmu.set_time(1e-3), OK);
    assert_eq!(fmu.set_states(&x1), OK);
    let s = fmu.get_state();
    let bytes = fmu.serialize(s);
    let d1 = fmu.derivatives(N).1;
    // brown out by hand (a state at 1 V), then restore
    let mut low = x1.clone();
    low[0] = C * 1.0;
    assert_eq!(fmu.set_states(&low), OK);
    assert_eq!(fmu.enter_event_mode(), OK);
    assert_eq!(fmu.new_discrete_states().0, OK);
    assert!(fmu.boolean(vr::BROWNOUT));
    assert_eq!(fmu.set_state(s), OK);
    assert!(!fmu.boolean(vr::BROWNOUT));
    assert_eq!(fmu.states(N), (OK, x1.clone()));
    assert_eq!(fmu.derivatives(N), (OK, d1.clone()));
    assert_eq!(fmu.real(vr::TIME), 1e-3);
    fmu.free_state(s);
    let other = Fmu::instantiate_me();
    let s2 = other.deserialize(&bytes).expect("deserialize");
    assert_eq!(other.set_state(s2), OK);
    assert_eq!(other.derivatives(N), (OK, d1));
    other.free_state(s2);
}
