//! The layer under a hostile master (issue #14): outputs stay finite after fmi2OK, FMU states
//! are exact and validated, the Error state follows FMI 2.0.4, the instance owns its states,
//! refused sets change nothing.

mod common;
use aem_fmu_testkit::interop::{check_refused_sets_change_nothing, Value};
use aem_testmodel::fmi2_exports as f;
use aem_testmodel::vr;
use common::*;
use sha2::{Digest, Sha256};
use std::ptr;

/// u = 1e308 with k = 1e-10: x = x e + u/k (1 - e) overflows to +inf in the next step.
fn overflowing(fmu: &Fmu) {
    assert_eq!(fmu.set_real(vr::K, 1e-10), OK);
    assert_eq!(fmu.set_real(vr::U, 1e308), OK);
}

fn run(fmu: &Fmu, t0: f64, n: usize) -> Vec<u64> {
    (0..n)
        .map(|i| {
            let t = t0 + i as f64 * 0.1;
            assert_eq!(fmu.set_real(vr::U, (t * 3.0).sin()), OK);
            assert_eq!(fmu.step(t, 0.1), OK, "{:?}", take_log());
            fmu.real(vr::X).to_bits()
        })
        .collect()
}

#[test]
fn a_step_that_leaves_an_output_inf_is_an_error_naming_it() {
    let fmu = Fmu::instantiate();
    fmu.init();
    overflowing(&fmu);
    take_log();
    assert_eq!(fmu.step(0.0, 0.1), ERROR);
    assert_logged(&["fmi2DoStep: the step [0, 0.1] left variable 'x' (vr=4) = inf is not finite"]);
    // Error: no further step
    assert_eq!(fmu.step(0.1, 0.1), ERROR);
    assert_logged(&["fmi2DoStep: illegal call sequence (state Error)"]);
}

#[test]
fn after_an_error_an_earlier_state_is_restored_and_continues_bit_identically() {
    let reference = Fmu::instantiate();
    reference.init();
    run(&reference, 0.0, 3);
    let expected = run(&reference, 0.3, 5);

    let fmu = Fmu::instantiate();
    fmu.init();
    run(&fmu, 0.0, 3);
    let s = fmu.get_state();
    overflowing(&fmu);
    assert_eq!(fmu.step(0.3, 0.1), ERROR);
    take_log();
    // FMI 2.0.4 §2.1.3: fmi2SetFMUstate of a state taken before the error
    assert_eq!(fmu.set_state(s), OK, "{:?}", take_log());
    assert_eq!(run(&fmu, 0.3, 5), expected);
    fmu.free_state(s);
}

#[test]
fn a_state_taken_in_error_round_trips_bit_exactly_and_is_not_restored() {
    let fmu = Fmu::instantiate();
    fmu.init();
    let good = fmu.get_state();
    overflowing(&fmu);
    assert_eq!(fmu.step(0.0, 0.1), ERROR);
    take_log();
    // fmi2GetFMUstate and serialization are allowed in Error (§4.2.4)
    let bad = fmu.get_state();
    let bytes = fmu.serialize(bad);
    let inf = f64::INFINITY.to_le_bytes();
    assert!(
        bytes.windows(8).filter(|w| *w == inf).count() >= 2,
        "x = inf in the store and in the model state"
    );
    let other = Fmu::instantiate();
    let back = other
        .deserialize(&bytes)
        .expect("a state holding inf deserializes");
    assert_eq!(other.serialize(back), bytes, "bit-exact round trip");
    // restoring it would leave an output inf: refused, the instance unchanged
    take_log();
    assert_eq!(other.set_state(back), ERROR);
    assert_logged(&[
        "fmi2SetFMUstate: the FMU state holds an output that is not finite: variable 'x' (vr=4) = inf",
    ]);
    assert_eq!(other.enter(), OK, "still Instantiated");
    assert_eq!(fmu.set_state(good), OK);
    assert_eq!(fmu.real(vr::X), 1.0);
    for s in [good, bad] {
        fmu.free_state(s);
    }
    other.free_state(back);
}

#[test]
fn a_state_restores_its_setup_experiment() {
    let a = Fmu::instantiate();
    assert_eq!(a.setup_experiment(Some(1e-3), 5.0, Some(6.0)), OK);
    assert_eq!(a.enter(), OK);
    let s = a.get_state();
    let bytes = a.serialize(s);
    a.free_state(s);

    let b = Fmu::instantiate();
    assert_eq!(b.setup_experiment(None, 0.0, Some(10.0)), OK);
    assert_eq!(b.enter(), OK);
    let sb = b.deserialize(&bytes).unwrap();
    assert_eq!(b.set_state(sb), OK);
    take_log();
    assert_eq!(b.exit(), OK);
    // the model initializes with the state's start time, not b's own
    assert_logged(&["'dahlquist' starts at t=5 with x0=1"]);
    assert_eq!(b.real(vr::TIME), 5.0);
    assert_eq!(b.step(5.0, 0.1), OK);
    b.free_state(sb);
}

/// `bytes` with the f64 `from` (found exactly once) replaced by `to`, and the SHA-256 trailer
/// recomputed: a forged state that passes the integrity check.
fn forged(bytes: &[u8], from: f64, to: f64) -> Vec<u8> {
    let mut b = bytes[..bytes.len() - 32].to_vec();
    let at: Vec<usize> = b
        .windows(8)
        .enumerate()
        .filter(|(_, w)| *w == from.to_le_bytes())
        .map(|(i, _)| i)
        .collect();
    assert_eq!(at.len(), 1, "{from} once in the state");
    b[at[0]..at[0] + 8].copy_from_slice(&to.to_le_bytes());
    let digest = Sha256::digest(&b);
    b.extend_from_slice(&digest);
    b
}

#[test]
fn a_forged_state_with_an_out_of_range_parameter_is_refused() {
    let a = Fmu::instantiate();
    assert_eq!(a.setup(0.0, 10.0), OK);
    assert_eq!(a.enter(), OK);
    assert_eq!(a.set_real(vr::K, 0.123456789), OK);
    assert_eq!(a.exit(), OK);
    let s = a.get_state();
    let bytes = a.serialize(s);
    a.free_state(s);
    // the untouched state is accepted, the forged one (k = 2e6 > max 1e6) refused
    let same = forged(&bytes, 0.123456789, 0.123456789);
    assert_eq!(same, bytes);
    for (k, why) in [
        (2e6, "variable 'k' (vr=1) = 2000000 is outside [0, 1000000]"),
        (f64::NAN, "variable 'k' (vr=1) must be finite, got NaN"),
    ] {
        take_log();
        assert_eq!(a.deserialize(&forged(&bytes, 0.123456789, k)), Err(ERROR));
        assert_logged(&[
            "fmi2DeSerializeFMUstate: the FMU state holds an invalid value: ",
            why,
        ]);
    }
    // the instance goes on
    assert_eq!(a.step(0.0, 0.1), OK);
}

#[test]
fn freeing_a_state_twice_or_of_another_instance_is_refused() {
    let a = Fmu::instantiate();
    let b = Fmu::instantiate();
    a.init();
    let s = a.get_state();
    let mut copy = s;
    // another instance's state: for none of its functions
    take_log();
    assert_eq!(b.set_state(s), ERROR);
    assert_logged(&[
        "fmi2SetFMUstate: FMUstate 0x",
        "is not a live FMU state of this instance",
    ]);
    // SAFETY: `b.c` is a live instance, used by this thread only; `copy` is a valid slot.
    assert_eq!(unsafe { f::fmi2FreeFMUstate(b.c, &mut copy) }, ERROR);
    assert_logged(&[
        "fmi2FreeFMUstate: FMUstate 0x",
        "freed already, or of another instance",
    ]);
    assert_eq!(copy, s, "a refused free leaves the slot");
    let mut size = 0usize;
    // SAFETY: as above; `size` is valid for a write.
    let st = unsafe { f::fmi2SerializedFMUstateSize(b.c, s, &mut size) };
    assert_eq!(st, ERROR);
    take_log();
    a.free_state(s);
    // twice: refused, no double free
    // SAFETY: `a.c` is a live instance, used by this thread only; `copy` is a valid slot.
    assert_eq!(unsafe { f::fmi2FreeFMUstate(a.c, &mut copy) }, ERROR);
    assert_logged(&[
        "fmi2FreeFMUstate: FMUstate 0x",
        "is not a live FMU state of this instance",
    ]);
    assert_eq!(a.set_state(s), ERROR);
    take_log();
    // a made-up handle
    let mut made_up = ptr::without_provenance_mut(0x1234);
    // SAFETY: as above; the handle is never dereferenced (what is tested).
    assert_eq!(unsafe { f::fmi2FreeFMUstate(a.c, &mut made_up) }, ERROR);
    // NULL: nothing to free
    let mut null: sys::fmi2FMUstate = ptr::null_mut();
    // SAFETY: as above.
    assert_eq!(unsafe { f::fmi2FreeFMUstate(a.c, &mut null) }, OK);
}

#[test]
fn states_the_master_never_freed_go_with_the_instance() {
    // The instance owns its states (valgrind in tests/valgrind.rs shows no leak): states left
    // live at fmi2FreeInstance are freed with it, and stay usable until then.
    for _ in 0..3 {
        let fmu = Fmu::instantiate();
        fmu.init();
        let states: Vec<_> = (0..10).map(|_| fmu.get_state()).collect();
        assert_eq!(fmu.set_state(states[9]), OK);
        drop(fmu);
    }
}

#[test]
fn a_refused_string_that_is_not_utf8_changes_nothing() {
    let fmu = Fmu::instantiate();
    assert_eq!(fmu.setup(0.0, 1.0), OK);
    assert_eq!(fmu.enter(), OK);
    assert_eq!(fmu.set_string_bytes(vr::LABEL, c"d\xfcsseldorf"), ERROR);
    assert_logged(&["fmi2SetString: argument value[0] is not valid UTF-8"]);
    assert_eq!(fmu.string(vr::LABEL), "dahlquist");
    assert_eq!(fmu.exit(), OK);
}

#[test]
fn refused_sets_change_nothing() {
    check_refused_sets_change_nothing(&EXPORTS, &[("k", Value::Real(0.5))], &[], 0.1);
}
