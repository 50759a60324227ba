//! One fuzz case: a random call sequence from a seed, run in this process against a loaded
//! FMU, with every invariant checked after every call. Each call is reported (its text before
//! it starts, its status after) so that the parent process can time it and keep the trace when
//! the FMU crashes or hangs.

use crate::fmu::{take_log, Loaded};
use crate::md::{Phase, Type, Variable};
use crate::mirror::{self, Func, States, Statuses, DISCARD, ERR, OK, WARNING};
use crate::rng::Rng;
use fmi_sys::fmi2 as sys;
use std::ffi::{c_char, CStr, CString};
use std::time::{Duration, Instant};

/// The longest a single call may take.
pub const CALL_BUDGET: Duration = Duration::from_secs(2);

/// Where a case reports its calls (the pipe to the parent, or a test's buffer).
pub trait Report {
    fn call(&mut self, text: &str);
    fn returned(&mut self, status: &str, log: &[String]);
}

/// A violated invariant.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Violation {
    pub invariant: &'static str,
    pub detail: String,
}

fn violation(invariant: &'static str, detail: String) -> Violation {
    Violation { invariant, detail }
}

/// A value for `fmi2Set*`, as the fuzzer chose it, with whether the standard and the declared
/// range make it acceptable.
#[derive(Debug, Clone)]
pub enum Value {
    Real(f64),
    Integer(i32),
    Boolean(i32),
    /// `None`: a NULL pointer.
    String(Option<Vec<u8>>),
}

impl std::fmt::Display for Value {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Value::Real(x) => write!(f, "{}", real_text(*x)),
            Value::Integer(i) | Value::Boolean(i) => write!(f, "{i}"),
            Value::String(None) => write!(f, "NULL"),
            Value::String(Some(b)) => match std::str::from_utf8(b) {
                Ok(s) if s.len() > 40 => {
                    let head: String = s.chars().take(40).collect();
                    write!(f, "{head:?}… ({} bytes)", s.len())
                }
                Ok(s) => write!(f, "{s:?}"),
                Err(_) => write!(f, "(not UTF-8: {b:02x?})"),
            },
        }
    }
}

/// A Real as text that parses back to the same bits (NaN payloads spelled out).
pub fn real_text(x: f64) -> String {
    if x.is_nan() {
        format!("NaN(0x{:016x})", x.to_bits())
    } else {
        format!("{x:e}")
    }
}

/// What `fmi2Set*` of this value to this variable should give when the call itself is legal.
fn acceptance(v: &Variable, value: &Value) -> Statuses {
    let in_range = |x: f64| v.min.is_none_or(|m| x >= m) && v.max.is_none_or(|m| x <= m);
    match value {
        Value::Real(x) if !x.is_finite() => ERR,
        // In range: the model may still refuse it (its own validation, e.g. "> 0" where the
        // declared min is 0), with a log line and no change. Out of range: always refused.
        Value::Real(x) if in_range(*x) => OK | ERR,
        Value::Integer(i) if in_range(*i as f64) => OK | ERR,
        Value::Real(_) | Value::Integer(_) => ERR,
        Value::Boolean(b) if *b == 0 || *b == 1 => OK,
        // Neither fmi2True nor fmi2False: the standard does not say.
        Value::Boolean(_) => OK | ERR,
        Value::String(None) => ERR,
        Value::String(Some(b)) if std::str::from_utf8(b).is_err() => ERR,
        // A keyword the model may refuse.
        Value::String(Some(_)) => OK | ERR,
    }
}

/// A stored FMU state and the mirror's view of it.
struct Saved {
    /// `s<id>` in the trace.
    id: usize,
    ptr: sys::fmi2FMUstate,
    states: States,
    time: f64,
    /// Every variable's value when the state was taken, when they could be read.
    values: Option<Vec<(String, u64)>>,
}

/// A case in progress.
pub struct Case<'a> {
    fmu: &'a Loaded,
    rng: Rng,
    report: &'a mut dyn Report,
    pins: &'a [(Variable, Value)],
    c: sys::fmi2Component,
    /// The states the instance may be in.
    states: States,
    /// The FMU's time as the mirror knows it (meaningful in Step Mode).
    time: f64,
    /// Debug logging on with the Discard category enabled: a Discard must be logged too.
    discards_logged: bool,
    saved: Vec<Saved>,
    next_id: usize,
    pub calls: u64,
    max_calls: u64,
}

type R<T> = Result<T, Violation>;

impl<'a> Case<'a> {
    pub fn new(
        fmu: &'a Loaded,
        seed: u64,
        pins: &'a [(Variable, Value)],
        report: &'a mut dyn Report,
        max_calls: u64,
    ) -> Case<'a> {
        Case {
            fmu,
            rng: Rng::new(seed),
            report,
            pins,
            c: std::ptr::null_mut(),
            states: mirror::START_END,
            time: 0.0,
            discards_logged: true,
            saved: Vec::new(),
            next_id: 0,
            calls: 0,
            max_calls,
        }
    }

    fn lib(&self) -> &'a sys::Fmi2Binding {
        &self.fmu.lib
    }

    /// One call: report it, time it, check its status against `expected`, the log line of a
    /// failure, and the time budget.
    fn call(&mut self, text: String, expected: Statuses, f: impl FnOnce() -> u32) -> R<u32> {
        take_log();
        self.report.call(&text);
        self.calls += 1;
        let start = Instant::now();
        let status = f();
        let took = start.elapsed();
        let log = take_log();
        self.report.returned(mirror::status_name(status), &log);
        if took > CALL_BUDGET {
            return Err(violation(
                "call over 2 s",
                format!("{text} took {:.3} s", took.as_secs_f64()),
            ));
        }
        // fmi2Warning: "things are not quite right, but the computation can continue":
        // acceptable wherever fmi2OK is.
        let expected = if expected & OK != 0 {
            expected | WARNING
        } else {
            expected
        };
        if status > 5 || expected & (1 << status) == 0 {
            return Err(violation(
                "status the state machine allows",
                format!(
                    "{text} -> {}, expected {} (instance in {})",
                    mirror::status_name(status),
                    mirror::statuses_name(expected),
                    mirror::states_name(self.states)
                ),
            ));
        }
        let must_log = status == 3 || status == 4 || (status == 2 && self.discards_logged);
        if must_log && log.is_empty() {
            return Err(violation(
                "every error has a log line",
                format!(
                    "{text} -> {} without a logger call",
                    mirror::status_name(status)
                ),
            ));
        }
        Ok(status)
    }

    /// The statuses `f` may return now, given what it returns when legal in each state.
    fn expect(&self, f: Func, legal: impl Fn(States) -> Statuses) -> Statuses {
        mirror::each(self.states)
            .map(|s| if f.mask() & s != 0 { legal(s) } else { ERR })
            .fold(0, |a, b| a | b)
    }

    /// Move the mirror after `f` returned `status`; `ok_to` is where it leads when accepted.
    fn advance(&mut self, f: Func, status: u32, ok_to: impl Fn(States) -> States) {
        self.states = mirror::each(self.states)
            .map(|s| mirror::next(s, f, status, ok_to(s)))
            .fold(0, |a, b| a | b);
    }

    fn only(&self, set: States) -> bool {
        self.states & !set == 0
    }

    /// Run the case: instantiate, random calls, free.
    pub fn run(&mut self) -> R<()> {
        if self.rng.chance(0.1) {
            self.instantiate_wrong()?;
        }
        self.instantiate()?;
        let n = 15 + self.rng.below(100) as u64;
        while self.calls < n.min(self.max_calls) {
            if self.states & mirror::FATAL != 0 {
                break;
            }
            self.action()?;
        }
        if self.rng.chance(0.5) {
            while let Some(s) = self.saved.pop() {
                self.free_state(s)?;
            }
        }
        self.free_instance()
    }

    fn instantiate_wrong(&mut self) -> R<()> {
        let bad_guid = CString::new("{00000000-0000-0000-0000-000000000000}").unwrap();
        let (text, guid, ty) = if self.rng.chance(0.5) {
            (
                "fmi2Instantiate(\"fuzz\", CoSimulation, wrong GUID)",
                bad_guid.as_ptr(),
                sys::fmi2Type_fmi2CoSimulation,
            )
        } else {
            (
                "fmi2Instantiate(\"fuzz\", ModelExchange, GUID)",
                self.fmu.guid.as_ptr(),
                sys::fmi2Type_fmi2ModelExchange,
            )
        };
        let mut c: sys::fmi2Component = std::ptr::null_mut();
        let (lib, fmu) = (self.lib(), self.fmu);
        // NULL is the expected answer, reported as Error; an FMU that is also Model Exchange
        // must give an ME instance (freed at once: the fuzzer drives Co-Simulation).
        let me_ok = ty == sys::fmi2Type_fmi2ModelExchange && fmu.md.model_exchange;
        let expected = if me_ok { OK } else { ERR };
        self.call(text.into(), expected, || {
            // SAFETY: every pointer argument is a valid NUL-terminated string or the callback
            // struct, alive for the call.
            c = unsafe {
                lib.fmi2Instantiate(
                    c"fuzz".as_ptr(),
                    ty,
                    guid,
                    fmu.resources.as_ptr(),
                    &*fmu.callbacks,
                    0,
                    1,
                )
            };
            if c.is_null() {
                3
            } else {
                if me_ok {
                    // SAFETY: `c` is the live ME instance just created, freed once.
                    unsafe { lib.fmi2FreeInstance(c) };
                }
                0
            }
        })?;
        Ok(())
    }

    fn instantiate(&mut self) -> R<()> {
        let mut c: sys::fmi2Component = std::ptr::null_mut();
        let (lib, fmu) = (self.lib(), self.fmu);
        let text = format!(
            "fmi2Instantiate(\"fuzz\", CoSimulation, {:?}, \"file://<unzipped FMU>/resources/\", loggingOn=true)",
            fmu.md.guid,
        );
        self.call(text, OK, || {
            // SAFETY: as in `instantiate_wrong`.
            c = unsafe {
                lib.fmi2Instantiate(
                    c"fuzz".as_ptr(),
                    sys::fmi2Type_fmi2CoSimulation,
                    fmu.guid.as_ptr(),
                    fmu.resources.as_ptr(),
                    &*fmu.callbacks,
                    0,
                    1,
                )
            };
            if c.is_null() {
                3
            } else {
                0
            }
        })?;
        self.c = c;
        self.states = mirror::INSTANTIATED;
        self.discards_logged = true;
        self.apply_pins()
    }

    fn apply_pins(&mut self) -> R<()> {
        for (v, value) in self.pins {
            self.set(&[(v, value.clone())])?;
        }
        Ok(())
    }

    fn free_instance(&mut self) -> R<()> {
        let (lib, c) = (self.lib(), self.c);
        self.report.call("fmi2FreeInstance()");
        self.calls += 1;
        // SAFETY: `c` came from fmi2Instantiate and is freed once.
        unsafe { lib.fmi2FreeInstance(c) };
        let log = take_log();
        self.report.returned("(void)", &log);
        self.c = std::ptr::null_mut();
        self.saved.clear();
        Ok(())
    }

    fn phase_of(s: States) -> Option<Phase> {
        match s {
            mirror::INSTANTIATED => Some(Phase::Instantiated),
            mirror::INIT => Some(Phase::Initialization),
            mirror::STEP_COMPLETE => Some(Phase::Step),
            _ => None,
        }
    }

    /// One random action, mostly legal in every state the instance may be in.
    fn action(&mut self) -> R<()> {
        const ACTIONS: &[(u8, u32)] = &[
            (0, 2),  // setup experiment
            (1, 6),  // enter initialization
            (2, 8),  // exit initialization
            (3, 14), // do step
            (4, 1),  // terminate
            (5, 1),  // reset
            (6, 10), // set
            (7, 4),  // get
            (8, 2),  // get FMU state
            (9, 2),  // set FMU state
            (10, 1), // free FMU state
            (11, 3), // serialize / deserialize (maybe corrupted)
            (12, 3), // restore probe
            (13, 1), // set debug logging
            (14, 1), // get status
            (15, 1), // directional derivative
            (16, 2), // input derivatives
            (17, 1), // output derivatives
        ];
        let func = |a: u8| match a {
            0 => Func::SetupExperiment,
            1 => Func::EnterInitializationMode,
            2 => Func::ExitInitializationMode,
            3 | 12 => Func::DoStep,
            4 => Func::Terminate,
            5 => Func::Reset,
            6 => Func::Set,
            7 => Func::Get,
            8 => Func::GetFmuState,
            9 => Func::SetFmuState,
            10 => Func::FreeFmuState,
            11 => Func::Serialize,
            13 => Func::SetDebugLogging,
            14 => Func::GetStatus,
            16 => Func::SetInputDerivatives,
            17 => Func::GetOutputDerivatives,
            _ => Func::DirectionalDerivative,
        };
        let legal_everywhere = !self.rng.chance(0.12);
        let pool: Vec<(u8, u32)> = ACTIONS
            .iter()
            .copied()
            .filter(|(a, _)| !legal_everywhere || self.only(func(*a).mask()))
            .filter(|(a, _)| match a {
                9 | 10 => !self.saved.is_empty(),
                12 => self.states == mirror::STEP_COMPLETE && self.fmu.md.can_get_set_state,
                _ => true,
            })
            .collect();
        if pool.is_empty() {
            return self.reset();
        }
        let total: u32 = pool.iter().map(|p| p.1).sum();
        let mut r = self.rng.below(total as usize) as u32;
        let action = pool
            .iter()
            .find(|p| {
                if r < p.1 {
                    true
                } else {
                    r -= p.1;
                    false
                }
            })
            .map(|p| p.0)
            .unwrap_or(3);
        match action {
            0 => self.setup_experiment(),
            1 => self.simple(Func::EnterInitializationMode),
            2 => self.simple(Func::ExitInitializationMode),
            3 => {
                let h = self.step_size();
                let at = self.communication_point();
                self.do_step(at, h).map(|_| ())
            }
            4 => self.simple(Func::Terminate),
            5 => self.reset(),
            6 => self.random_set(),
            7 => self.random_get(),
            8 => self.get_state().map(|_| ()),
            9 => {
                let i = self.rng.below(self.saved.len());
                self.set_state(i).map(|_| ())
            }
            10 => {
                let i = self.rng.below(self.saved.len());
                let s = self.saved.remove(i);
                self.free_state(s)
            }
            11 => self.serialize_round_trip(),
            12 => self.restore_probe(),
            13 => self.set_debug_logging(),
            14 => self.get_status(),
            16 => self.input_derivatives(),
            17 => self.output_derivatives(),
            _ => self.directional_derivative(),
        }
    }

    fn step_size(&mut self) -> f64 {
        const ODD: &[f64] = &[
            1e-12,
            1e-9,
            1e-6,
            1e-3,
            1e3,
            1e6,
            1e12,
            1e100,
            f64::MAX,
            5e-324,
            f64::MIN_POSITIVE,
            0.0,
            -0.0,
            -1.0,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        if self.rng.chance(0.25) {
            *self.rng.pick(ODD)
        } else {
            self.rng.log_uniform(1e-12, 100.0)
        }
    }

    fn communication_point(&mut self) -> f64 {
        if self.rng.chance(0.05) {
            *self.rng.pick(&[
                self.time + 1.0,
                self.time * 1.5 + 0.5,
                self.time - 1.0,
                f64::NAN,
            ])
        } else {
            self.time
        }
    }

    fn setup_experiment(&mut self) -> R<()> {
        let start = *self.rng.pick(&[0.0, 0.0, 0.0, 10.0, -5.0, 1e300, f64::NAN]);
        let stop_defined = self.rng.chance(0.5);
        let stop = *self
            .rng
            .pick(&[start + 100.0, start + 1e-9, start - 1.0, f64::INFINITY]);
        let tol_defined = self.rng.chance(0.5);
        let tol = *self.rng.pick(&[1e-6, 1e-12, 0.0, -1.0, f64::NAN]);
        let (lib, c) = (self.lib(), self.c);
        let sane = start.is_finite()
            && (!stop_defined || (stop >= start && stop.is_finite()))
            && (!tol_defined || tol > 0.0);
        let legal = if sane { OK } else { OK | ERR };
        let expected = self.expect(Func::SetupExperiment, |_| legal);
        let text = format!(
            "fmi2SetupExperiment(toleranceDefined={tol_defined}, tolerance={}, startTime={}, stopTimeDefined={stop_defined}, stopTime={})",
            real_text(tol), real_text(start), real_text(stop)
        );
        let s = self.call(text, expected, || {
            // SAFETY: `c` is a live instance; the arguments are plain values.
            unsafe {
                lib.fmi2SetupExperiment(
                    c,
                    tol_defined as i32,
                    tol,
                    start,
                    stop_defined as i32,
                    stop,
                )
            }
        })?;
        if s == 0 {
            self.time = start;
        }
        self.advance(Func::SetupExperiment, s, |from| from);
        Ok(())
    }

    /// Enter/exit initialization, terminate.
    fn simple(&mut self, f: Func) -> R<()> {
        let (lib, c) = (self.lib(), self.c);
        let (name, ok_to, legal) = match f {
            Func::EnterInitializationMode => ("fmi2EnterInitializationMode()", mirror::INIT, OK),
            // The model validates its parameters here: a refusal is legitimate.
            Func::ExitInitializationMode => (
                "fmi2ExitInitializationMode()",
                mirror::STEP_COMPLETE,
                OK | ERR,
            ),
            _ => ("fmi2Terminate()", mirror::TERMINATED, OK),
        };
        let expected = self.expect(f, |_| legal);
        let s = self.call(name.into(), expected, || {
            // SAFETY: `c` is a live instance.
            unsafe {
                match f {
                    Func::EnterInitializationMode => lib.fmi2EnterInitializationMode(c),
                    Func::ExitInitializationMode => lib.fmi2ExitInitializationMode(c),
                    _ => lib.fmi2Terminate(c),
                }
            }
        })?;
        self.advance(f, s, |_| ok_to);
        if s == 0 && f == Func::ExitInitializationMode {
            self.check_outputs()?;
        }
        Ok(())
    }

    fn reset(&mut self) -> R<()> {
        let (lib, c) = (self.lib(), self.c);
        let expected = self.expect(Func::Reset, |_| OK);
        let s = self.call("fmi2Reset()".into(), expected, || {
            // SAFETY: `c` is a live instance.
            unsafe { lib.fmi2Reset(c) }
        })?;
        self.advance(Func::Reset, s, |_| mirror::INSTANTIATED);
        if s == 0 {
            self.time = 0.0;
            self.apply_pins()?;
        }
        Ok(())
    }

    /// `fmi2DoStep(at, h)`; returns the status.
    fn do_step(&mut self, at: f64, h: f64) -> R<u32> {
        let (lib, c) = (self.lib(), self.c);
        let time = self.time;
        let right_point = at == time;
        let sane = right_point && h > 0.0 && h.is_finite() && (time + h).is_finite();
        let legal = if sane {
            OK | WARNING | DISCARD | ERR
        } else {
            ERR
        };
        let expected = self.expect(Func::DoStep, |_| legal);
        let text = format!("fmi2DoStep(currentCommunicationPoint={}, communicationStepSize={}, noSetFMUStatePriorToCurrentPoint=false)", real_text(at), real_text(h));
        let s = self.call(text, expected, || {
            // SAFETY: `c` is a live instance.
            unsafe { lib.fmi2DoStep(c, at, h, 0) }
        })?;
        self.advance(Func::DoStep, s, |_| mirror::STEP_COMPLETE);
        if s <= 1 {
            self.time = time + h;
        }
        if s == 0 {
            self.check_outputs()?;
        }
        Ok(s)
    }

    fn checked_outputs(&self) -> Vec<&'a Variable> {
        self.fmu
            .md
            .variables
            .iter()
            .filter(|v| v.is_checked_output())
            .collect()
    }

    /// `fmi2OK implies finite outputs`: get every Real output and calculated parameter.
    fn check_outputs(&mut self) -> R<()> {
        let vars = self.checked_outputs();
        if vars.is_empty() || !self.only(Func::Get.mask()) {
            return Ok(());
        }
        let values = self.get_reals(&vars, OK)?;
        if let Some(values) = values {
            for (v, x) in vars.iter().zip(&values) {
                if !x.is_finite() {
                    return Err(violation(
                        "OK implies finite outputs",
                        format!("{} (vr {}) = {} after fmi2OK", v.name, v.vr, real_text(*x)),
                    ));
                }
            }
        }
        Ok(())
    }

    /// A Real get may answer fmi2Error where the state machine expects fmi2OK only when it
    /// wrote a value that is not finite (it names it: fmi2OK means finite values).
    fn error_only_for_non_finite(
        &self,
        text: &str,
        expected: Statuses,
        status: u32,
        values: &[f64],
    ) -> R<()> {
        // a value left at the sentinel the fuzzer filled in was not written
        let written_non_finite = |x: &f64| !x.is_finite() && x.to_bits() >> 16 != 0x7ff8_dead_beef;
        if status != 3 || expected & ERR != 0 || values.iter().any(written_non_finite) {
            return Ok(());
        }
        Err(violation(
            "status the state machine allows",
            format!(
                "{text} -> Error with finite values, expected {} (instance in {})",
                mirror::statuses_name(expected),
                mirror::states_name(self.states)
            ),
        ))
    }

    /// `fmi2GetReal` of these variables; `Some(values)` when it returned fmi2OK.
    fn get_reals(&mut self, vars: &[&Variable], legal: Statuses) -> R<Option<Vec<f64>>> {
        let vrs: Vec<u32> = vars.iter().map(|v| v.vr).collect();
        let mut out = vec![f64::from_bits(0x7ff8_dead_beef_0001); vrs.len()];
        let (lib, c) = (self.lib(), self.c);
        let expected = self.expect(Func::Get, |s| in_init(s, legal));
        let text = format!("fmi2GetReal([{}])", names(vars));
        let s = self.call(text.clone(), expected | ERR, || {
            // SAFETY: `vrs` and `out` have `vrs.len()` elements.
            unsafe { lib.fmi2GetReal(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) }
        })?;
        self.error_only_for_non_finite(&text, expected, s, &out)?;
        self.advance(Func::Get, s, |from| from);
        Ok((s == 0).then_some(out))
    }

    /// Every variable of every type as bits, for the restore comparison (`None` when a get
    /// was not OK).
    fn snapshot(&mut self) -> R<Option<Vec<(String, u64)>>> {
        let md = &self.fmu.md;
        let mut all = Vec::new();
        for ty in [Type::Real, Type::Integer, Type::Boolean, Type::String] {
            let vars: Vec<&Variable> = md.variables.iter().filter(|v| v.ty == ty).collect();
            if vars.is_empty() {
                continue;
            }
            let Some(values) = self.get_typed(ty, &vars, OK)? else {
                return Ok(None);
            };
            all.extend(vars.iter().map(|v| v.name.clone()).zip(values));
        }
        Ok(Some(all))
    }

    /// `fmi2Get<ty>` of `vars`, each value as bits (a String as a hash of its bytes).
    fn get_typed(&mut self, ty: Type, vars: &[&Variable], legal: Statuses) -> R<Option<Vec<u64>>> {
        if ty == Type::Real {
            return Ok(self
                .get_reals(vars, legal)?
                .map(|v| v.iter().map(|x| x.to_bits()).collect()));
        }
        let vrs: Vec<u32> = vars.iter().map(|v| v.vr).collect();
        let (lib, c) = (self.lib(), self.c);
        let expected = self.expect(Func::Get, |s| in_init(s, legal));
        let fname = match ty {
            Type::Integer | Type::Enumeration => "fmi2GetInteger",
            Type::Boolean => "fmi2GetBoolean",
            _ => "fmi2GetString",
        };
        let text = format!("{fname}([{}])", names(vars));
        let mut ints = vec![0i32; vrs.len()];
        let mut strs: Vec<*const c_char> = vec![std::ptr::null(); vrs.len()];
        let s = self.call(text, expected, || {
            // SAFETY: `vrs`, `ints` and `strs` have `vrs.len()` elements.
            unsafe {
                match ty {
                    Type::Integer | Type::Enumeration => {
                        lib.fmi2GetInteger(c, vrs.as_ptr(), vrs.len(), ints.as_mut_ptr())
                    }
                    Type::Boolean => {
                        lib.fmi2GetBoolean(c, vrs.as_ptr(), vrs.len(), ints.as_mut_ptr())
                    }
                    _ => lib.fmi2GetString(c, vrs.as_ptr(), vrs.len(), strs.as_mut_ptr()),
                }
            }
        })?;
        self.advance(Func::Get, s, |from| from);
        if s != 0 {
            return Ok(None);
        }
        if ty != Type::String {
            return Ok(Some(ints.iter().map(|&i| i as u32 as u64).collect()));
        }
        let mut out = Vec::new();
        for (p, v) in strs.iter().zip(vars) {
            if p.is_null() {
                return Err(violation(
                    "OK implies finite outputs",
                    format!("fmi2GetString gave NULL for {} with fmi2OK", v.name),
                ));
            }
            // SAFETY: the FMU returned fmi2OK, so `p` is a NUL-terminated string it owns
            // until the next call.
            let bytes = unsafe { CStr::from_ptr(*p) }.to_bytes();
            out.push(bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| {
                (h ^ b as u64).wrapping_mul(0x100_0000_01b3)
            }));
        }
        Ok(Some(out))
    }

    /// A variable type, Real most often.
    fn random_type(&mut self) -> Type {
        *self.rng.pick(&[
            Type::Real,
            Type::Real,
            Type::Real,
            Type::Integer,
            Type::Boolean,
            Type::String,
        ])
    }

    fn random_get(&mut self) -> R<()> {
        let ty = self.random_type();
        let md = &self.fmu.md;
        let of_ty: Vec<&Variable> = md.variables.iter().filter(|v| v.ty == ty).collect();
        let mut vars: Vec<&Variable> = (0..1 + self.rng.below(4))
            .filter(|_| !of_ty.is_empty())
            .map(|_| *self.rng.pick(&of_ty))
            .collect();
        let mut legal = OK;
        let bogus;
        if self.rng.chance(0.15) || vars.is_empty() {
            bogus = self.invalid_variable(ty);
            vars.push(&bogus);
            legal = ERR;
        }
        let vars: Vec<Variable> = vars.into_iter().cloned().collect();
        let refs: Vec<&Variable> = vars.iter().collect();
        let values = self.get_typed(ty, &refs, legal)?;
        if let (Some(values), Type::Real) = (values, ty) {
            for (v, bits) in refs.iter().zip(values) {
                let x = f64::from_bits(bits);
                if v.is_checked_output() && !x.is_finite() {
                    return Err(violation(
                        "OK implies finite outputs",
                        format!(
                            "{} (vr {}) = {} from fmi2GetReal -> OK",
                            v.name,
                            v.vr,
                            real_text(x)
                        ),
                    ));
                }
            }
        }
        Ok(())
    }

    /// A value reference the model description does not declare for `ty` (an unknown one,
    /// or one of a variable of another type).
    fn invalid_variable(&mut self, ty: Type) -> Variable {
        let md = &self.fmu.md;
        let declared = |vr: u32| md.variables.iter().any(|v| v.ty == ty && v.vr == vr);
        let other: Vec<u32> = md
            .variables
            .iter()
            .filter(|v| v.ty != ty)
            .map(|v| v.vr)
            .filter(|&vr| !declared(vr))
            .collect();
        let mut vr = match self.rng.below(3) {
            0 if !other.is_empty() => *self.rng.pick(&other),
            1 => u32::MAX,
            _ => md
                .variables
                .iter()
                .map(|v| v.vr)
                .max()
                .unwrap_or(0)
                .saturating_add(1 + self.rng.below(1000) as u32),
        };
        while declared(vr) {
            vr = vr.wrapping_add(1);
        }
        Variable {
            name: "(undeclared)".into(),
            vr,
            ty,
            causality: crate::md::Causality::Local,
            variability: crate::md::Variability::Continuous,
            min: None,
            max: None,
            start: None,
            keywords: Vec::new(),
        }
    }

    /// A value for `v`: at and beyond its declared range, non-finite, denormal, huge, or an
    /// ordinary one.
    fn value_for(&mut self, v: &Variable) -> Value {
        match v.ty {
            Type::Real => {
                let start = v
                    .start
                    .as_deref()
                    .and_then(|s| s.parse().ok())
                    .unwrap_or(1.0);
                let mut c = vec![
                    start,
                    start,
                    start * 1.5,
                    f64::NAN,
                    f64::from_bits(0x7ff0_0000_0000_0001),
                    f64::INFINITY,
                    f64::NEG_INFINITY,
                    5e-324,
                    -5e-324,
                    f64::MIN_POSITIVE,
                    0.0,
                    -0.0,
                    f64::MAX,
                    f64::MIN,
                    1e-308,
                    1e200,
                ];
                if let Some(m) = v.min {
                    c.extend([m, m.next_up(), m.next_down(), m - 1.0 - m.abs()]);
                }
                if let Some(m) = v.max {
                    c.extend([m, m.next_down(), m.next_up(), m + 1.0 + m.abs()]);
                }
                if let (Some(lo), Some(hi)) = (v.min, v.max) {
                    c.push(lo + self.rng.unit() * (hi - lo));
                }
                Value::Real(*self.rng.pick(&c))
            }
            Type::Integer | Type::Enumeration => {
                let start = v.start.as_deref().and_then(|s| s.parse().ok()).unwrap_or(1);
                let mut c = vec![start, start, 0, -1, 1, 2, i32::MIN, i32::MAX, 1_000_000];
                let clamp = |x: f64| x.clamp(i32::MIN as f64, i32::MAX as f64) as i32;
                if let Some(m) = v.min {
                    c.extend([clamp(m), clamp(m - 1.0)]);
                }
                if let Some(m) = v.max {
                    c.extend([clamp(m), clamp(m + 1.0)]);
                }
                Value::Integer(*self.rng.pick(&c))
            }
            Type::Boolean => Value::Boolean(*self.rng.pick(&[0, 1, 0, 1, 2, -1])),
            Type::String => {
                let mut c: Vec<Option<Vec<u8>>> = [
                    "venus",
                    "earth",
                    "custom",
                    "ambient",
                    "fixed",
                    "",
                    "%s%n%x",
                    "\u{e9}\u{1F600}",
                ]
                .iter()
                .map(|s| Some(s.as_bytes().to_vec()))
                .collect();
                // every keyword the description names, so new options are fuzzed too
                c.extend(v.keywords.iter().map(|k| Some(k.clone().into_bytes())));
                c.extend([
                    v.start.clone().map(String::into_bytes),
                    v.start.clone().map(String::into_bytes),
                    Some(vec![0xff, 0xfe, b'a']),
                    Some(vec![b'x'; 5000]),
                    None,
                ]);
                Value::String(self.rng.pick(&c).clone())
            }
        }
    }

    fn random_set(&mut self) -> R<()> {
        let ty = self.random_type();
        let md = &self.fmu.md;
        let pinned = |v: &Variable| self.pins.iter().any(|(p, _)| p.vr == v.vr && p.ty == v.ty);
        let phase = mirror::each(self.states).find_map(Self::phase_of);
        let of_ty: Vec<&Variable> = md
            .variables
            .iter()
            .filter(|v| v.ty == ty && !pinned(v))
            .collect();
        let settable: Vec<&Variable> = of_ty
            .iter()
            .copied()
            .filter(|v| phase.is_some_and(|p| v.settable(p)))
            .collect();
        let mut vars: Vec<Variable> = Vec::new();
        for _ in 0..1 + self.rng.below(3) {
            let pool = if !settable.is_empty() && self.rng.chance(0.9) {
                &settable
            } else {
                &of_ty
            };
            if !pool.is_empty() {
                vars.push((*self.rng.pick(pool)).clone());
            }
        }
        if vars.is_empty() || self.rng.chance(0.05) {
            vars.push(self.invalid_variable(ty));
        }
        let values: Vec<(Variable, Value)> = vars
            .into_iter()
            .map(|v| {
                let x = if v.name == "(undeclared)" {
                    self.value_for(&Variable { ty, ..v.clone() })
                } else {
                    self.value_for(&v)
                };
                (v, x)
            })
            .collect();
        let refs: Vec<(&Variable, Value)> = values.iter().map(|(v, x)| (v, x.clone())).collect();
        self.set(&refs)
    }

    /// `fmi2Set<ty>` of these (variable, value) pairs (one type); checks that a refused set
    /// changed nothing when the values can be read back.
    fn set(&mut self, values: &[(&Variable, Value)]) -> R<()> {
        let ty = values[0].0.ty;
        let md = &self.fmu.md;
        let legal = |s: States| -> Statuses {
            let Some(phase) = Self::phase_of(s) else {
                return ERR;
            };
            let mut acc = OK;
            for (v, x) in values {
                let declared = md.by_vr(v.ty, v.vr).is_some() && v.name != "(undeclared)";
                let a = if !declared || !v.settable(phase) {
                    ERR
                } else {
                    acceptance(v, x)
                };
                if a == ERR {
                    return ERR;
                }
                acc |= a;
            }
            acc
        };
        let expected = self.expect(Func::Set, legal);
        let readable: Vec<&Variable> = values
            .iter()
            .map(|(v, _)| *v)
            .filter(|v| md.by_vr(v.ty, v.vr).is_some() && v.name != "(undeclared)")
            .collect();
        let check_unchanged = expected & ERR != 0
            && readable.len() == values.len()
            && self.only(Func::Get.mask())
            && self.only(Func::Set.mask());
        let before = if check_unchanged {
            self.get_typed(ty, &readable, OK)?
        } else {
            None
        };
        let (lib, c) = (self.lib(), self.c);
        let vrs: Vec<u32> = values.iter().map(|(v, _)| v.vr).collect();
        let text = format!(
            "{}([{}], [{}])",
            match ty {
                Type::Real => "fmi2SetReal",
                Type::Integer | Type::Enumeration => "fmi2SetInteger",
                Type::Boolean => "fmi2SetBoolean",
                Type::String => "fmi2SetString",
            },
            values
                .iter()
                .map(|(v, _)| format!("vr {} {}", v.vr, v.name))
                .collect::<Vec<_>>()
                .join(", "),
            values
                .iter()
                .map(|(_, x)| x.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        );
        let reals: Vec<f64> = values
            .iter()
            .map(|(_, x)| if let Value::Real(r) = x { *r } else { 0.0 })
            .collect();
        let ints: Vec<i32> = values
            .iter()
            .map(|(_, x)| match x {
                Value::Integer(i) | Value::Boolean(i) => *i,
                _ => 0,
            })
            .collect();
        let owned: Vec<Option<Vec<u8>>> = values
            .iter()
            .map(|(_, x)| match x {
                Value::String(s) => s.clone().map(|mut b| {
                    b.push(0);
                    b
                }),
                _ => None,
            })
            .collect();
        let ptrs: Vec<*const c_char> = owned
            .iter()
            .map(|s| {
                s.as_ref()
                    .map_or(std::ptr::null(), |b| b.as_ptr() as *const c_char)
            })
            .collect();
        let s = self.call(text, expected, || {
            // SAFETY: `vrs` and the value array have `vrs.len()` elements; each string is
            // NUL-terminated (or NULL on purpose) and alive for the call.
            unsafe {
                match ty {
                    Type::Real => lib.fmi2SetReal(c, vrs.as_ptr(), vrs.len(), reals.as_ptr()),
                    Type::Integer | Type::Enumeration => {
                        lib.fmi2SetInteger(c, vrs.as_ptr(), vrs.len(), ints.as_ptr())
                    }
                    Type::Boolean => lib.fmi2SetBoolean(c, vrs.as_ptr(), vrs.len(), ints.as_ptr()),
                    Type::String => lib.fmi2SetString(c, vrs.as_ptr(), vrs.len(), ptrs.as_ptr()),
                }
            }
        })?;
        self.advance(Func::Set, s, |from| from);
        if s == 3 {
            if let Some(before) = before {
                if self.only(Func::Get.mask()) {
                    if let Some(after) = self.get_typed(ty, &readable, OK)? {
                        if after != before {
                            return Err(violation("a refused set changes nothing", format!("values of [{}] changed by a refused set: {before:x?} -> {after:x?}", names(&readable))));
                        }
                    }
                }
            }
        } else if s == 0 && self.only(mirror::INIT | mirror::STEP_COMPLETE) {
            self.check_outputs()?;
        }
        Ok(())
    }

    fn get_state(&mut self) -> R<Option<usize>> {
        let (lib, c) = (self.lib(), self.c);
        let capable = self.fmu.md.can_get_set_state;
        let expected = self.expect(Func::GetFmuState, |_| if capable { OK } else { ERR });
        let mut st: sys::fmi2FMUstate = std::ptr::null_mut();
        let s = self.call(
            format!("fmi2GetFMUstate(&s) -> s{}", self.next_id),
            expected,
            || {
                // SAFETY: `st` is a valid out-pointer, NULL: a new state.
                unsafe { lib.fmi2GetFMUstate(c, &mut st) }
            },
        )?;
        let states = self.states;
        self.advance(Func::GetFmuState, s, |from| from);
        if s != 0 || st.is_null() {
            return Ok(None);
        }
        let values = if self.only(Func::Get.mask()) && self.rng.chance(0.5) {
            self.snapshot()?
        } else {
            None
        };
        self.saved.push(Saved {
            id: self.next_id,
            ptr: st,
            states,
            time: self.time,
            values,
        });
        self.next_id += 1;
        Ok(Some(self.saved.len() - 1))
    }

    fn set_state(&mut self, i: usize) -> R<u32> {
        let (lib, c) = (self.lib(), self.c);
        let st = self.saved[i].ptr;
        // A state taken when the instance may have been in Error may be refused (§2.1.3 lets a
        // master restore a state taken "in non-erroneous state").
        let legal = if self.saved[i].states & mirror::ERROR != 0 {
            OK | ERR
        } else {
            OK
        };
        let expected = self.expect(Func::SetFmuState, |_| legal);
        let s = self.call(
            format!("fmi2SetFMUstate(s{})", self.saved[i].id),
            expected,
            || {
                // SAFETY: `st` is a live state of this instance.
                unsafe { lib.fmi2SetFMUstate(c, st) }
            },
        )?;
        let to = self.saved[i].states;
        self.advance(Func::SetFmuState, s, |_| to);
        if s == 0 {
            self.time = self.saved[i].time;
            if self.only(mirror::INIT | mirror::STEP_COMPLETE) {
                self.check_outputs()?;
            }
            if let Some(then) = self.saved[i].values.clone() {
                if self.only(Func::Get.mask()) {
                    if let Some(now) = self.snapshot()? {
                        if let Some(d) = first_difference(&then, &now) {
                            let id = self.saved[i].id;
                            return Err(violation("restore is bit-exact", format!("after fmi2SetFMUstate(s{id}): {d} differs from when s{id} was taken")));
                        }
                    }
                }
            }
        }
        Ok(s)
    }

    fn free_state(&mut self, saved: Saved) -> R<()> {
        let (lib, c) = (self.lib(), self.c);
        let expected = self.expect(Func::FreeFmuState, |_| OK);
        let mut st = saved.ptr;
        let s = self.call(
            format!("fmi2FreeFMUstate(&s{})", saved.id),
            expected,
            || {
                // SAFETY: `st` is a live state of this instance, freed once.
                unsafe { lib.fmi2FreeFMUstate(c, &mut st) }
            },
        )?;
        self.advance(Func::FreeFmuState, s, |from| from);
        Ok(())
    }

    /// Serialize a stored state (or a new one), maybe corrupt the bytes, deserialize.
    fn serialize_round_trip(&mut self) -> R<()> {
        if !self.fmu.md.can_serialize_state {
            return Ok(());
        }
        let i = match (
            self.saved.is_empty() || self.rng.chance(0.3),
            self.only(Func::GetFmuState.mask()),
        ) {
            (true, true) => match self.get_state()? {
                Some(i) => i,
                None => return Ok(()),
            },
            (true, false) if self.saved.is_empty() => return Ok(()),
            _ => self.rng.below(self.saved.len()),
        };
        let Some(bytes) = self.serialize(i)? else {
            return Ok(());
        };
        let (bytes, what, intact) = self.corrupt(bytes);
        let from = &self.saved[i];
        let (states, time) = (from.states, from.time);
        // Intact bytes of a state taken outside Error must be accepted.
        let strict = intact && states & mirror::ERROR == 0;
        if let Some(j) = self.deserialize(&bytes, &what, strict)? {
            if !intact {
                // A corrupted state the FMU accepted may claim any state of the machine.
                self.saved[j].states = mirror::ALIVE & !mirror::ERROR;
                self.saved[j].time = f64::NAN;
            } else {
                self.saved[j].states = states;
                self.saved[j].time = time;
                self.saved[j].values = self.saved[i].values.clone();
            }
        }
        Ok(())
    }

    fn serialize(&mut self, i: usize) -> R<Option<Vec<u8>>> {
        let (lib, c) = (self.lib(), self.c);
        let st = self.saved[i].ptr;
        let expected = self.expect(Func::SerializedSize, |_| OK);
        let mut size = 0usize;
        let s = self.call(
            format!("fmi2SerializedFMUstateSize(s{})", self.saved[i].id),
            expected,
            || {
                // SAFETY: `st` is a live state of this instance; `size` a valid out-pointer.
                unsafe { lib.fmi2SerializedFMUstateSize(c, st, &mut size) }
            },
        )?;
        self.advance(Func::SerializedSize, s, |from| from);
        if s != 0 {
            return Ok(None);
        }
        let short = self.rng.chance(0.1) && size > 0;
        let len = if short { size - 1 } else { size };
        let mut buf = vec![0u8; len];
        let expected = self.expect(Func::Serialize, |_| if short { ERR } else { OK });
        let s = self.call(
            format!(
                "fmi2SerializeFMUstate(s{}, buffer, {len}) [size {size}]",
                self.saved[i].id
            ),
            expected,
            || {
                // SAFETY: `buf` has `len` bytes.
                unsafe { lib.fmi2SerializeFMUstate(c, st, buf.as_mut_ptr() as *mut c_char, len) }
            },
        )?;
        self.advance(Func::Serialize, s, |from| from);
        Ok((s == 0).then_some(buf))
    }

    /// Maybe corrupt serialized bytes: (bytes, description, intact).
    fn corrupt(&mut self, mut b: Vec<u8>) -> (Vec<u8>, String, bool) {
        let n = b.len();
        match self.rng.below(8) {
            0 if n > 0 => {
                let k = self.rng.below(n);
                b.truncate(k);
                (b, format!("truncated to {k} of {n} bytes"), false)
            }
            1 if n > 0 => {
                let bit = self.rng.below(n * 8);
                b[bit / 8] ^= 1 << (bit % 8);
                (b, format!("bit {bit} flipped"), false)
            }
            2 => {
                b.extend((0..1 + self.rng.below(64)).map(|_| self.rng.next_u64() as u8));
                let what = format!("{} garbage bytes appended to {n}", b.len() - n);
                (b, what, false)
            }
            3 => {
                let len = self.rng.below(2 * n + 16);
                let r: Vec<u8> = (0..len).map(|_| self.rng.next_u64() as u8).collect();
                (r, format!("{len} random bytes"), false)
            }
            4 if n > 8 => {
                let k = self.rng.below(n - 8);
                b[k..k + 8].copy_from_slice(&f64::NAN.to_bits().to_le_bytes());
                (b, format!("a NaN written over bytes {k}..{}", k + 8), false)
            }
            _ => (b, "intact".into(), true),
        }
    }

    /// `strict`: the bytes must be accepted.
    fn deserialize(&mut self, bytes: &[u8], what: &str, strict: bool) -> R<Option<usize>> {
        let (lib, c) = (self.lib(), self.c);
        let expected = self.expect(Func::Deserialize, |_| if strict { OK } else { OK | ERR });
        let mut st: sys::fmi2FMUstate = std::ptr::null_mut();
        let s = self.call(
            format!(
                "fmi2DeSerializeFMUstate(bytes [{what}], {}, &s) -> s{}",
                bytes.len(),
                self.next_id
            ),
            expected,
            || {
                // SAFETY: `bytes` has the length passed; `st` is a valid out-pointer.
                unsafe {
                    lib.fmi2DeSerializeFMUstate(
                        c,
                        bytes.as_ptr() as *const c_char,
                        bytes.len(),
                        &mut st,
                    )
                }
            },
        )?;
        self.advance(Func::Deserialize, s, |from| from);
        if s != 0 || st.is_null() {
            return Ok(None);
        }
        self.saved.push(Saved {
            id: self.next_id,
            ptr: st,
            states: 0,
            time: 0.0,
            values: None,
        });
        self.next_id += 1;
        Ok(Some(self.saved.len() - 1))
    }

    /// Take a state, step, restore it (directly, through serialization, or after a reset),
    /// step the same: the two steps give bit-identical statuses and values.
    fn restore_probe(&mut self) -> R<()> {
        let Some(i) = self.get_state()? else {
            return Ok(());
        };
        let Some(before) = self.snapshot()? else {
            return Ok(());
        };
        let h = if self.rng.chance(0.8) {
            self.rng.log_uniform(1e-6, 10.0)
        } else {
            self.step_size()
        };
        let at = self.time;
        let first = self.do_step(at, h)?;
        let first_values = if self.only(Func::Get.mask()) {
            self.snapshot()?
        } else {
            None
        };
        let how = self.rng.below(3);
        let j = match how {
            1 if self.fmu.md.can_serialize_state => {
                let Some(bytes) = self.serialize(i)? else {
                    return Ok(());
                };
                let strict = self.saved[i].states & mirror::ERROR == 0;
                let Some(j) = self.deserialize(&bytes, "intact", strict)? else {
                    return Ok(());
                };
                self.saved[j].states = self.saved[i].states;
                self.saved[j].time = self.saved[i].time;
                self.saved[j].values = self.saved[i].values.clone();
                j
            }
            2 => {
                self.reset()?;
                if self.states != mirror::INSTANTIATED {
                    return Ok(());
                }
                // Set up differently from the instance the state came from: the state must
                // carry its own setup.
                if self.rng.chance(0.5) {
                    self.setup_experiment()?;
                    if self.states != mirror::INSTANTIATED {
                        return Ok(());
                    }
                }
                i
            }
            _ => i,
        };
        if self.set_state(j)? != 0 {
            return Ok(());
        }
        let how = ["directly", "through serialization", "after fmi2Reset"][how];
        let j = self.saved[j].id;
        let restored = self.snapshot()?;
        if let (b, Some(r)) = (&before, &restored) {
            if let Some(d) = first_difference(b, r) {
                return Err(violation(
                    "restore is bit-exact",
                    format!(
                        "after restoring s{j} {how}: {d} differs from when the state was taken"
                    ),
                ));
            }
        }
        let second = self.do_step(at, h)?;
        if first != second {
            return Err(violation("restore is bit-exact", format!("fmi2DoStep({}, {}) after restoring s{j} {how} -> {}, the same step before -> {}", real_text(at), real_text(h), mirror::status_name(second), mirror::status_name(first))));
        }
        let second_values = if self.only(Func::Get.mask()) {
            self.snapshot()?
        } else {
            None
        };
        if let (Some(a), Some(b)) = (&first_values, &second_values) {
            if let Some(d) = first_difference(a, b) {
                return Err(violation(
                    "restore is bit-exact",
                    format!("after restoring s{j} {how} and stepping again: {d}"),
                ));
            }
        }
        Ok(())
    }

    fn set_debug_logging(&mut self) -> R<()> {
        let (lib, c) = (self.lib(), self.c);
        let choice = self.rng.below(4);
        let (on, cats, legal): (bool, Vec<&CStr>, Statuses) = match choice {
            0 => (true, vec![], OK),
            1 => (false, vec![], OK),
            2 => (true, vec![c"logStatusError", c"logStatusDiscard"], OK),
            _ => (true, vec![c"noSuchCategory"], ERR),
        };
        let ptrs: Vec<*const c_char> = cats.iter().map(|s| s.as_ptr()).collect();
        let expected = self.expect(Func::SetDebugLogging, |_| legal);
        let text = format!("fmi2SetDebugLogging(loggingOn={on}, {:?})", cats);
        let s = self.call(text, expected, || {
            // SAFETY: `ptrs` holds `ptrs.len()` NUL-terminated strings.
            unsafe { lib.fmi2SetDebugLogging(c, on as i32, ptrs.len(), ptrs.as_ptr()) }
        })?;
        if s == 0 {
            self.discards_logged = on;
        }
        self.advance(Func::SetDebugLogging, s, |from| from);
        Ok(())
    }

    fn get_status(&mut self) -> R<()> {
        let (lib, c) = (self.lib(), self.c);
        let expected = self.expect(Func::GetStatus, |_| OK | DISCARD | ERR);
        let mut out = 0u32;
        let s = self.call("fmi2GetStatus(fmi2DoStepStatus)".into(), expected, || {
            // SAFETY: `out` is a valid out-pointer.
            unsafe { lib.fmi2GetStatus(c, sys::fmi2StatusKind_fmi2DoStepStatus, &mut out) }
        })?;
        self.advance(Func::GetStatus, s, |from| from);
        Ok(())
    }

    /// `fmi2SetRealInputDerivatives` of 1 or 2 variables (mostly Real inputs), order 0..=2,
    /// values ordinary or not finite.
    fn input_derivatives(&mut self) -> R<()> {
        let md = &self.fmu.md;
        let inputs: Vec<&Variable> = md
            .variables
            .iter()
            .filter(|v| v.ty == Type::Real && v.causality == crate::md::Causality::Input)
            .collect();
        let reals: Vec<&Variable> = md.variables.iter().filter(|v| v.ty == Type::Real).collect();
        let mut vars = Vec::new();
        for _ in 0..1 + self.rng.below(2) {
            let pool = if !inputs.is_empty() && self.rng.chance(0.85) {
                &inputs
            } else {
                &reals
            };
            if !pool.is_empty() {
                vars.push((*self.rng.pick(pool)).clone());
            }
        }
        if vars.is_empty() {
            return Ok(());
        }
        let orders: Vec<i32> = vars
            .iter()
            .map(|_| *self.rng.pick(&[1, 1, 1, 0, 2]))
            .collect();
        let values: Vec<f64> = vars
            .iter()
            .map(|_| {
                *self
                    .rng
                    .pick(&[0.0, 1.0, -250.5, 1e300, f64::NAN, f64::INFINITY])
            })
            .collect();
        let capable = md.can_interpolate_inputs;
        let each: Vec<Statuses> = vars
            .iter()
            .zip(&orders)
            .zip(&values)
            .map(|((v, &o), &x)| {
                let is_input = v.causality == crate::md::Causality::Input;
                match (capable && is_input, o, x.is_finite()) {
                    (false, _, _) | (_, 0, _) | (_, _, false) => ERR,
                    (true, 1, true) => OK,
                    // Second derivatives: the standard leaves their support to the FMU.
                    _ => OK | ERR,
                }
            })
            .collect();
        let legal = if each.contains(&ERR) {
            ERR
        } else {
            each.iter().fold(OK, |a, b| a | b)
        };
        let (lib, c) = (self.lib(), self.c);
        let expected = self.expect(Func::SetInputDerivatives, |_| legal);
        let vrs: Vec<u32> = vars.iter().map(|v| v.vr).collect();
        let text = format!(
            "fmi2SetRealInputDerivatives([{}], orders {orders:?}, [{}]) [canInterpolateInputs={capable}]",
            names(&vars.iter().collect::<Vec<_>>()),
            values.iter().map(|x| real_text(*x)).collect::<Vec<_>>().join(", ")
        );
        let s = self.call(text, expected, || {
            // SAFETY: the three arrays have `vrs.len()` elements.
            unsafe {
                lib.fmi2SetRealInputDerivatives(
                    c,
                    vrs.as_ptr(),
                    vrs.len(),
                    orders.as_ptr(),
                    values.as_ptr(),
                )
            }
        })?;
        self.advance(Func::SetInputDerivatives, s, |from| from);
        Ok(())
    }

    /// `fmi2GetRealOutputDerivatives` of one Real output, order 0..=2: fmi2OK exactly for an
    /// order in 1..=maxOutputDerivativeOrder, with a finite value.
    fn output_derivatives(&mut self) -> R<()> {
        let outs = self.checked_outputs();
        let Some(v) = outs.first().map(|_| *self.rng.pick(&outs)) else {
            return Ok(());
        };
        let order: i32 = *self.rng.pick(&[1, 1, 0, 2]);
        let max = self.fmu.md.max_output_derivative_order as i32;
        let legal = if (1..=max).contains(&order) && v.causality == crate::md::Causality::Output {
            OK
        } else {
            ERR
        };
        let (lib, c) = (self.lib(), self.c);
        let expected = self.expect(Func::GetOutputDerivatives, |_| legal);
        let mut out = f64::from_bits(0x7ff8_dead_beef_0002);
        let text = format!("fmi2GetRealOutputDerivatives([vr {} {}], [order {order}]) [maxOutputDerivativeOrder={max}]", v.vr, v.name);
        let s = self.call(text.clone(), expected | ERR, || {
            // SAFETY: one value reference, one order, one output.
            unsafe { lib.fmi2GetRealOutputDerivatives(c, &v.vr, 1, &order, &mut out) }
        })?;
        self.error_only_for_non_finite(&text, expected, s, &[out])?;
        self.advance(Func::GetOutputDerivatives, s, |from| from);
        if s == 0 && !out.is_finite() {
            return Err(violation(
                "OK implies finite outputs",
                format!(
                    "d^{order}{}/dt^{order} = {} from fmi2GetRealOutputDerivatives -> OK",
                    v.name,
                    real_text(out)
                ),
            ));
        }
        Ok(())
    }

    fn directional_derivative(&mut self) -> R<()> {
        let (lib, c) = (self.lib(), self.c);
        let md = &self.fmu.md;
        let outs: Vec<u32> = md
            .variables
            .iter()
            .filter(|v| v.is_checked_output())
            .map(|v| v.vr)
            .take(1)
            .collect();
        let ins: Vec<u32> = md
            .variables
            .iter()
            .filter(|v| v.ty == Type::Real && v.causality == crate::md::Causality::Input)
            .map(|v| v.vr)
            .take(1)
            .collect();
        let dv = vec![1.0; ins.len()];
        let mut out = vec![0.0; outs.len()];
        let expected = self.expect(Func::DirectionalDerivative, |_| ERR);
        let s = self.call(
            "fmi2GetDirectionalDerivative(…) [providesDirectionalDerivative=false]".into(),
            expected,
            || {
                // SAFETY: each array has the length passed with it.
                unsafe {
                    lib.fmi2GetDirectionalDerivative(
                        c,
                        outs.as_ptr(),
                        outs.len(),
                        ins.as_ptr(),
                        ins.len(),
                        dv.as_ptr(),
                        out.as_mut_ptr(),
                    )
                }
            },
        )?;
        self.advance(Func::DirectionalDerivative, s, |from| from);
        Ok(())
    }
}

/// A get in Initialization Mode computes the initial values from the parameters set so far,
/// which the model may refuse (fmi2Error with a message): legitimate for any get there.
fn in_init(s: States, legal: Statuses) -> Statuses {
    if s == mirror::INIT {
        legal | ERR
    } else {
        legal
    }
}

fn names(vars: &[&Variable]) -> String {
    vars.iter()
        .map(|v| format!("vr {} {}", v.vr, v.name))
        .collect::<Vec<_>>()
        .join(", ")
}

fn first_difference(a: &[(String, u64)], b: &[(String, u64)]) -> Option<String> {
    a.iter()
        .zip(b)
        .find(|(x, y)| x.1 != y.1)
        .map(|(x, y)| format!("{} (0x{:016x} vs 0x{:016x})", x.0, x.1, y.1))
}
