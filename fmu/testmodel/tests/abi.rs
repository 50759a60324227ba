//! The generated extern "C" functions of the test FMU, called in-process.
//!
//! The calls are the FFI's own, some with NULL or invalid arguments on purpose: each
//! `unsafe` block's SAFETY comment says why the call keeps to the contract of
//! `aem_fmu::abi` (its `# Safety`) all the same.

mod common;
use aem_testmodel::fmi2_exports as f;
use aem_testmodel::vr;
use common::*;
use fmi_sys::fmi2 as sys;
use std::ffi::CStr;
use std::ptr;

#[test]
fn version_and_platform() {
    // SAFETY: no arguments; both return static NUL-terminated strings.
    unsafe {
        assert_eq!(CStr::from_ptr(f::fmi2GetVersion()).to_str().unwrap(), "2.0");
        assert_eq!(
            CStr::from_ptr(f::fmi2GetTypesPlatform()).to_str().unwrap(),
            "default"
        );
    }
}

#[test]
fn instantiate_logs_the_build_id() {
    let _fmu = Fmu::instantiate();
    let stamp = format!("aem-fmu build {}", aem_fmu::BUILD_ID);
    assert_logged(&[
        "fmi2Instantiate: instance 'inst' of AemDahlquist created",
        &stamp,
    ]);
}

#[test]
fn lifecycle_matches_analytic_solution() {
    let fmu = Fmu::instantiate();
    assert_eq!(fmu.setup(0.0, 3.0), OK);
    assert_eq!(fmu.enter(), OK);
    assert_eq!(fmu.set_real(vr::K, 0.5), OK);
    assert_eq!(fmu.set_real(vr::X0, 2.0), OK);
    assert_eq!(fmu.exit(), OK);
    assert_eq!(fmu.real(vr::X), 2.0);
    assert_eq!(fmu.string(vr::LABEL), "dahlquist");
    assert!(!fmu.boolean(vr::FROZEN));
    let h = 0.1;
    let mut t = 0.0;
    for n in 1..=30 {
        assert_eq!(fmu.step(t, h), OK);
        t = n as f64 * h;
        let want = 2.0 * (-0.5 * t).exp();
        let got = fmu.real(vr::X);
        assert!((got - want).abs() <= 1e-13 * want, "t={t}: {got} vs {want}");
        assert_eq!(fmu.integer(vr::STEPS), n);
        assert!((fmu.real(vr::TIME) - t).abs() < 1e-12);
    }
    assert_eq!(fmu.terminated(), (OK, false));
    let (st, lst) = fmu.last_successful_time();
    assert_eq!(st, OK);
    assert!((lst - 3.0).abs() < 1e-12);
    let mut s = 0;
    assert_eq!(
        // SAFETY: `fmu.c` is a live instance, used by this thread only; the pointers point to
        // valid values of the count given.
        unsafe { f::fmi2GetStatus(fmu.c, sys::fmi2StatusKind_fmi2DoStepStatus, &mut s) },
        OK
    );
    assert_eq!(s, OK);
    // SAFETY: `fmu.c` is a live instance, used by this thread only.
    assert_eq!(unsafe { f::fmi2Terminate(fmu.c) }, OK);
    // after terminate: get still works, step does not
    assert!(fmu.real(vr::X) > 0.0);
    assert_eq!(fmu.step(t, h), ERROR);
    assert_logged(&["fmi2DoStep: illegal call sequence"]);
    // reset brings the start values back
    // SAFETY: `fmu.c` is a live instance, used by this thread only.
    assert_eq!(unsafe { f::fmi2Reset(fmu.c) }, OK);
    fmu.init();
    assert_eq!(fmu.real(vr::X), 1.0);
    assert_eq!(fmu.real(vr::K), 1.0);
}

#[test]
fn input_and_tunable_parameter_during_simulation() {
    let fmu = Fmu::instantiate();
    fmu.init();
    // k tunable, u input: settable after init
    assert_eq!(fmu.set_real(vr::K, 0.0), OK);
    assert_eq!(fmu.set_real(vr::U, 2.0), OK);
    assert_eq!(fmu.step(0.0, 0.5), OK);
    assert!((fmu.real(vr::X) - 2.0).abs() < 1e-15); // 1 + 2 * 0.5
    assert_eq!(fmu.real(vr::TIME), 0.5);
}

#[test]
fn instantiate_rejections_are_logged() {
    let bad = c"{00000000-0000-0000-0000-000000000000}";
    assert!(Fmu::try_instantiate(bad, sys::fmi2Type_fmi2CoSimulation).is_none());
    assert_logged(&[
        "fmi2Instantiate",
        "wrong GUID",
        "{00000000-0000-0000-0000-000000000000}",
    ]);
    // the test model is a Model Exchange FMU too (tests/me.rs); an unknown type is refused
    assert!(Fmu::try_instantiate(&guid(), 7).is_none());
    assert_logged(&["fmi2Instantiate", "fmuType 7"]);
    let cb = callbacks();
    // SAFETY: the strings are NUL-terminated literals, a live CString or NULL, the callbacks (or
    // NULL) outlive the call; a NULL result is asserted.
    let c = unsafe {
        f::fmi2Instantiate(
            c"x".as_ptr(),
            sys::fmi2Type_fmi2CoSimulation,
            ptr::null(),
            ptr::null(),
            &cb,
            0,
            0,
        )
    };
    assert!(c.is_null());
    assert_logged(&["fmuGUID must not be NULL"]);
    // no callbacks at all / no logger
    let g = guid();
    // SAFETY: the strings are NUL-terminated literals, a live CString or NULL, the callbacks (or
    // NULL) outlive the call; a NULL result is asserted.
    let c = unsafe {
        f::fmi2Instantiate(
            c"x".as_ptr(),
            sys::fmi2Type_fmi2CoSimulation,
            g.as_ptr(),
            ptr::null(),
            ptr::null(),
            0,
            0,
        )
    };
    assert!(c.is_null());
    let mut nolog = callbacks();
    nolog.logger = None;
    // SAFETY: the strings are NUL-terminated literals, a live CString or NULL, the callbacks (or
    // NULL) outlive the call; a NULL result is asserted.
    let c = unsafe {
        f::fmi2Instantiate(
            c"x".as_ptr(),
            sys::fmi2Type_fmi2CoSimulation,
            g.as_ptr(),
            ptr::null(),
            &nolog,
            0,
            0,
        )
    };
    assert!(c.is_null());
    // SAFETY: the strings are NUL-terminated literals, a live CString or NULL, the callbacks (or
    // NULL) outlive the call; a NULL result is asserted.
    let c = unsafe {
        f::fmi2Instantiate(
            ptr::null(),
            sys::fmi2Type_fmi2CoSimulation,
            g.as_ptr(),
            ptr::null(),
            &cb,
            0,
            0,
        )
    };
    assert!(c.is_null());
    assert_logged(&["instanceName must not be NULL"]);
}

#[test]
fn illegal_call_sequences() {
    let fmu = Fmu::instantiate();
    assert_eq!(fmu.step(0.0, 0.1), ERROR);
    assert_logged(&["fmi2DoStep: illegal call sequence"]);
    assert_eq!(fmu.exit(), ERROR);
    assert_logged(&["fmi2ExitInitializationMode: illegal call sequence"]);
    let mut x = 0.0;
    // SAFETY: `fmu.c` is a live instance, used by this thread only; the pointers point to valid
    // values of the count given.
    assert_eq!(unsafe { f::fmi2GetReal(fmu.c, &vr::X, 1, &mut x) }, ERROR);
    assert_logged(&["fmi2GetReal: illegal call sequence"]);
    // SAFETY: `fmu.c` is a live instance, used by this thread only.
    assert_eq!(unsafe { f::fmi2Terminate(fmu.c) }, ERROR);
    assert_logged(&["fmi2Terminate: illegal call sequence"]);
    fmu.init();
    assert_eq!(fmu.setup(0.0, 1.0), ERROR);
    assert_logged(&["fmi2SetupExperiment: illegal call sequence"]);
    // SAFETY: `fmu.c` is a live instance, used by this thread only.
    assert_eq!(unsafe { f::fmi2CancelStep(fmu.c) }, ERROR);
    assert_logged(&["fmi2CancelStep: illegal call sequence"]);
}

#[test]
fn set_rules_and_value_checks() {
    let fmu = Fmu::instantiate();
    // before init: NaN and out-of-range rejected, naming the variable
    assert_eq!(fmu.set_real(vr::K, f64::NAN), ERROR);
    assert_logged(&["fmi2SetReal", "'k'", "finite"]);
    assert_eq!(fmu.set_real(vr::K, -1.0), ERROR);
    assert_logged(&["fmi2SetReal", "'k'", "outside"]);
    assert_eq!(fmu.set_real(vr::X0, f64::INFINITY), ERROR);
    assert_logged(&["'x0'", "finite"]);
    assert_eq!(fmu.set_integer(vr::FAULT, 7), ERROR);
    assert_logged(&["fmi2SetInteger", "'fault'", "outside"]);
    // outputs and the independent variable are never settable
    assert_eq!(fmu.set_real(vr::X, 1.0), ERROR);
    assert_logged(&["fmi2SetReal", "'x'", "cannot be set"]);
    assert_eq!(fmu.set_real(vr::TIME, 1.0), ERROR);
    assert_logged(&["'time'", "cannot be set"]);
    // unknown vr and wrong type
    assert_eq!(fmu.set_real(99, 1.0), ERROR);
    assert_logged(&["fmi2SetReal: unknown value reference 99"]);
    assert_eq!(fmu.set_integer(vr::K, 1), ERROR);
    assert_logged(&["fmi2SetInteger", "'k'", "Real"]);
    // a rejected multi-value call changes nothing
    let vrs = [vr::K, vr::X0];
    let vals = [3.0, f64::NAN];
    assert_eq!(
        // SAFETY: `fmu.c` is a live instance, used by this thread only; the pointers point to
        // valid values of the count given.
        unsafe { f::fmi2SetReal(fmu.c, vrs.as_ptr(), 2, vals.as_ptr()) },
        ERROR
    );
    take_log();
    assert_eq!(fmu.set_real(vr::X0, 4.0), OK);
    // SAFETY: `fmu.c` is a live instance, used by this thread only; the pointers point to valid
    // values of the count given.
    let s = unsafe { f::fmi2SetString(fmu.c, &vr::LABEL, 1, &c"hello".as_ptr()) };
    assert_eq!(s, OK);
    let t: i32 = 1;
    // SAFETY: `fmu.c` is a live instance, used by this thread only; the pointers point to valid
    // values of the count given.
    assert_eq!(unsafe { f::fmi2SetBoolean(fmu.c, &vr::FROZEN, 1, &t) }, OK);
    fmu.init();
    assert_eq!(fmu.real(vr::K), 1.0);
    assert_eq!(fmu.real(vr::X), 4.0);
    assert_eq!(fmu.string(vr::LABEL), "hello");
    assert!(fmu.boolean(vr::FROZEN));
    assert_eq!(fmu.step(0.0, 1.0), OK);
    assert_eq!(fmu.real(vr::X), 4.0, "frozen");
    // after init: fixed parameters are rejected, tunable ones accepted
    assert_eq!(fmu.set_real(vr::X0, 1.0), ERROR);
    assert_logged(&["fmi2SetReal", "'x0'", "fixed", "after initialization"]);
    assert_eq!(
        // SAFETY: `fmu.c` is a live instance, used by this thread only; the pointers point to
        // valid values of the count given.
        unsafe { f::fmi2SetString(fmu.c, &vr::LABEL, 1, &c"x".as_ptr()) },
        ERROR
    );
    assert_logged(&["fmi2SetString", "'label'"]);
    assert_eq!(fmu.set_real(vr::K, 2.0), OK);
    assert_eq!(fmu.set_real(vr::U, f64::NAN), ERROR);
    assert_logged(&["'u'", "finite"]);
    let mut x = 0.0;
    // SAFETY: `fmu.c` is a live instance, used by this thread only; the pointers point to valid
    // values of the count given.
    assert_eq!(unsafe { f::fmi2GetReal(fmu.c, &77, 1, &mut x) }, ERROR);
    assert_logged(&["fmi2GetReal: unknown value reference 77"]);
    let mut i = 0;
    assert_eq!(
        // SAFETY: `fmu.c` is a live instance, used by this thread only; the pointers point to
        // valid values of the count given.
        unsafe { f::fmi2GetInteger(fmu.c, &vr::X, 1, &mut i) },
        ERROR
    );
    assert_logged(&["fmi2GetInteger", "'x'", "Real"]);
}

#[test]
fn null_pointers() {
    let fmu = Fmu::instantiate();
    fmu.init();
    let mut x = 0.0;
    assert_eq!(
        // SAFETY: `fmu.c` is a live instance, used by this thread only; the NULL arguments are
        // rejected unread (what is tested), the other pointers point to valid values of the count
        // given.
        unsafe { f::fmi2GetReal(fmu.c, ptr::null(), 1, &mut x) },
        ERROR
    );
    assert_logged(&["fmi2GetReal: argument vr must not be NULL"]);
    assert_eq!(
        // SAFETY: `fmu.c` is a live instance, used by this thread only; the NULL arguments are
        // rejected unread (what is tested), the other pointers point to valid values of the count
        // given.
        unsafe { f::fmi2GetReal(fmu.c, &vr::X, 1, ptr::null_mut()) },
        ERROR
    );
    assert_logged(&["fmi2GetReal: argument value must not be NULL"]);
    assert_eq!(
        // SAFETY: `fmu.c` is a live instance, used by this thread only; the NULL arguments are
        // rejected unread (what is tested), the other pointers point to valid values of the count
        // given.
        unsafe { f::fmi2SetReal(fmu.c, &vr::U, 1, ptr::null()) },
        ERROR
    );
    assert_logged(&["fmi2SetReal: argument value must not be NULL"]);
    let p: sys::fmi2String = ptr::null();
    // SAFETY: `fmu.c` is a live instance, used by this thread only; `vr` and `value` point to one
    // value each, and the NULL string in `value` is rejected unread (what is tested).
    assert_eq!(unsafe { f::fmi2SetString(fmu.c, &vr::LABEL, 1, &p) }, ERROR);
    assert_logged(&["fmi2SetString: argument value[0] must not be NULL"]);
    // SAFETY: `fmu.c` is a live instance, used by this thread only; the NULL arguments are
    // rejected unread (what is tested).
    assert_eq!(unsafe { f::fmi2GetFMUstate(fmu.c, ptr::null_mut()) }, ERROR);
    assert_logged(&["fmi2GetFMUstate: argument FMUstate must not be NULL"]);
    // SAFETY: `fmu.c` is a live instance, used by this thread only; the NULL arguments are
    // rejected unread (what is tested).
    assert_eq!(unsafe { f::fmi2SetFMUstate(fmu.c, ptr::null_mut()) }, ERROR);
    assert_logged(&["fmi2SetFMUstate: argument FMUstate must not be NULL"]);
    assert_eq!(
        // SAFETY: `fmu.c` is a live instance, used by this thread only; the NULL arguments are
        // rejected unread (what is tested).
        unsafe {
            f::fmi2GetBooleanStatus(fmu.c, sys::fmi2StatusKind_fmi2Terminated, ptr::null_mut())
        },
        ERROR
    );
    assert_logged(&["fmi2GetBooleanStatus: argument value must not be NULL"]);
    // nvr == 0 with NULL arrays is fine
    assert_eq!(
        // SAFETY: `fmu.c` is a live instance, used by this thread only; with a count of 0 the NULL
        // arrays are never read.
        unsafe { f::fmi2GetReal(fmu.c, ptr::null(), 0, ptr::null_mut()) },
        OK
    );
    // NULL component
    assert_eq!(
        // SAFETY: the component is NULL, rejected (what is tested).
        unsafe { f::fmi2DoStep(ptr::null_mut(), 0.0, 0.1, 0) },
        ERROR
    );
    assert_eq!(
        // SAFETY: the component is NULL, rejected (what is tested); the pointers point to valid
        // values of the count given.
        unsafe { f::fmi2GetReal(ptr::null_mut(), &vr::X, 1, &mut x) },
        ERROR
    );
    // SAFETY: the component is NULL, rejected (what is tested).
    unsafe { f::fmi2FreeInstance(ptr::null_mut()) };
}

#[test]
fn do_step_argument_checks() {
    let fmu = Fmu::instantiate();
    fmu.init();
    assert_eq!(fmu.step(0.5, 0.1), ERROR);
    assert_logged(&["fmi2DoStep: currentCommunicationPoint 0.5 does not match the FMU time 0"]);
    assert_eq!(fmu.step(0.0, 0.0), ERROR);
    assert_logged(&["fmi2DoStep: communicationStepSize must be finite and > 0"]);
    assert_eq!(fmu.step(0.0, -0.1), ERROR);
    assert_logged(&["communicationStepSize"]);
    assert_eq!(fmu.step(0.0, f64::NAN), ERROR);
    assert_logged(&["communicationStepSize"]);
    assert_eq!(fmu.step(f64::NAN, 0.1), ERROR);
    assert_logged(&["currentCommunicationPoint"]);
    // the instance is still usable; a tiny rounding difference is accepted
    assert_eq!(fmu.step(0.0, 0.1), OK);
    assert_eq!(fmu.step(0.1 + 1e-17, 0.1), OK);
    assert_eq!(fmu.integer(vr::STEPS), 2);
}

#[test]
fn debug_logging_categories() {
    let cb = callbacks();
    let g = guid();
    // SAFETY: the strings are NUL-terminated literals, a live CString or NULL, the callbacks (or
    // NULL) outlive the call; a NULL result is asserted.
    let c = unsafe {
        f::fmi2Instantiate(
            c"quiet".as_ptr(),
            sys::fmi2Type_fmi2CoSimulation,
            g.as_ptr(),
            ptr::null(),
            &cb,
            0,
            0,
        )
    };
    assert!(!c.is_null());
    take_log();
    // SAFETY: `c` is a live instance, used by this thread only.
    unsafe {
        assert_eq!(f::fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(f::fmi2EnterInitializationMode(c), OK);
        assert_eq!(f::fmi2ExitInitializationMode(c), OK);
    }
    assert!(take_log().is_empty(), "logging off: no event messages");
    let cats = [c"logEvents".as_ptr()];
    assert_eq!(
        // SAFETY: `c` is a live instance, used by this thread only; the pointers point to valid
        // values of the count given.
        unsafe { f::fmi2SetDebugLogging(c, 1, 1, cats.as_ptr()) },
        OK
    );
    // SAFETY: `c` is a live instance, used by this thread only.
    unsafe {
        assert_eq!(f::fmi2Reset(c), OK);
        assert_eq!(f::fmi2EnterInitializationMode(c), OK);
        assert_eq!(f::fmi2ExitInitializationMode(c), OK);
    }
    assert_logged(&["initialized at t=0"]);
    let bad = [c"logNonsense".as_ptr()];
    assert_eq!(
        // SAFETY: `c` is a live instance, used by this thread only; the pointers point to valid
        // values of the count given.
        unsafe { f::fmi2SetDebugLogging(c, 1, 1, bad.as_ptr()) },
        ERROR
    );
    assert_logged(&["fmi2SetDebugLogging", "logNonsense"]);
    // SAFETY: `c` is a live instance, used by this thread only.
    unsafe { f::fmi2FreeInstance(c) };
}

#[test]
fn unsupported_functions_are_errors() {
    let fmu = Fmu::instantiate();
    fmu.init();
    let (mut du, dk) = (0.0, 1.0);
    // SAFETY: `fmu.c` is a live instance, used by this thread only; the pointers point to valid
    // values of the count given.
    let st = unsafe { f::fmi2GetDirectionalDerivative(fmu.c, &vr::X, 1, &vr::U, 1, &dk, &mut du) };
    assert_eq!(st, ERROR);
    assert_logged(&["fmi2GetDirectionalDerivative: not supported"]);
    let order = 1;
    assert_eq!(
        // SAFETY: `fmu.c` is a live instance, used by this thread only; the pointers point to
        // valid values of the count given.
        unsafe { f::fmi2SetRealInputDerivatives(fmu.c, &vr::U, 1, &order, &dk) },
        ERROR
    );
    assert_logged(&["fmi2SetRealInputDerivatives: not supported"]);
    assert_eq!(
        // SAFETY: `fmu.c` is a live instance, used by this thread only; the pointers point to
        // valid values of the count given.
        unsafe { f::fmi2GetRealOutputDerivatives(fmu.c, &vr::X, 1, &order, &mut du) },
        ERROR
    );
    assert_logged(&["fmi2GetRealOutputDerivatives: not supported"]);
    let mut i = 0;
    assert_eq!(
        // SAFETY: `fmu.c` is a live instance, used by this thread only; the pointers point to
        // valid values of the count given.
        unsafe { f::fmi2GetIntegerStatus(fmu.c, sys::fmi2StatusKind_fmi2DoStepStatus, &mut i) },
        DISCARD
    );
    let mut p: sys::fmi2String = ptr::null();
    assert_eq!(
        // SAFETY: `fmu.c` is a live instance, used by this thread only; the pointers point to
        // valid values of the count given.
        unsafe { f::fmi2GetStringStatus(fmu.c, sys::fmi2StatusKind_fmi2PendingStatus, &mut p) },
        DISCARD
    );
    let mut b = 0;
    // SAFETY: `fmu.c` is a live instance, used by this thread only; the pointers point to valid
    // values of the count given.
    assert_eq!(unsafe { f::fmi2GetBooleanStatus(fmu.c, 42, &mut b) }, ERROR);
    assert_logged(&["unknown fmi2StatusKind 42"]);
}

#[test]
fn model_terminates_simulation() {
    let fmu = Fmu::instantiate();
    assert_eq!(fmu.set_real(vr::X_MIN, 0.5), OK);
    fmu.init();
    let h = 0.1;
    let mut t = 0.0;
    let mut n = 0;
    loop {
        let st = fmu.step(t, h);
        n += 1;
        if st == DISCARD {
            break;
        }
        assert_eq!(st, OK);
        t = n as f64 * h;
        assert!(n < 100);
    }
    // exp(-t) < 0.5 first at t = 0.7
    assert_eq!(n, 7);
    assert_logged(&["fmi2DoStep: the model terminated the simulation"]);
    assert_eq!(fmu.terminated(), (OK, true));
    let (st, lst) = fmu.last_successful_time();
    assert_eq!(st, OK);
    assert!((lst - 0.7).abs() < 1e-12, "{lst}");
    assert!((fmu.real(vr::X) - (-0.7f64).exp()).abs() < 1e-12);
    assert_eq!(fmu.step(lst, h), ERROR);
    assert_logged(&[
        "fmi2DoStep: the model terminated the simulation at t=",
        "no further steps",
    ]);
    // SAFETY: `fmu.c` is a live instance, used by this thread only.
    assert_eq!(unsafe { f::fmi2Terminate(fmu.c) }, OK);
}

#[test]
fn model_errors_and_discard() {
    let fmu = Fmu::instantiate();
    fmu.init();
    assert_eq!(fmu.step(0.0, 0.1), OK);
    let s = fmu.get_state();
    assert_eq!(fmu.set_integer(vr::FAULT, 3), OK);
    assert_eq!(fmu.step(0.1, 0.1), DISCARD);
    assert_logged(&["fmi2DoStep: fault injection: discard at t=0.1"]);
    assert_eq!(fmu.terminated(), (OK, false));
    // StepFailed: restoring a state recovers the instance
    assert_eq!(fmu.set_state(s), OK);
    assert_eq!(fmu.integer(vr::FAULT), 0);
    assert_eq!(fmu.step(0.1, 0.1), OK);
    assert_eq!(fmu.set_integer(vr::FAULT, 2), OK);
    assert_eq!(fmu.step(0.2, 0.1), ERROR);
    assert_logged(&["fmi2DoStep: fault injection: error at t=0.2"]);
    // error state: only get/reset/free
    assert_eq!(fmu.step(0.2, 0.1), ERROR);
    assert_logged(&["illegal call sequence"]);
    assert!(fmu.real(vr::X) > 0.0);
    fmu.free_state(s);
    // SAFETY: `fmu.c` is a live instance, used by this thread only.
    assert_eq!(unsafe { f::fmi2Reset(fmu.c) }, OK);
    fmu.init();
    assert_eq!(fmu.step(0.0, 0.1), OK);
}

#[test]
fn panic_in_model_becomes_error() {
    let fmu = Fmu::instantiate();
    fmu.init();
    assert_eq!(fmu.set_integer(vr::FAULT, 1), OK);
    assert_eq!(fmu.step(0.0, 0.1), ERROR);
    assert_logged(&["fmi2DoStep: panic in the model: fault injection: panic at t=0"]);
    assert_eq!(fmu.step(0.0, 0.1), ERROR);
    take_log();
    // SAFETY: `fmu.c` is a live instance, used by this thread only.
    assert_eq!(unsafe { f::fmi2Reset(fmu.c) }, OK);
    fmu.init();
    assert_eq!(fmu.step(0.0, 0.1), OK);
}

fn run(fmu: &Fmu, t0: f64, n: usize) -> Vec<u64> {
    let mut out = Vec::new();
    for i in 0..n {
        let t = t0 + i as f64 * 0.1;
        assert_eq!(fmu.set_real(vr::U, (t * 3.0).sin()), OK);
        assert_eq!(fmu.step(t, 0.1), OK);
        out.push(fmu.real(vr::X).to_bits());
    }
    out
}

#[test]
fn fmu_state_get_set_and_serialize_continue_bit_identically() {
    let a = Fmu::instantiate();
    a.init();
    run(&a, 0.0, 10);
    let s = a.get_state();
    let first = run(&a, 1.0, 10);
    assert_eq!(a.set_state(s), OK);
    assert_eq!(run(&a, 1.0, 10), first, "set state in the same instance");
    // overwrite an existing state in place
    let mut s2 = s;
    // SAFETY: `a.c` is a live instance, used by this thread only; `s2` is a valid slot holding a
    // live FMU state of it.
    assert_eq!(unsafe { f::fmi2GetFMUstate(a.c, &mut s2) }, OK);
    assert_eq!(s2, s);
    assert_eq!(a.set_state(s), OK);
    assert!((a.real(vr::TIME) - 2.0).abs() < 1e-12);
    // serialize, deserialize into a fresh (not initialized) instance
    assert_eq!(a.set_state(s), OK);
    let s_ = a.get_state();
    let bytes = a.serialize(s_);
    let b = Fmu::instantiate();
    let sb = b.deserialize(&bytes).expect("deserialize");
    assert_eq!(b.serialize(sb), bytes, "round trip");
    assert_eq!(b.set_state(sb), OK);
    let from_a = run(&a, 2.0, 10);
    let from_b = run(&b, 2.0, 10);
    assert_eq!(from_a, from_b);
    b.free_state(sb);
    a.free_state(s_);
    a.free_state(s);
}

#[test]
fn corrupt_serialized_state_rejected() {
    let a = Fmu::instantiate();
    a.init();
    run(&a, 0.0, 3);
    let s = a.get_state();
    let bytes = a.serialize(s);
    a.free_state(s);
    let cases: Vec<(Vec<u8>, &str)> = vec![
        (vec![], "too short"),
        (bytes[..bytes.len() / 2].to_vec(), ""),
        (bytes[..bytes.len() - 1].to_vec(), ""),
        (
            {
                let mut b = bytes.clone();
                b[0] ^= 1;
                b
            },
            "bad magic",
        ),
        (
            {
                let mut b = bytes.clone();
                b[60] ^= 0x40;
                b
            },
            "checksum",
        ),
        (
            {
                let mut b = bytes.clone();
                b.push(0);
                b
            },
            "",
        ),
        (vec![0u8; 4096], "bad magic"),
    ];
    for (b, needle) in cases {
        assert_eq!(a.deserialize(&b), Err(ERROR), "{needle}");
        assert_logged(&["fmi2DeSerializeFMUstate: ", needle]);
    }
    // the instance is unaffected
    assert_eq!(a.step(0.3, 0.1), OK);
    // NULL data
    let mut st: sys::fmi2FMUstate = ptr::null_mut();
    assert_eq!(
        // SAFETY: `a.c` is a live instance, used by this thread only; the NULL arguments are
        // rejected unread (what is tested), the other pointers point to valid values of the count
        // given.
        unsafe { f::fmi2DeSerializeFMUstate(a.c, ptr::null(), 10, &mut st) },
        ERROR
    );
    assert_logged(&["serializedState must not be NULL"]);
    // buffer too small for serialize
    let s = a.get_state();
    let mut buf = [0 as sys::fmi2Byte; 4];
    assert_eq!(
        // SAFETY: `a.c` is a live instance, used by this thread only; `s` is its live FMU state
        // and `buf` is valid for the 4 bytes given.
        unsafe { f::fmi2SerializeFMUstate(a.c, s, buf.as_mut_ptr(), 4) },
        ERROR
    );
    assert_logged(&["fmi2SerializeFMUstate: buffer of 4 bytes is too small"]);
    a.free_state(s);
}
