//! Model Exchange through the generated extern "C" functions of the test FMU, in-process: the
//! calling sequence of FMI 2.0.4 §3.2.3 (and what it refuses), the state vector checks, the
//! event that terminates, and FMU states in Model Exchange.

mod common;
use aem_testmodel::vr;
use common::*;

/// One classical Runge-Kutta step of the FMU's right-hand side through the ABI
/// (fmi2SetTime, fmi2SetContinuousStates, fmi2GetDerivatives), from (t, x) to t + h.
fn rk4(fmu: &Fmu, t: f64, x: f64, h: f64) -> f64 {
    let f = |t: f64, x: f64| {
        assert_eq!(fmu.set_time(t), OK);
        assert_eq!(fmu.set_states(&[x]), OK);
        let (st, dx) = fmu.derivatives(1);
        assert_eq!(st, OK);
        dx[0]
    };
    let k1 = f(t, x);
    let k2 = f(t + h / 2.0, x + h / 2.0 * k1);
    let k3 = f(t + h / 2.0, x + h / 2.0 * k2);
    let k4 = f(t + h, x + h * k3);
    x + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
}

#[test]
fn model_exchange_integrates_to_the_analytic_solution() {
    let fmu = Fmu::instantiate_me();
    assert_eq!(fmu.setup(0.0, 3.0), OK);
    assert_eq!(fmu.enter(), OK);
    assert_eq!(fmu.set_real(vr::K, 0.5), OK);
    assert_eq!(fmu.set_real(vr::X0, 2.0), OK);
    // the initial state and indicator in Initialization Mode (x is initial="calculated")
    assert_eq!(fmu.states(1), (OK, vec![2.0]));
    assert_eq!(fmu.event_indicators(1), (OK, vec![2.0 + 1e300]));
    assert_eq!(fmu.exit(), OK);
    // Event Mode: the first event iteration changes nothing
    let (st, e) = fmu.new_discrete_states();
    assert_eq!(st, OK);
    assert_eq!(
        (
            e.newDiscreteStatesNeeded,
            e.terminateSimulation,
            e.valuesOfContinuousStatesChanged,
            e.nextEventTimeDefined
        ),
        (0, 0, 0, 0)
    );
    assert_eq!(fmu.enter_continuous_time_mode(), OK);
    assert_eq!(fmu.nominals(1), (OK, vec![1.0]));
    // x' = -k x: -1 at x = 2, as a derivative and as the variable der_x
    assert_eq!(fmu.derivatives(1), (OK, vec![-1.0]));
    assert_eq!(fmu.real(vr::DXDT), -1.0);
    let (h, mut t, mut x) = (0.01, 0.0, 2.0);
    for n in 1..=300 {
        x = rk4(&fmu, t, x, h);
        t = n as f64 * h;
        assert_eq!(fmu.completed_integrator_step(), (OK, false, false));
    }
    // RK4's global error at h = 0.01 over 3 s: about (0.5 h)^4 / 120 * 3 * x = 2.3e-12 relative
    let want = 2.0 * (-0.5f64 * 3.0).exp();
    assert!((x - want).abs() < 1e-10 * want, "{x} vs {want}");
    // the outputs follow the state and the time the master set
    assert_eq!(fmu.set_time(3.0), OK);
    assert_eq!(fmu.set_states(&[x]), OK);
    assert_eq!(fmu.real(vr::X), x);
    assert_eq!(fmu.real(vr::TIME), 3.0);
    assert_eq!(fmu.real(vr::DXDT), -0.5 * x);
    assert_eq!(fmu.real(vr::X_MARGIN), x + 1e300);
    // an input in Continuous-Time Mode acts at the next evaluation: x' = -0.5 x + 2
    assert_eq!(fmu.set_real(vr::U, 2.0), OK);
    assert_eq!(fmu.derivatives(1), (OK, vec![-0.5 * x + 2.0]));
    assert_eq!(fmu.terminate(), OK);
}

#[test]
fn the_termination_is_a_state_event() {
    // x' = -x from 1 with x_min = 0.5: x_margin = x - 0.5 changes sign at t = ln 2
    let fmu = Fmu::instantiate_me();
    assert_eq!(fmu.setup(0.0, 3.0), OK);
    assert_eq!(fmu.enter(), OK);
    assert_eq!(fmu.set_real(vr::X_MIN, 0.5), OK);
    assert_eq!(fmu.exit(), OK);
    assert_eq!(fmu.new_discrete_states().1.terminateSimulation, 0);
    assert_eq!(fmu.enter_continuous_time_mode(), OK);
    let (h, mut t, mut x) = (1e-3, 0.0, 1.0);
    let z = |x: f64| {
        assert_eq!(fmu.set_states(&[x]), OK);
        fmu.event_indicators(1).1[0]
    };
    let mut z0 = z(x);
    assert_eq!(z0, 0.5);
    let t_event = loop {
        let x1 = rk4(&fmu, t, x, h);
        let z1 = z(x1);
        if z1 < 0.0 {
            // the crossing on the step's linear interpolant of the indicator
            break t + h * z0 / (z0 - z1);
        }
        (t, x, z0) = (t + h, x1, z1);
        assert!(t < 1.0, "no event");
    };
    assert!((t_event - 2f64.ln()).abs() < 1e-6, "{t_event}");
    // the master steps to the event, past the crossing, and enters Event Mode
    let x_event = (-t_event).exp() * (1.0 - 1e-12);
    assert_eq!(fmu.set_time(t_event), OK);
    assert_eq!(fmu.set_states(&[x_event]), OK);
    assert_eq!(fmu.enter_event_mode(), OK);
    let (st, e) = fmu.new_discrete_states();
    assert_eq!(st, OK);
    assert_eq!(e.terminateSimulation, 1);
    assert_logged(&["x = ", "dropped below x_min = 0.5"]);
    // a terminated model does not go on
    assert_eq!(fmu.enter_continuous_time_mode(), ERROR);
    assert_logged(&["fmi2EnterContinuousTimeMode: the model terminated the simulation"]);
    assert_eq!(fmu.terminate(), OK);
}

#[test]
fn illegal_sequences_are_refused() {
    // Model Exchange functions on a Co-Simulation instance
    let cs = Fmu::instantiate();
    cs.init();
    assert_eq!(cs.set_time(1.0), ERROR);
    assert_logged(&["fmi2SetTime: a Model Exchange function, but the instance was instantiated as fmi2CoSimulation"]);
    assert_eq!(cs.derivatives(1).0, ERROR);
    assert_eq!(cs.new_discrete_states().0, ERROR);
    drop(cs);

    let fmu = Fmu::instantiate_me();
    // before initialization
    assert_eq!(fmu.derivatives(1).0, ERROR);
    assert_logged(&["fmi2GetDerivatives: illegal call sequence (state Instantiated)"]);
    assert_eq!(fmu.enter_event_mode(), ERROR);
    assert_eq!(fmu.set_time(0.5), ERROR);
    // nominals are allowed in Instantiated (§3.2.3)
    assert_eq!(fmu.nominals(1), (OK, vec![1.0]));
    fmu.init();
    // Event Mode: no states, no integrator step, no doStep
    assert_eq!(fmu.set_states(&[1.0]), ERROR);
    assert_logged(&["fmi2SetContinuousStates: illegal call sequence (state EventMode)"]);
    assert_eq!(fmu.completed_integrator_step().0, ERROR);
    assert_eq!(fmu.step(0.0, 0.1), ERROR);
    assert_logged(&["fmi2DoStep: illegal call sequence (state EventMode)"]);
    // a tunable parameter may change in Event Mode
    assert_eq!(fmu.set_real(vr::K, 2.0), OK);
    assert_eq!(fmu.enter_continuous_time_mode(), OK);
    assert_eq!(fmu.derivatives(1), (OK, vec![-2.0]));
    // Continuous-Time Mode: no event iteration, no second entry, no tunable parameter
    assert_eq!(fmu.new_discrete_states().0, ERROR);
    assert_logged(&["fmi2NewDiscreteStates: illegal call sequence (state ContinuousTimeMode)"]);
    assert_eq!(fmu.enter_continuous_time_mode(), ERROR);
    assert_eq!(fmu.set_real(vr::K, 3.0), ERROR);
    assert_logged(&["in Continuous-Time Mode (only continuous inputs)"]);
    assert_eq!(fmu.set_real(vr::X0, 3.0), ERROR);
    let (st, _) = fmu.last_successful_time();
    assert_eq!(st, ERROR);
    // every refusal left the instance as it was
    assert_eq!(fmu.derivatives(1), (OK, vec![-2.0]));
    assert_eq!(fmu.set_time(f64::NAN), ERROR);
    assert_logged(&["fmi2SetTime: time must be finite, got NaN"]);
    assert_eq!(fmu.set_time(-1.0), ERROR);
    assert_logged(&["fmi2SetTime: time -1 is before the start time 0"]);
    assert_eq!(fmu.terminate(), OK);
    assert_eq!(fmu.derivatives(1).0, OK); // Terminated: still allowed
    assert_eq!(fmu.set_time(1.0), ERROR);
}

#[test]
fn bad_state_vectors_are_refused_with_a_message() {
    let fmu = Fmu::instantiate_me();
    fmu.init_me();
    assert_eq!(fmu.set_states(&[0.25]), OK);
    for (x, msg) in [
        (
            vec![f64::NAN],
            "fmi2SetContinuousStates: x[0] (variable 'x' (vr=4)) must be finite, got NaN",
        ),
        (
            vec![f64::INFINITY],
            "fmi2SetContinuousStates: x[0] (variable 'x' (vr=4)) must be finite, got inf",
        ),
        (
            vec![2e15],
            "fmi2SetContinuousStates: x[0] (variable 'x' (vr=4)) = 2000000000000000 1 is outside its range [-1000000000000000, 1000000000000000]",
        ),
        (
            vec![1.0, 2.0],
            "fmi2SetContinuousStates: nx = 2, but AemDahlquist has 1",
        ),
        (
            vec![],
            "fmi2SetContinuousStates: nx = 0, but AemDahlquist has 1",
        ),
    ] {
        assert_eq!(fmu.set_states(&x), ERROR, "{x:?}");
        assert_logged(&[msg]);
        // nothing changed, and the instance goes on
        assert_eq!(fmu.states(1), (OK, vec![0.25]));
        assert_eq!(fmu.derivatives(1), (OK, vec![-0.25]));
    }
    assert_eq!(fmu.derivatives(2).0, ERROR);
    assert_logged(&["fmi2GetDerivatives: nx = 2, but AemDahlquist has 1"]);
    assert_eq!(fmu.event_indicators(0).0, ERROR);
    assert_logged(&["fmi2GetEventIndicators: ni = 0, but AemDahlquist has 1"]);
}

#[test]
fn model_errors_and_panics_in_the_rhs_are_errors() {
    let fmu = Fmu::instantiate_me();
    fmu.init();
    assert_eq!(fmu.set_integer(vr::FAULT, 2), OK);
    assert_eq!(fmu.enter_continuous_time_mode(), OK);
    assert_eq!(fmu.derivatives(1).0, ERROR);
    assert_logged(&["fmi2GetDerivatives: fault injection: error at t=0"]);
    let fmu = Fmu::instantiate_me();
    fmu.init();
    assert_eq!(fmu.set_integer(vr::FAULT, 1), OK);
    assert_eq!(fmu.derivatives(1).0, ERROR);
    assert_logged(&["fmi2GetDerivatives: panic in the model: fault injection: panic at t=0"]);
}

#[test]
fn fmu_states_hold_the_mode_the_time_and_the_states() {
    let fmu = Fmu::instantiate_me();
    fmu.init_me();
    assert_eq!(fmu.set_time(0.3), OK);
    assert_eq!(fmu.set_states(&[0.75]), OK);
    let s = fmu.get_state();
    let bytes = fmu.serialize(s);
    // elsewhere, in Event Mode
    assert_eq!(fmu.set_time(0.9), OK);
    assert_eq!(fmu.set_states(&[0.1]), OK);
    assert_eq!(fmu.enter_event_mode(), OK);
    assert_eq!(fmu.set_real(vr::K, 4.0), OK);
    // back: Continuous-Time Mode at t = 0.3, x = 0.75, k = 1
    assert_eq!(fmu.set_state(s), OK);
    assert_eq!(fmu.states(1), (OK, vec![0.75]));
    assert_eq!(fmu.real(vr::TIME), 0.3);
    assert_eq!(fmu.derivatives(1), (OK, vec![-0.75]));
    assert_eq!(fmu.set_states(&[0.5]), OK); // Continuous-Time Mode again
    fmu.free_state(s);
    // the serialized state in a fresh Model Exchange instance
    let other = Fmu::instantiate_me();
    let s2 = other.deserialize(&bytes).expect("deserialize");
    assert_eq!(other.set_state(s2), OK);
    assert_eq!(other.states(1), (OK, vec![0.75]));
    assert_eq!(other.real(vr::TIME), 0.3);
    assert_eq!(other.derivatives(1), (OK, vec![-0.75]));
    other.free_state(s2);
    // not in a Co-Simulation instance
    let cs = Fmu::instantiate();
    assert!(cs.deserialize(&bytes).is_err());
    assert_logged(&[
        "fmi2DeSerializeFMUstate: the FMU state is of a Model Exchange instance (state ContinuousTimeMode), this instance is Co-Simulation",
    ]);
}
