//! Test support shared by the FMU crates (dev-dependency only).
//!
//! - [`Fmu`]: a thin wrapper that calls an FMU crate's generated `fmi2*` functions in-process,
//!   through the function table [`Exports`] that [`exports!`] builds from the crate.
//! - A recording logger: FMU messages arrive through fmi-sys' C variadic logger shim and the
//!   `log` crate, and are kept per thread ([`take_log`], [`assert_logged`]).
//! - [`fmpy_check`]: runs a crate's FMPy script on its packaged `.fmu`, which must have been
//!   built from the current sources ([`assert_fresh`]).
//! - [`python_with`] and [`skip`]: the one rule for tests that need Python (with FMPy) or
//!   packaged FMUs: skipped with a message, or failed under `AEM_REQUIRE_FMPY=1`.

use std::cell::RefCell;
use std::ffi::{CStr, CString};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::ptr;
use std::sync::Once;

pub mod interop;
pub mod structure;

pub use fmi_sys::fmi2 as sys;

pub const OK: u32 = sys::fmi2Status_fmi2OK;
pub const WARNING: u32 = sys::fmi2Status_fmi2Warning;
pub const DISCARD: u32 = sys::fmi2Status_fmi2Discard;
pub const ERROR: u32 = sys::fmi2Status_fmi2Error;
pub const FATAL: u32 = sys::fmi2Status_fmi2Fatal;

thread_local! {
    static LOG: RefCell<Vec<(log::Level, String)>> = const { RefCell::new(Vec::new()) };
}

struct Recorder;
impl log::Log for Recorder {
    fn enabled(&self, _: &log::Metadata) -> bool {
        true
    }
    fn log(&self, r: &log::Record) {
        LOG.with(|l| l.borrow_mut().push((r.level(), r.args().to_string())));
    }
    fn flush(&self) {}
}

static INIT: Once = Once::new();

/// Callbacks whose logger records every message on the calling thread.
pub fn callbacks() -> sys::fmi2CallbackFunctions {
    INIT.call_once(|| {
        log::set_logger(&Recorder).unwrap();
        log::set_max_level(log::LevelFilter::Trace);
    });
    sys::fmi2CallbackFunctions {
        logger: Some(sys::logger::callback_logger_handler),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: ptr::null_mut(),
    }
}

/// Take all messages logged on this thread so far.
pub fn take_log() -> Vec<(log::Level, String)> {
    LOG.with(|l| std::mem::take(&mut *l.borrow_mut()))
}

/// Assert some message logged since the last call contains every needle.
#[track_caller]
pub fn assert_logged(needles: &[&str]) {
    let log = take_log();
    assert!(
        log.iter()
            .any(|(_, m)| needles.iter().all(|n| m.contains(n))),
        "no log message contains {needles:?}; log: {log:#?}"
    );
}

/// The generated `fmi2*` functions of one FMU crate, and its model table.
pub struct Exports {
    pub info: &'static aem_fmu::ModelInfo,
    pub instantiate: sys::fmi2InstantiateTYPE,
    pub free_instance: sys::fmi2FreeInstanceTYPE,
    pub set_debug_logging: sys::fmi2SetDebugLoggingTYPE,
    pub setup_experiment: sys::fmi2SetupExperimentTYPE,
    pub enter_initialization_mode: sys::fmi2EnterInitializationModeTYPE,
    pub exit_initialization_mode: sys::fmi2ExitInitializationModeTYPE,
    pub terminate: sys::fmi2TerminateTYPE,
    pub reset: sys::fmi2ResetTYPE,
    pub do_step: sys::fmi2DoStepTYPE,
    pub get_real: sys::fmi2GetRealTYPE,
    pub get_integer: sys::fmi2GetIntegerTYPE,
    pub get_boolean: sys::fmi2GetBooleanTYPE,
    pub get_string: sys::fmi2GetStringTYPE,
    pub set_real: sys::fmi2SetRealTYPE,
    pub set_integer: sys::fmi2SetIntegerTYPE,
    pub set_boolean: sys::fmi2SetBooleanTYPE,
    pub set_string: sys::fmi2SetStringTYPE,
    pub get_fmu_state: sys::fmi2GetFMUstateTYPE,
    pub set_fmu_state: sys::fmi2SetFMUstateTYPE,
    pub free_fmu_state: sys::fmi2FreeFMUstateTYPE,
    pub serialized_size: sys::fmi2SerializedFMUstateSizeTYPE,
    pub serialize: sys::fmi2SerializeFMUstateTYPE,
    pub deserialize: sys::fmi2DeSerializeFMUstateTYPE,
    pub get_real_status: sys::fmi2GetRealStatusTYPE,
    pub get_boolean_status: sys::fmi2GetBooleanStatusTYPE,
    pub set_real_input_derivatives: sys::fmi2SetRealInputDerivativesTYPE,
    pub get_real_output_derivatives: sys::fmi2GetRealOutputDerivativesTYPE,
    pub set_time: sys::fmi2SetTimeTYPE,
    pub set_continuous_states: sys::fmi2SetContinuousStatesTYPE,
    pub get_derivatives: sys::fmi2GetDerivativesTYPE,
    pub get_event_indicators: sys::fmi2GetEventIndicatorsTYPE,
    pub get_continuous_states: sys::fmi2GetContinuousStatesTYPE,
    pub get_nominals: sys::fmi2GetNominalsOfContinuousStatesTYPE,
    pub enter_event_mode: sys::fmi2EnterEventModeTYPE,
    pub new_discrete_states: sys::fmi2NewDiscreteStatesTYPE,
    pub enter_continuous_time_mode: sys::fmi2EnterContinuousTimeModeTYPE,
    pub completed_integrator_step: sys::fmi2CompletedIntegratorStepTYPE,
}

/// `exports!(my_fmu_crate)`: the [`Exports`] of a crate that used `aem_fmu::export_fmu!` and
/// has a `pub static INFO`.
#[macro_export]
macro_rules! exports {
    ($krate:ident) => {{
        use $krate::fmi2_exports as f;
        $crate::Exports {
            info: &$krate::INFO,
            instantiate: Some(f::fmi2Instantiate),
            free_instance: Some(f::fmi2FreeInstance),
            set_debug_logging: Some(f::fmi2SetDebugLogging),
            setup_experiment: Some(f::fmi2SetupExperiment),
            enter_initialization_mode: Some(f::fmi2EnterInitializationMode),
            exit_initialization_mode: Some(f::fmi2ExitInitializationMode),
            terminate: Some(f::fmi2Terminate),
            reset: Some(f::fmi2Reset),
            do_step: Some(f::fmi2DoStep),
            get_real: Some(f::fmi2GetReal),
            get_integer: Some(f::fmi2GetInteger),
            get_boolean: Some(f::fmi2GetBoolean),
            get_string: Some(f::fmi2GetString),
            set_real: Some(f::fmi2SetReal),
            set_integer: Some(f::fmi2SetInteger),
            set_boolean: Some(f::fmi2SetBoolean),
            set_string: Some(f::fmi2SetString),
            get_fmu_state: Some(f::fmi2GetFMUstate),
            set_fmu_state: Some(f::fmi2SetFMUstate),
            free_fmu_state: Some(f::fmi2FreeFMUstate),
            serialized_size: Some(f::fmi2SerializedFMUstateSize),
            serialize: Some(f::fmi2SerializeFMUstate),
            deserialize: Some(f::fmi2DeSerializeFMUstate),
            get_real_status: Some(f::fmi2GetRealStatus),
            get_boolean_status: Some(f::fmi2GetBooleanStatus),
            set_real_input_derivatives: Some(f::fmi2SetRealInputDerivatives),
            get_real_output_derivatives: Some(f::fmi2GetRealOutputDerivatives),
            set_time: Some(f::fmi2SetTime),
            set_continuous_states: Some(f::fmi2SetContinuousStates),
            get_derivatives: Some(f::fmi2GetDerivatives),
            get_event_indicators: Some(f::fmi2GetEventIndicators),
            get_continuous_states: Some(f::fmi2GetContinuousStates),
            get_nominals: Some(f::fmi2GetNominalsOfContinuousStates),
            enter_event_mode: Some(f::fmi2EnterEventMode),
            new_discrete_states: Some(f::fmi2NewDiscreteStates),
            enter_continuous_time_mode: Some(f::fmi2EnterContinuousTimeMode),
            completed_integrator_step: Some(f::fmi2CompletedIntegratorStep),
        }
    }};
}

/// One in-process FMU instance; freed on drop.
pub struct Fmu {
    pub x: &'static Exports,
    pub c: sys::fmi2Component,
    _cb: Box<sys::fmi2CallbackFunctions>,
}

impl Exports {
    /// The GUID of the crate's table.
    pub fn guid(&self) -> CString {
        CString::new(aem_fmu::guid(self.info)).unwrap()
    }
}

// Every function pointer is Some: exports! fills them all.
macro_rules! call {
    ($self:ident . $f:ident ( $($a:expr),* )) => {
        // SAFETY: the function is the crate's own trampoline (exports!), `c` the live
        // component this Fmu instantiated, and the callers pass pointers to live buffers of
        // the lengths they give (the tests' own arrays and C strings).
        unsafe { ($self.x.$f.expect(stringify!($f)))($self.c, $($a),*) }
    };
}

impl Fmu {
    /// Instantiates a Co-Simulation instance with logging on.
    pub fn instantiate(x: &'static Exports) -> Fmu {
        Self::try_instantiate(x, x.guid().as_c_str(), sys::fmi2Type_fmi2CoSimulation, true)
            .expect("instantiate")
    }

    /// Instantiates with loggingOn = 0.
    pub fn instantiate_quiet(x: &'static Exports) -> Fmu {
        Self::try_instantiate(
            x,
            x.guid().as_c_str(),
            sys::fmi2Type_fmi2CoSimulation,
            false,
        )
        .expect("instantiate")
    }

    /// fmi2Instantiate with the given GUID and type; None if it returns NULL.
    pub fn try_instantiate(
        x: &'static Exports,
        guid: &CStr,
        ty: sys::fmi2Type,
        logging: bool,
    ) -> Option<Fmu> {
        let cb = Box::new(callbacks());
        // SAFETY: every argument is a valid pointer or NULL where the standard allows it; the
        // callbacks outlive the instance (kept in the returned value).
        let c = unsafe {
            (x.instantiate.unwrap())(
                c"inst".as_ptr(),
                ty,
                guid.as_ptr(),
                ptr::null(),
                &*cb,
                0,
                logging as i32,
            )
        };
        (!c.is_null()).then_some(Fmu { x, c, _cb: cb })
    }

    /// Instantiates a Model Exchange instance with logging on.
    pub fn instantiate_me(x: &'static Exports) -> Fmu {
        Self::try_instantiate(
            x,
            x.guid().as_c_str(),
            sys::fmi2Type_fmi2ModelExchange,
            true,
        )
        .expect("instantiate as fmi2ModelExchange")
    }

    // ----- Model Exchange -----

    pub fn set_time(&self, t: f64) -> u32 {
        call!(self.set_time(t))
    }
    /// fmi2SetContinuousStates(x, x.len())
    pub fn set_states(&self, x: &[f64]) -> u32 {
        call!(self.set_continuous_states(x.as_ptr(), x.len()))
    }
    /// fmi2GetContinuousStates of `n` states.
    pub fn states(&self, n: usize) -> (u32, Vec<f64>) {
        let mut x = vec![f64::NAN; n];
        let st = call!(self.get_continuous_states(x.as_mut_ptr(), n));
        (st, x)
    }
    /// fmi2GetDerivatives of `n` states.
    pub fn derivatives(&self, n: usize) -> (u32, Vec<f64>) {
        let mut x = vec![f64::NAN; n];
        let st = call!(self.get_derivatives(x.as_mut_ptr(), n));
        (st, x)
    }
    /// fmi2GetEventIndicators, `n` of them.
    pub fn event_indicators(&self, n: usize) -> (u32, Vec<f64>) {
        let mut x = vec![f64::NAN; n];
        let st = call!(self.get_event_indicators(x.as_mut_ptr(), n));
        (st, x)
    }
    /// fmi2GetNominalsOfContinuousStates of `n` states.
    pub fn nominals(&self, n: usize) -> (u32, Vec<f64>) {
        let mut x = vec![f64::NAN; n];
        let st = call!(self.get_nominals(x.as_mut_ptr(), n));
        (st, x)
    }
    pub fn enter_event_mode(&self) -> u32 {
        call!(self.enter_event_mode())
    }
    /// fmi2NewDiscreteStates: the status and the event info.
    pub fn new_discrete_states(&self) -> (u32, sys::fmi2EventInfo) {
        let mut e = sys::fmi2EventInfo {
            newDiscreteStatesNeeded: 0,
            terminateSimulation: 0,
            nominalsOfContinuousStatesChanged: 0,
            valuesOfContinuousStatesChanged: 0,
            nextEventTimeDefined: 0,
            nextEventTime: 0.0,
        };
        let st = call!(self.new_discrete_states(&mut e));
        (st, e)
    }
    pub fn enter_continuous_time_mode(&self) -> u32 {
        call!(self.enter_continuous_time_mode())
    }
    /// fmi2CompletedIntegratorStep: (status, enterEventMode, terminateSimulation).
    pub fn completed_integrator_step(&self) -> (u32, bool, bool) {
        let (mut e, mut t) = (0, 0);
        let st = call!(self.completed_integrator_step(1, &mut e, &mut t));
        (st, e != 0, t != 0)
    }
    /// Model Exchange initialization: setup (0 to 10 s), enter, exit (Event Mode), event
    /// iterations until none is needed, then Continuous-Time Mode.
    pub fn init_me(&self) {
        self.init();
        loop {
            let (st, e) = self.new_discrete_states();
            assert_eq!(st, OK);
            if e.newDiscreteStatesNeeded == 0 {
                break;
            }
        }
        assert_eq!(self.enter_continuous_time_mode(), OK);
    }

    pub fn setup(&self, t0: f64, stop: f64) -> u32 {
        call!(self.setup_experiment(0, 0.0, t0, 1, stop))
    }
    /// fmi2SetupExperiment with an optional tolerance and stop time.
    pub fn setup_experiment(&self, tolerance: Option<f64>, t0: f64, stop: Option<f64>) -> u32 {
        call!(self.setup_experiment(
            tolerance.is_some() as i32,
            tolerance.unwrap_or(0.0),
            t0,
            stop.is_some() as i32,
            stop.unwrap_or(0.0)
        ))
    }
    pub fn enter(&self) -> u32 {
        call!(self.enter_initialization_mode())
    }
    pub fn exit(&self) -> u32 {
        call!(self.exit_initialization_mode())
    }
    pub fn terminate(&self) -> u32 {
        call!(self.terminate())
    }
    pub fn reset(&self) -> u32 {
        call!(self.reset())
    }
    /// setup (0 to 10 s) + enter + exit
    pub fn init(&self) {
        assert_eq!(self.setup(0.0, 10.0), OK);
        assert_eq!(self.enter(), OK);
        assert_eq!(self.exit(), OK);
    }
    pub fn step(&self, t: f64, h: f64) -> u32 {
        call!(self.do_step(t, h, 1))
    }
    /// fmi2SetDebugLogging(on, categories)
    pub fn debug_logging(&self, on: bool, categories: &[&CStr]) -> u32 {
        let ptrs: Vec<sys::fmi2String> = categories.iter().map(|c| c.as_ptr()).collect();
        call!(self.set_debug_logging(on as i32, ptrs.len(), ptrs.as_ptr()))
    }
    pub fn set_real(&self, vr: u32, x: f64) -> u32 {
        call!(self.set_real(&vr, 1, &x))
    }
    pub fn set_integer(&self, vr: u32, x: i32) -> u32 {
        call!(self.set_integer(&vr, 1, &x))
    }
    pub fn set_boolean(&self, vr: u32, x: bool) -> u32 {
        let v = x as i32;
        call!(self.set_boolean(&vr, 1, &v))
    }
    pub fn set_string(&self, vr: u32, x: &str) -> u32 {
        let s = CString::new(x).unwrap();
        let p = s.as_ptr();
        call!(self.set_string(&vr, 1, &p))
    }
    /// fmi2SetString of raw bytes (e.g. not valid UTF-8).
    pub fn set_string_bytes(&self, vr: u32, x: &CStr) -> u32 {
        let p = x.as_ptr();
        call!(self.set_string(&vr, 1, &p))
    }
    pub fn real(&self, vr: u32) -> f64 {
        let mut x = f64::NAN;
        assert_eq!(call!(self.get_real(&vr, 1, &mut x)), OK);
        x
    }
    /// fmi2GetReal of one variable: (status, value).
    pub fn try_real(&self, vr: u32) -> (u32, f64) {
        let mut x = f64::NAN;
        let st = call!(self.get_real(&vr, 1, &mut x));
        (st, x)
    }
    /// fmi2SetRealInputDerivatives of one input.
    pub fn set_input_derivative(&self, vr: u32, order: i32, x: f64) -> u32 {
        call!(self.set_real_input_derivatives(&vr, 1, &order, &x))
    }
    /// fmi2GetRealOutputDerivatives of one output: (status, value).
    pub fn output_derivative(&self, vr: u32, order: i32) -> (u32, f64) {
        let mut x = f64::NAN;
        let st = call!(self.get_real_output_derivatives(&vr, 1, &order, &mut x));
        (st, x)
    }
    pub fn integer(&self, vr: u32) -> i32 {
        let mut x = -1;
        assert_eq!(call!(self.get_integer(&vr, 1, &mut x)), OK);
        x
    }
    pub fn boolean(&self, vr: u32) -> bool {
        let mut x = -1;
        assert_eq!(call!(self.get_boolean(&vr, 1, &mut x)), OK);
        x != 0
    }
    pub fn string(&self, vr: u32) -> String {
        let mut p: sys::fmi2String = ptr::null();
        assert_eq!(call!(self.get_string(&vr, 1, &mut p)), OK);
        // SAFETY: on OK the FMU returned a NUL-terminated string valid until the next call.
        unsafe { CStr::from_ptr(p) }.to_str().unwrap().to_owned()
    }
    pub fn get_state(&self) -> sys::fmi2FMUstate {
        let mut s: sys::fmi2FMUstate = ptr::null_mut();
        assert_eq!(call!(self.get_fmu_state(&mut s)), OK);
        assert!(!s.is_null());
        s
    }
    // `s` is an opaque FMU-state handle that this harness only passes on: callers give it
    // handles from `get_state`/`deserialize` of this FMU (or null), which the FMU checks.
    #[allow(clippy::not_unsafe_ptr_arg_deref)]
    pub fn set_state(&self, s: sys::fmi2FMUstate) -> u32 {
        call!(self.set_fmu_state(s))
    }
    pub fn free_state(&self, mut s: sys::fmi2FMUstate) {
        assert_eq!(call!(self.free_fmu_state(&mut s)), OK);
        assert!(s.is_null());
    }
    // `s` is an opaque FMU-state handle that this harness only passes on: callers give it
    // handles from `get_state`/`deserialize` of this FMU (or null), which the FMU checks.
    #[allow(clippy::not_unsafe_ptr_arg_deref)]
    pub fn serialize(&self, s: sys::fmi2FMUstate) -> Vec<u8> {
        let mut n = 0usize;
        assert_eq!(call!(self.serialized_size(s, &mut n)), OK);
        let mut buf = vec![0u8; n];
        assert_eq!(
            call!(self.serialize(s, buf.as_mut_ptr() as *mut sys::fmi2Byte, n)),
            OK
        );
        buf
    }
    pub fn deserialize(&self, bytes: &[u8]) -> Result<sys::fmi2FMUstate, u32> {
        let mut s: sys::fmi2FMUstate = ptr::null_mut();
        let st =
            call!(self.deserialize(bytes.as_ptr() as *const sys::fmi2Byte, bytes.len(), &mut s));
        if st == OK {
            Ok(s)
        } else {
            assert!(s.is_null());
            Err(st)
        }
    }
    pub fn terminated(&self) -> (u32, bool) {
        let mut b = -1;
        let st = call!(self.get_boolean_status(sys::fmi2StatusKind_fmi2Terminated, &mut b));
        (st, b == 1)
    }
    pub fn last_successful_time(&self) -> (u32, f64) {
        let mut t = f64::NAN;
        let st = call!(self.get_real_status(sys::fmi2StatusKind_fmi2LastSuccessfulTime, &mut t));
        (st, t)
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        // SAFETY: c was returned by fmi2Instantiate and is freed exactly once.
        unsafe { (self.x.free_instance.unwrap())(self.c) }
    }
}

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The packaged FMU `<dir>/<id>.fmu`: `$AEM_FMU_DIR`, else `$CARGO_TARGET_DIR/fmu` (relative
/// to the workspace if relative), else `<workspace>/target/fmu`.
pub fn packaged_fmu(id: &str) -> PathBuf {
    let dir = if let Some(d) = std::env::var_os("AEM_FMU_DIR") {
        PathBuf::from(d)
    } else if let Some(d) = std::env::var_os("CARGO_TARGET_DIR") {
        let d = PathBuf::from(d);
        if d.is_absolute() {
            d
        } else {
            workspace().join(d)
        }
        .join("fmu")
    } else {
        workspace().join("target/fmu")
    };
    dir.join(format!("{id}.fmu"))
}

/// Panics unless the packaged FMU `fmu` was built from the workspace's sources as they are now
/// (its description's and its binary's build id are the sources' one, see
/// [`aem_fmu::package::check_fresh`]): `<fmu> is stale: built from <old>, sources are <new>;
/// run `cargo xtask fmu``.
#[track_caller]
pub fn assert_fresh(fmu: &Path) {
    if let Err(e) = aem_fmu::package::check_fresh(fmu, &workspace()) {
        panic!("{e}");
    }
}

/// The Python of the project's venv: `$AEM_PYTHON`, else `<workspace>/.venv/bin/python`.
pub fn python() -> PathBuf {
    std::env::var_os("AEM_PYTHON")
        .map(PathBuf::from)
        .unwrap_or_else(|| workspace().join(".venv/bin/python"))
}

/// `AEM_REQUIRE_FMPY=1`: a test that cannot run (no Python with FMPy, no packaged FMU) fails
/// instead of being skipped.
pub fn fmpy_required() -> bool {
    std::env::var("AEM_REQUIRE_FMPY").is_ok_and(|v| v == "1")
}

/// A test cannot run, because of `why`: prints `SKIPPED: <why> (set AEM_REQUIRE_FMPY=1 to
/// fail instead)`, or panics with `why` under `AEM_REQUIRE_FMPY=1`. The one place the tests
/// that need Python, FMPy or packaged FMUs decide between skipping and failing.
pub fn skip(why: &str) {
    assert!(!fmpy_required(), "AEM_REQUIRE_FMPY=1 but {why}");
    eprintln!("SKIPPED: {why} (set AEM_REQUIRE_FMPY=1 to fail instead)");
}

/// [`python`] if it runs and imports every module of `modules` (e.g. `["fmpy", "numpy"]`;
/// none: it just runs); otherwise [`skip`] (None), or a panic under `AEM_REQUIRE_FMPY=1`.
pub fn python_with(modules: &[&str]) -> Option<PathBuf> {
    let py = python();
    let import = if modules.is_empty() {
        "pass".to_string()
    } else {
        format!("import {}", modules.join(", "))
    };
    let why = match Command::new(&py).args(["-c", &import]).output() {
        Ok(o) if o.status.success() => return Some(py),
        Ok(o) => {
            let err = String::from_utf8_lossy(&o.stderr);
            let last = err
                .lines()
                .last()
                .map_or(String::new(), |l| format!(": {l}"));
            format!("`{} -c '{import}'` fails{last}", py.display())
        }
        Err(e) => format!("{} cannot be run: {e}", py.display()),
    };
    skip(&format!(
        "{why}; set AEM_PYTHON or run scripts/setup.sh --python"
    ));
    None
}

fn run(c: &mut Command) -> (bool, String) {
    let o = c.output().expect("run python");
    (
        o.status.success(),
        format!(
            "{}{}",
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr)
        ),
    )
}

/// The FMPy check of a packaged FMU: it is not stale ([`assert_fresh`]), `fmpy validate`
/// reports no problems, then `script FMU GUID` (run with the venv's Python) prints OK. A
/// missing FMU, venv or FMPy skips the check with a message, or fails it when
/// `AEM_REQUIRE_FMPY=1` (see [`skip`]); a stale FMU fails it.
pub fn fmpy_check(id: &str, guid: &str, script: &Path) {
    let fmu = packaged_fmu(id);
    if !fmu.is_file() {
        return skip(&format!(
            "{} is missing (run `cargo xtask fmu`)",
            fmu.display()
        ));
    }
    assert_fresh(&fmu);
    let Some(py) = python_with(&["fmpy"]) else {
        return;
    };
    let (ok, text) = run(Command::new(&py)
        .args(["-m", "fmpy.cli", "validate"])
        .arg(&fmu));
    assert!(
        ok && text.contains("No problems found"),
        "fmpy validate {}: {text}",
        fmu.display()
    );
    let (ok, text) = run(Command::new(&py).arg(script).arg(&fmu).arg(guid));
    assert!(
        ok && text.contains("OK"),
        "{} {}: {text}",
        script.display(),
        fmu.display()
    );
}

/// The GUID of `info` is `pinned`, the literal from the checked-in description: the pin
/// fails when the description changes, so that a GUID changes only with it (and on purpose).
#[track_caller]
/// The binding's `NAMES` and the table agree: every (physics field, FMU variable) pair names a
/// variable, and every parameter and input is a renamed physics field (the binding builds the
/// physics structs with struct literals, so every physics field has a binding line).
pub fn check_names(info: &aem_fmu::ModelInfo, names: &[(&str, &str)]) {
    use aem_fmu::Causality;
    for (rust, fmu) in names {
        assert!(
            info.variable(fmu).is_some(),
            "{rust} -> {fmu} is not in the table"
        );
    }
    for v in info.variables {
        if matches!(v.causality, Causality::Parameter | Causality::Input) {
            assert!(
                names.iter().any(|(_, fmu)| *fmu == v.name),
                "variable {} is no physics field",
                v.name
            );
        }
    }
}

pub fn assert_guid_pinned(info: &aem_fmu::ModelInfo, pinned: &str) {
    assert_eq!(
        aem_fmu::guid(info),
        pinned,
        "the GUID of {} changed: it changes only when its model description changes; if you \
         changed the description on purpose, run `cargo xtask fmu` and pin the guid of the new \
         modelDescription.xml in this test",
        info.model_identifier
    );
}

/// `harness!(my_fmu_crate)` inside a test's `common` module: the crate's [`Exports`], its
/// `guid()`, and an `Fmu` type with `instantiate()`, `instantiate_quiet()` and
/// `try_instantiate(guid, type)` (dereferencing to [`Fmu`](crate::Fmu)), plus the logger
/// helpers and status constants.
#[macro_export]
macro_rules! harness {
    ($krate:ident) => {
        #[allow(unused_imports)]
        pub use $crate::{
            assert_logged, callbacks, sys, take_log, DISCARD, ERROR, FATAL, OK, WARNING,
        };

        pub static EXPORTS: std::sync::LazyLock<$crate::Exports> =
            std::sync::LazyLock::new(|| $crate::exports!($krate));

        #[allow(dead_code)]
        pub fn guid() -> std::ffi::CString {
            EXPORTS.guid()
        }

        pub struct Fmu(pub $crate::Fmu);

        impl std::ops::Deref for Fmu {
            type Target = $crate::Fmu;
            fn deref(&self) -> &$crate::Fmu {
                &self.0
            }
        }

        #[allow(dead_code)]
        impl Fmu {
            pub fn instantiate() -> Fmu {
                Fmu($crate::Fmu::instantiate(&EXPORTS))
            }
            pub fn instantiate_quiet() -> Fmu {
                Fmu($crate::Fmu::instantiate_quiet(&EXPORTS))
            }
            pub fn instantiate_me() -> Fmu {
                Fmu($crate::Fmu::instantiate_me(&EXPORTS))
            }
            pub fn try_instantiate(
                guid: &std::ffi::CStr,
                ty: $crate::sys::fmi2Type,
            ) -> Option<Fmu> {
                $crate::Fmu::try_instantiate(&EXPORTS, guid, ty, true).map(Fmu)
            }
        }
    };
}
