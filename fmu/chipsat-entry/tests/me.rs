//! ChipSatEntry as a Model Exchange FMU, in-process: the initial derivatives and indicators
//! against their closed forms, the ground impact as an event that terminates, bad state
//! vectors and illegal calling sequences refused with a message, FMU states in Model Exchange.

mod common;
use aem_chipsat_entry::vr;
use common::*;

const N: usize = 4; // continuous states
const NZ: usize = 11; // event indicators
const R0: f64 = 6051.8e3; // Venus reference radius, m

fn me() -> Fmu {
    let fmu = Fmu::instantiate_me();
    fmu.init_me();
    fmu
}

#[test]
fn initial_derivatives_and_indicators_are_the_closed_forms() {
    let fmu = me();
    let (h0, v0, g0) = (fmu.real(vr::H0), fmu.real(vr::V0), fmu.real(vr::GAMMA0));
    assert_eq!(fmu.states(N), (OK, vec![h0, v0, g0, 0.0]));
    assert_eq!(fmu.nominals(N), (OK, vec![1.0, 1e-3, 1e-6, 1.0]));
    let (st, dx) = fmu.derivatives(N);
    assert_eq!(st, OK, "{:?}", take_log());
    // dh/dt = -v sin(gamma), dx/dt = v cos(gamma) R0 / (R0 + h): exact kinematics
    assert!((dx[0] + v0 * g0.sin()).abs() <= 1e-12 * v0, "{dx:?}");
    assert!(
        (dx[3] - v0 * g0.cos() * R0 / (R0 + h0)).abs() <= 1e-12 * v0,
        "{dx:?}"
    );
    assert_eq!(fmu.real(vr::DER_ALTITUDE), dx[0]);
    let (st, z) = fmu.event_indicators(NZ);
    assert_eq!(st, OK);
    assert_eq!(z[0], h0);
    assert_eq!(z[1], h0 - fmu.real(vr::BAND_HIGH));
    assert_eq!(z[2], h0 - fmu.real(vr::BAND_LOW));
    assert_eq!(z[8], h0 - 100e3);
    assert_eq!(z[9], v0 - 1.0);
}

#[test]
fn ground_impact_is_an_event_that_terminates() {
    let fmu = me();
    let mut x = fmu.states(N).1;
    // a completed step above the ground, then a state just below it
    x[0] = 10.0;
    assert_eq!(fmu.set_time(1000.0), OK);
    assert_eq!(fmu.set_states(&x), OK);
    assert_eq!(fmu.completed_integrator_step().0, OK);
    assert_eq!(fmu.enter_event_mode(), OK);
    assert_eq!(fmu.new_discrete_states().0, OK);
    assert!(!fmu.boolean(vr::IMPACT));
    assert_eq!(fmu.enter_continuous_time_mode(), OK);
    x[0] = -1e-9;
    assert_eq!(fmu.set_time(1001.0), OK);
    assert_eq!(fmu.set_states(&x), OK);
    assert_eq!(fmu.enter_event_mode(), OK);
    let (st, e) = fmu.new_discrete_states();
    assert_eq!((st, e.terminateSimulation), (OK, 1));
    assert!(fmu.boolean(vr::IMPACT));
    assert_eq!(fmu.real(vr::TIME_TO_GROUND), 1001.0);
    // at rest on the ground
    assert_eq!(fmu.derivatives(N), (OK, vec![0.0; N]));
}

#[test]
fn bad_state_vectors_are_refused_with_a_message() {
    let fmu = me();
    let good = fmu.states(N).1;
    let mut nan = good.clone();
    nan[1] = f64::NAN;
    let mut deep = good.clone();
    deep[0] = -20e3;
    for (x, msg) in [
        (nan, "fmi2SetContinuousStates: x[1] (variable 'velocity' (vr=101)) must be finite, got NaN"),
        (deep, "fmi2SetContinuousStates: parameter 'altitude' state must be >= -10000 m (the ground is at 0 m; a small overshoot before the impact is located is allowed), got -20000 m"),
        (good[..3].to_vec(), "fmi2SetContinuousStates: nx = 3, but ChipSatEntry has 4"),
    ] {
        assert_eq!(fmu.set_states(&x), ERROR, "{x:?}");
        assert_logged(&[msg]);
        assert_eq!(fmu.states(N), (OK, good.clone()));
    }
    assert_eq!(fmu.derivatives(N).0, OK);
}

#[test]
fn illegal_sequences_are_refused() {
    let fmu = me();
    // Continuous-Time Mode: no event iteration, no doStep
    assert_eq!(fmu.new_discrete_states().0, ERROR);
    assert_eq!(fmu.step(0.0, 1.0), ERROR);
    // Event Mode: no states set, no completed step
    assert_eq!(fmu.enter_event_mode(), OK);
    let x = fmu.states(N).1;
    assert_eq!(fmu.set_states(&x), ERROR);
    assert_eq!(fmu.completed_integrator_step().0, ERROR);
    take_log();
}

#[test]
fn fmu_states_in_model_exchange_restore_the_states() {
    let fmu = me();
    let mut x = fmu.states(N).1;
    x[0] -= 1000.0;
    assert_eq!(fmu.set_time(10.0), OK);
    assert_eq!(fmu.set_states(&x), OK);
    let s = fmu.get_state();
    let bytes = fmu.serialize(s);
    let d1 = fmu.derivatives(N).1;
    let mut y = x.clone();
    y[0] = 50e3;
    assert_eq!(fmu.set_states(&y), OK);
    assert_ne!(fmu.derivatives(N).1, d1);
    assert_eq!(fmu.set_state(s), OK);
    assert_eq!(fmu.states(N), (OK, x.clone()));
    assert_eq!(fmu.derivatives(N), (OK, d1.clone()));
    fmu.free_state(s);
    let other = Fmu::instantiate_me();
    let s2 = other.deserialize(&bytes).expect("deserialize");
    assert_eq!(other.set_state(s2), OK);
    assert_eq!(other.states(N), (OK, x));
    assert_eq!(other.derivatives(N), (OK, d1));
    other.free_state(s2);
}
