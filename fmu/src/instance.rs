//! The safe, generic implementation of every FMI 2.0 CS function. The `abi`
//! module only converts raw C arguments into the safe ones used here.

use crate::guid::guid;
use crate::log::{LogSink, Logger};
use crate::model::{EventUpdate, Model, ModelError, Setup, Severity, StepOutcome};
use crate::snapshot::{Experiment, FmuState, Held};
use crate::state::{check, mask, State};
use crate::status::Status;
use crate::store::Values;
use crate::variable::{Causality, VarType, Variability, Variable};
use std::collections::HashMap;
use std::os::raw::c_char;
use std::sync::atomic::{AtomicUsize, Ordering};

pub(crate) const MAGIC: u64 = 0x4145_4d5f_464d_5532; // "AEM_FMU2"

/// Relative tolerance for `currentCommunicationPoint == time` in `fmi2DoStep`.
pub const TIME_EPSILON: f64 = 100.0 * f64::EPSILON;

/// `fmi2StatusKind`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StatusKind {
    DoStepStatus,
    PendingStatus,
    LastSuccessfulTime,
    Terminated,
    Unknown(u32),
}

/// One FMU instance (the `fmi2Component`).
pub struct Instance<M: Model> {
    pub(crate) magic: u64,
    guid: String,
    setup: Setup,
    state: State,
    model: M,
    store: Values,
    log: Logger,
    time: f64,
    terminated: bool,
    last_successful_time: f64,
    last_step_status: Status,
    time_vr: Option<u32>,
    /// In Initialization Mode: a parameter or input was set since the model
    /// last computed the initial values (they are recomputed lazily, at the
    /// next `fmi2Get*` or at `fmi2ExitInitializationMode`).
    init_dirty: bool,
    /// Every FMU state handed out and not yet freed, by handle (the `fmi2FMUstate` value the
    /// master holds). The instance owns them: `fmi2FreeInstance` frees what the master did not.
    states: HashMap<usize, Held>,
    /// The Real outputs and calculated parameters (store position, variable): finite after
    /// every call that returns `fmi2OK`.
    checked: Vec<(usize, &'static Variable)>,
    /// Instantiated as `fmi2ModelExchange` (else Co-Simulation).
    model_exchange: bool,
    /// Model Exchange: what the model has evaluated at the current time, states and inputs
    /// ([`fresh`] bits; 0 after any change). Each is evaluated when asked for: a master's
    /// right-hand side needs the outputs and derivatives, its root function the indicators.
    me_fresh: u8,
    /// The table's continuous states, derivatives and event indicators (in table order),
    /// computed once.
    me_states: Vec<Option<&'static Variable>>,
    me_derivatives: Vec<&'static Variable>,
    me_indicators: Vec<&'static Variable>,
    /// Scratch for the model's derivatives and indicators (no allocation per evaluation).
    me_scratch: Vec<f64>,
}

/// What a Model Exchange evaluation covers (`Instance::me_fresh`).
mod fresh {
    /// The outputs and locals (the model's `write_outputs`).
    pub const OUTPUTS: u8 = 1;
    /// The derivative variables.
    pub const DERIVATIVES: u8 = 2;
    /// The event indicator variables.
    pub const INDICATORS: u8 = 4;
}

/// The next FMU-state handle: unique in the process, so that a handle of another instance (or
/// one freed already) is never taken for a live state of this one. Never 0 (NULL).
static NEXT_HANDLE: AtomicUsize = AtomicUsize::new(1);

fn new_handle() -> usize {
    // multiples of 16, like the addresses a master may expect of an opaque pointer
    NEXT_HANDLE.fetch_add(1, Ordering::Relaxed) << 4
}

/// `x` for a message, exactly (shortest round trip): in exponent form when it is tiny or huge
/// (5e-324, not 324 zeros), else plain (0.001, 7237).
pub(crate) fn num(x: f64) -> String {
    if x != 0.0 && x.is_finite() && !(1e-4..1e16).contains(&x.abs()) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// Why `x` is no value of `v` a master may set: not finite, or outside `min`/`max`.
fn range_error(v: &Variable, x: f64) -> Option<String> {
    if !x.is_finite() {
        return Some(format!("{} must be finite, got {x}", var_id(v)));
    }
    if v.min.is_some_and(|lo| x < lo) || v.max.is_some_and(|hi| x > hi) {
        return Some(format!(
            "{} = {} is outside [{}, {}]",
            var_id(v),
            num(x),
            v.min.map_or("-inf".into(), num),
            v.max.map_or("inf".into(), num)
        ));
    }
    None
}

/// The first parameter or input of `values` that `fmi2Set*` would refuse (range checks), as
/// a message.
fn invalid_setting(values: &Values) -> Option<String> {
    values.info().variables.iter().find_map(|v| {
        if !matches!(v.causality, Causality::Parameter | Causality::Input) {
            return None;
        }
        let (_, pos) = values.lookup(v.vr)?;
        match v.ty {
            VarType::Real => range_error(v, values.reals[pos]),
            VarType::Integer => range_error(v, values.integers[pos] as f64),
            VarType::Boolean | VarType::String => None,
        }
    })
}

/// The GUID of model type `M`, computed once per process (it hashes the whole description).
fn model_guid<M: Model>() -> String {
    use std::any::TypeId;
    use std::sync::Mutex;
    static CACHE: Mutex<Vec<(TypeId, String)>> = Mutex::new(Vec::new());
    let mut cache = CACHE.lock().unwrap_or_else(|e| e.into_inner());
    let key = TypeId::of::<M>();
    if let Some((_, g)) = cache.iter().find(|(k, _)| *k == key) {
        return g.clone();
    }
    let g = guid(M::info());
    cache.push((key, g.clone()));
    g
}

/// Describe a variable for error messages.
fn var_id(v: &Variable) -> String {
    format!("variable '{}' (vr={})", v.name, v.vr)
}

impl<M: Model> Instance<M> {
    /// `fmi2Instantiate`. On error the message says why (the caller logs it).
    pub(crate) fn new(
        instance_name: &str,
        co_simulation: bool,
        fmu_guid: Option<&str>,
        resource_location: Option<&str>,
        sink: Option<Box<dyn LogSink>>,
        logging_on: bool,
    ) -> Result<Self, String> {
        let info = M::info();
        if let Err(e) = info.validate() {
            return Err(format!("fmi2Instantiate: {e}"));
        }
        if !co_simulation && !info.is_model_exchange() {
            return Err(format!(
                "fmi2Instantiate: {} supports only fmi2CoSimulation, not fmi2ModelExchange (its description has no <ModelExchange>)",
                info.model_identifier
            ));
        }
        let g = model_guid::<M>();
        match fmu_guid {
            None => return Err("fmi2Instantiate: fmuGUID must not be NULL".into()),
            Some(x) if x != g => {
                return Err(format!(
                    "fmi2Instantiate: wrong GUID {x}, expected {g} (modelDescription.xml does not match the binary)"
                ))
            }
            _ => {}
        }
        if sink.is_none() {
            return Err("fmi2Instantiate: missing logger callback function".into());
        }
        let time_vr = info
            .variables
            .iter()
            .find(|v| v.causality == Causality::Independent)
            .map(|v| v.vr);
        let mut inst = Instance {
            magic: MAGIC,
            guid: g,
            setup: Setup {
                instance_name: instance_name.to_owned(),
                resource_location: resource_location.map(str::to_owned),
                start_time: 0.0,
                stop_time: None,
                tolerance: None,
            },
            state: State::Instantiated,
            model: M::new(),
            store: Values::new(info),
            log: Logger::new(sink, logging_on),
            time: 0.0,
            terminated: false,
            last_successful_time: 0.0,
            last_step_status: Status::Ok,
            time_vr,
            init_dirty: true,
            states: HashMap::new(),
            checked: Vec::new(),
            model_exchange: !co_simulation,
            me_fresh: 0,
            me_states: info.states(),
            me_derivatives: info.derivatives(),
            me_indicators: info.event_indicators(),
            me_scratch: Vec::new(),
        };
        inst.checked = info
            .variables
            .iter()
            .filter(|v| {
                v.ty == VarType::Real
                    && matches!(
                        v.causality,
                        Causality::Output | Causality::CalculatedParameter
                    )
            })
            .filter_map(|v| inst.store.lookup(v.vr).map(|(_, pos)| (pos, v)))
            .collect();
        inst.set_time(0.0);
        inst.log.event(&format!(
            "fmi2Instantiate: instance '{instance_name}' of {} created ({})",
            info.model_identifier,
            crate::BUILD_STAMP
        ));
        Ok(inst)
    }

    pub fn state(&self) -> State {
        self.state
    }
    pub fn time(&self) -> f64 {
        self.time
    }
    pub fn guid(&self) -> &str {
        &self.guid
    }
    pub fn last_error(&self) -> Option<&str> {
        self.log.last_error()
    }
    pub fn store(&self) -> &Values {
        &self.store
    }
    /// The number of FMU states handed out and not yet freed.
    pub fn live_fmu_states(&self) -> usize {
        self.states.len()
    }

    fn experiment(&self) -> Experiment {
        Experiment {
            start_time: self.setup.start_time,
            stop_time: self.setup.stop_time,
            tolerance: self.setup.tolerance,
        }
    }

    /// The first Real output or calculated parameter of `values` that is not finite, as a
    /// message.
    fn non_finite(&self, values: &Values) -> Option<String> {
        self.checked
            .iter()
            .find(|(pos, _)| !values.reals[*pos].is_finite())
            .map(|(pos, v)| format!("{} = {} is not finite", var_id(v), values.reals[*pos]))
    }

    /// `Err(fmi2Error)` with a log line if an output or calculated parameter in the store is
    /// not finite (the rule: a call that returns `fmi2OK` leaves every one finite).
    fn check_finite(&mut self, fname: &str) -> Result<(), Status> {
        match self.non_finite(&self.store) {
            None => Ok(()),
            Some(msg) => Err(self.error(&format!("{fname}: {msg}"))),
        }
    }

    fn set_time(&mut self, t: f64) {
        self.time = t;
        if let Some(vr) = self.time_vr {
            self.store.set_real(vr, t);
        }
    }

    /// Log an error and return `fmi2Error`.
    fn error(&mut self, msg: &str) -> Status {
        self.log.error(msg);
        Status::Error
    }

    fn check(&mut self, m: u32, fname: &str) -> Result<(), Status> {
        check(self.state, m, fname).map_err(|e| self.error(&e))
    }

    /// Apply a model error: log it, move to the error/fatal state and return
    /// the status. `Discard` outside of `fmi2DoStep` is treated as an error.
    fn model_error(&mut self, fname: &str, e: ModelError, discard_ok: bool) -> Status {
        let msg = format!("{fname}: {}", e.message);
        match e.severity {
            Severity::Discard if discard_ok => {
                self.log.discard(&msg);
                // a discard is not silent for the master either
                self.state = State::StepFailed;
                Status::Discard
            }
            Severity::Discard | Severity::Error => {
                self.log.error(&msg);
                self.state = State::Error;
                Status::Error
            }
            Severity::Fatal => {
                self.log.fatal(&msg);
                self.state = State::Fatal;
                Status::Fatal
            }
        }
    }

    /// Run `f` and turn a panic into `fmi2Error` + a log line; the instance
    /// goes to the error state (it must be reset or freed).
    pub fn guard(&mut self, fname: &str, f: impl FnOnce(&mut Self) -> Status) -> Status {
        match crate::quiet_panic::catching(|| f(self)) {
            Ok(s) => s,
            Err(why) => {
                let msg = format!("{fname}: panic in the model: {why}");
                self.log.error(&msg);
                self.state = State::Error;
                Status::Error
            }
        }
    }

    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Status {
        const F: &str = "fmi2SetDebugLogging";
        if let Err(s) = self.check(mask::SET_DEBUG_LOGGING, F) {
            return s;
        }
        match self.log.set_debug_logging(on, categories) {
            Ok(()) => Status::Ok,
            Err(e) => self.error(&format!("{F}: {e}")),
        }
    }

    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Status {
        const F: &str = "fmi2SetupExperiment";
        if let Err(s) = self.check(mask::SETUP_EXPERIMENT, F) {
            return s;
        }
        let e = Experiment {
            start_time,
            stop_time,
            tolerance,
        };
        if let Err(e) = e.check() {
            return self.error(&format!("{F}: {e}"));
        }
        self.setup.start_time = start_time;
        self.setup.stop_time = stop_time;
        self.setup.tolerance = tolerance;
        self.set_time(start_time);
        self.last_successful_time = start_time;
        Status::Ok
    }

    pub fn enter_initialization_mode(&mut self) -> Status {
        if let Err(s) = self.check(
            mask::ENTER_INITIALIZATION_MODE,
            "fmi2EnterInitializationMode",
        ) {
            return s;
        }
        self.state = State::InitializationMode;
        self.init_dirty = true;
        Status::Ok
    }

    pub fn exit_initialization_mode(&mut self) -> Status {
        const F: &str = "fmi2ExitInitializationMode";
        if let Err(s) = self.check(mask::EXIT_INITIALIZATION_MODE, F) {
            return s;
        }
        // The initial values already computed for an fmi2Get* in
        // Initialization Mode stand (bit-identical) unless something was set since.
        match self.initialize_if_dirty() {
            Ok(()) => {
                if let Some(msg) = self.non_finite(&self.store) {
                    // invalid initial values: as a model error
                    self.init_dirty = true;
                    return self.model_error(F, ModelError::error(msg), false);
                }
                // FMI 2.0.4 §3.2.3: a Model Exchange instance goes to Event Mode
                self.state = if self.model_exchange {
                    State::EventMode
                } else {
                    State::StepComplete
                };
                self.me_fresh = 0;
                self.last_successful_time = self.time;
                self.log
                    .event(&format!("{F}: initialized at t={}", self.time));
                Status::Ok
            }
            Err(e) => self.model_error(F, e, false),
        }
    }

    pub fn terminate(&mut self) -> Status {
        if let Err(s) = self.check(mask::TERMINATE, "fmi2Terminate") {
            return s;
        }
        self.state = State::Terminated;
        Status::Ok
    }

    pub fn reset(&mut self) -> Status {
        if let Err(s) = self.check(mask::RESET, "fmi2Reset") {
            return s;
        }
        self.model.reset();
        self.store.reset();
        self.setup.start_time = 0.0;
        self.setup.stop_time = None;
        self.setup.tolerance = None;
        self.state = State::Instantiated;
        self.terminated = false;
        self.last_successful_time = 0.0;
        self.last_step_status = Status::Ok;
        self.init_dirty = true;
        self.me_fresh = 0;
        self.set_time(0.0);
        Status::Ok
    }

    /// Resolve `vr` to a variable of type `ty`, or log why not.
    #[inline(always)]
    fn resolve(
        &mut self,
        fname: &str,
        vr: u32,
        ty: VarType,
    ) -> Result<(&'static Variable, usize), Status> {
        match self.store.lookup_typed(vr, ty) {
            Some(x) => Ok(x),
            None => Err(self.unresolved(fname, vr, ty)),
        }
    }

    /// Why `vr` is not a variable of type `ty`, logged.
    #[cold]
    #[inline(never)]
    fn unresolved(&mut self, fname: &str, vr: u32, ty: VarType) -> Status {
        match self.store.lookup(vr) {
            None => self.error(&format!("{fname}: unknown value reference {vr}")),
            // lookup_typed found it, so of another type
            Some((v, _)) => self.error(&format!(
                "{fname}: {} is of type {}, not {}",
                var_id(v),
                v.ty.as_str(),
                ty.as_str()
            )),
        }
    }

    /// In Initialization Mode, (re)compute every output, calculated parameter
    /// and local from the current parameters, start values and inputs if
    /// anything was set since the last computation: the model's own
    /// initialization, so the values equal those after
    /// `fmi2ExitInitializationMode`. An invalid value gives `fmi2Error` and a
    /// log line naming it; the instance stays in Initialization Mode, so a
    /// master may correct the value and ask again.
    fn compute_initial_values(&mut self, fname: &str) -> Result<(), Status> {
        if self.state != State::InitializationMode {
            return Ok(());
        }
        self.initialize_if_dirty().map_err(|e| {
            self.error(&format!(
                "{fname}: cannot compute the initial values: {}",
                e.message
            ))
        })?;
        self.check_finite(fname).inspect_err(|_| {
            // computed again (and refused again) until a master corrects the value
            self.init_dirty = true;
        })
    }

    /// The model's initialization, if a parameter or input was set since it last ran.
    fn initialize_if_dirty(&mut self) -> Result<(), ModelError> {
        if self.init_dirty {
            let setup = self.setup.clone();
            self.model
                .exit_initialization(&setup, &mut self.store, &mut self.log)?;
            self.init_dirty = false;
        }
        Ok(())
    }

    fn get_common<T: Copy>(
        &mut self,
        fname: &str,
        ty: VarType,
        vrs: &[u32],
        out: &mut [T],
        read: impl Fn(&Values, usize) -> T,
    ) -> Status {
        if let Err(s) = self.check(mask::GET, fname) {
            return s;
        }
        if let Err(s) = self.compute_initial_values(fname) {
            return s;
        }
        if self.in_me_mode() {
            // the outputs, and the derivatives or indicators if one of them is asked for
            let mut need = fresh::OUTPUTS;
            for vr in vrs {
                match self.resolve(fname, *vr, ty) {
                    Ok((v, _)) if v.derivative_of.is_some() => need |= fresh::DERIVATIVES,
                    Ok((v, _)) if v.event_indicator => need |= fresh::INDICATORS,
                    Ok(_) => {}
                    Err(s) => return s,
                }
            }
            if let Err(s) = self.me_refresh(fname, need) {
                return s;
            }
        }
        for (vr, o) in vrs.iter().zip(out.iter_mut()) {
            match self.resolve(fname, *vr, ty) {
                Ok((_, pos)) => *o = read(&self.store, pos),
                Err(s) => return s,
            }
        }
        Status::Ok
    }

    /// A value that is not finite (left by a failed call: the instance is then in the Error
    /// state, where gets stay allowed for diagnosis) is still written, but the call returns
    /// fmi2Error naming it: fmi2OK always means finite values.
    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Status {
        const F: &str = "fmi2GetReal";
        let st = self.get_common(F, VarType::Real, vrs, out, |s, p| s.reals[p]);
        if st != Status::Ok {
            return st;
        }
        self.refuse_non_finite(F, vrs, out, "")
    }

    /// `fmi2Error` naming the first of `values` that is not finite, else `fmi2OK`; `what`
    /// qualifies the name (e.g. "d/dt ").
    fn refuse_non_finite(
        &mut self,
        fname: &str,
        vrs: &[u32],
        values: &[f64],
        what: &str,
    ) -> Status {
        let Some((vr, x)) = vrs.iter().zip(values).find(|(_, x)| !x.is_finite()) else {
            return Status::Ok;
        };
        let name = match self.store.lookup(*vr) {
            Some((v, _)) => var_id(v),
            None => format!("vr={vr}"),
        };
        let why = if self.state == State::Error {
            " (the instance is in the Error state after a failed call: restore a state with fmi2SetFMUstate, or fmi2Reset)"
        } else {
            ""
        };
        self.error(&format!("{fname}: {what}{name} = {x} is not finite{why}"))
    }
    pub fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> Status {
        self.get_common("fmi2GetInteger", VarType::Integer, vrs, out, |s, p| {
            s.integers[p]
        })
    }
    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [i32]) -> Status {
        self.get_common("fmi2GetBoolean", VarType::Boolean, vrs, out, |s, p| {
            s.booleans[p] as i32
        })
    }
    /// The pointers stay valid until the string is set again or the instance
    /// is freed/reset.
    pub fn get_string(&mut self, vrs: &[u32], out: &mut [*const c_char]) -> Status {
        self.get_common("fmi2GetString", VarType::String, vrs, out, |s, p| {
            s.c_string(p).as_ptr()
        })
    }

    /// Check that `v` may be set now.
    fn settable(&mut self, fname: &str, v: &Variable) -> Result<(), Status> {
        let ok = match self.state {
            State::Instantiated | State::InitializationMode => v.settable_before_init(),
            State::StepComplete | State::EventMode => v.settable_after_init(),
            // §3.2.3: in Continuous-Time Mode only continuous inputs
            State::ContinuousTimeMode => {
                v.causality == Causality::Input && v.variability == Variability::Continuous
            }
            _ => false,
        };
        if ok {
            return Ok(());
        }
        let when = match self.state {
            State::Instantiated | State::InitializationMode => "before initialization is complete",
            State::ContinuousTimeMode => "in Continuous-Time Mode (only continuous inputs)",
            _ => "after initialization",
        };
        Err(self.error(&format!(
            "{fname}: {} with causality={} variability={} cannot be set {when}",
            var_id(v),
            v.causality.as_str(),
            v.variability.as_str()
        )))
    }

    fn check_range(&mut self, fname: &str, v: &Variable, x: f64) -> Result<(), Status> {
        match range_error(v, x) {
            None => Ok(()),
            Some(e) => Err(self.error(&format!("{fname}: {e}"))),
        }
    }

    /// Validate all values first, then write them all (a rejected call
    /// changes nothing), then tell the model in step mode.
    fn set_common<T: Copy>(
        &mut self,
        fname: &str,
        ty: VarType,
        vrs: &[u32],
        vals: &[T],
        as_f64: impl Fn(T) -> Option<f64>,
        write: impl Fn(&mut Values, usize, T),
    ) -> Status {
        if let Err(s) = self.check(mask::SET, fname) {
            return s;
        }
        for (vr, x) in vrs.iter().zip(vals) {
            let v = match self.resolve(fname, *vr, ty) {
                Ok((v, _)) => v,
                Err(s) => return s,
            };
            if let Err(s) = self.settable(fname, v) {
                return s;
            }
            if let Some(x) = as_f64(*x) {
                if let Err(s) = self.check_range(fname, v, x) {
                    return s;
                }
            }
        }
        if vrs.is_empty() {
            return Status::Ok;
        }
        let step_mode = self.state == State::StepComplete;
        // in step mode the model sees the values at once and may refuse them
        let kept = if step_mode {
            self.store.keep(vrs)
        } else {
            Vec::new()
        };
        for (vr, x) in vrs.iter().zip(vals) {
            if let Some((_, pos)) = self.store.lookup(*vr) {
                write(&mut self.store, pos, *x);
            }
        }
        if !step_mode {
            if self.in_me_mode() {
                // Model Exchange: the model reads the inputs at its next evaluation
                self.me_fresh = 0;
            } else {
                self.init_dirty = true;
            }
            return Status::Ok;
        }
        let refused = match self.model.on_set(vrs, &mut self.store, &mut self.log) {
            Err(e) => Some(e.message),
            Ok(()) => self.non_finite(&self.store),
        };
        let Some(why) = refused else {
            return Status::Ok;
        };
        // A refused set changes nothing: the previous values go back, and the model gets
        // them again (they were accepted before). The instance stays in Step Mode: FMI 2.0.4
        // §2.1.3 binds the master after fmi2Error (only fmi2SetFMUstate, fmi2Reset or
        // fmi2FreeInstance) without requiring the FMU to refuse more calls, and the instance
        // is intact.
        self.store.put_back(kept);
        if let Err(e) = self.model.on_set(vrs, &mut self.store, &mut self.log) {
            let msg = format!(
                "{why}; the previous values cannot be applied again: {}",
                e.message
            );
            return self.model_error(fname, ModelError::error(msg), false);
        }
        self.error(&format!("{fname}: {why} (the call changed nothing)"))
    }

    pub fn set_real(&mut self, vrs: &[u32], vals: &[f64]) -> Status {
        self.set_common("fmi2SetReal", VarType::Real, vrs, vals, Some, |s, p, x| {
            s.reals[p] = x
        })
    }
    pub fn set_integer(&mut self, vrs: &[u32], vals: &[i32]) -> Status {
        self.set_common(
            "fmi2SetInteger",
            VarType::Integer,
            vrs,
            vals,
            |x| Some(x as f64),
            |s, p, x| s.integers[p] = x,
        )
    }
    pub fn set_boolean(&mut self, vrs: &[u32], vals: &[i32]) -> Status {
        self.set_common(
            "fmi2SetBoolean",
            VarType::Boolean,
            vrs,
            vals,
            |_| None,
            |s, p, x| s.booleans[p] = x != 0,
        )
    }
    pub fn set_string(&mut self, vrs: &[u32], vals: &[&str]) -> Status {
        const F: &str = "fmi2SetString";
        if let Some(i) = vals.iter().position(|s| s.contains('\0')) {
            return self.error(&format!("{F}: value {i} contains a NUL byte"));
        }
        self.set_common(
            F,
            VarType::String,
            vrs,
            vals,
            |_| None,
            |s, p, x| s.strings[p] = std::ffi::CString::new(x).unwrap_or_default(),
        )
    }

    /// `fmi2SetRealInputDerivatives`: first derivatives of continuous Real
    /// inputs for the next `fmi2DoStep` (a model with
    /// `canInterpolateInputs`). Order 1 is used; a higher order is ignored
    /// with `fmi2Warning`. The derivatives hold until the end of the next
    /// `fmi2DoStep`, so a master that stops giving them gets held inputs.
    pub fn set_real_input_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        vals: &[f64],
    ) -> Status {
        const F: &str = "fmi2SetRealInputDerivatives";
        if !M::info().capabilities.can_interpolate_inputs {
            return self.unsupported(
                F,
                mask::SET_REAL_INPUT_DERIVATIVES,
                "canInterpolateInputs=\"false\"",
            );
        }
        if let Err(s) = self.check(mask::SET_REAL_INPUT_DERIVATIVES, F) {
            return s;
        }
        let mut ignored = Vec::new();
        let mut writes = Vec::with_capacity(vrs.len());
        for ((vr, order), x) in vrs.iter().zip(orders).zip(vals) {
            let (v, pos) = match self.resolve(F, *vr, VarType::Real) {
                Ok(r) => r,
                Err(s) => return s,
            };
            if v.causality != Causality::Input || v.variability != Variability::Continuous {
                return self.error(&format!(
                    "{F}: {} is not a continuous input (causality={}, variability={})",
                    var_id(v),
                    v.causality.as_str(),
                    v.variability.as_str()
                ));
            }
            if *order < 1 {
                return self.error(&format!(
                    "{F}: {}: derivative order must be >= 1, got {order}",
                    var_id(v)
                ));
            }
            if !x.is_finite() {
                return self.error(&format!(
                    "{F}: {}: derivative of order {order} must be finite, got {x}",
                    var_id(v)
                ));
            }
            if *order == 1 {
                writes.push((pos, *x));
            } else {
                ignored.push(format!("{} (order {order})", v.name));
            }
        }
        for (pos, x) in writes {
            self.store.derivatives[pos] = x;
        }
        if ignored.is_empty() {
            Status::Ok
        } else {
            self.log.warning(&format!(
                "{F}: only first derivatives are used; ignored {}",
                ignored.join(", ")
            ));
            Status::Warning
        }
    }

    /// `fmi2GetRealOutputDerivatives` of Real outputs, orders 1 ..=
    /// `maxOutputDerivativeOrder`, from the model.
    pub fn get_real_output_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        out: &mut [f64],
    ) -> Status {
        const F: &str = "fmi2GetRealOutputDerivatives";
        let max = M::info().capabilities.max_output_derivative_order;
        if max == 0 {
            return self.unsupported(
                F,
                mask::GET_REAL_OUTPUT_DERIVATIVES,
                "maxOutputDerivativeOrder=\"0\"",
            );
        }
        if let Err(s) = self.check(mask::GET_REAL_OUTPUT_DERIVATIVES, F) {
            return s;
        }
        for (vr, order) in vrs.iter().zip(orders) {
            let v = match self.resolve(F, *vr, VarType::Real) {
                Ok((v, _)) => v,
                Err(s) => return s,
            };
            if v.causality != Causality::Output {
                return self.error(&format!("{F}: {} is not an output", var_id(v)));
            }
            if *order < 1 || *order as i64 > max as i64 {
                return self.error(&format!(
                    "{F}: {}: derivative order {order} is outside 1..={max} (maxOutputDerivativeOrder)",
                    var_id(v)
                ));
            }
        }
        match self.model.output_derivatives(vrs, orders, &self.store, out) {
            Ok(()) => self.refuse_non_finite(F, vrs, out, "the derivative of "),
            Err(e) => {
                let msg = format!("{F}: {}", e.message);
                self.log.error(&msg);
                Status::Error
            }
        }
    }

    /// Report an unsupported call (directional/input/output derivatives).
    pub fn unsupported(&mut self, fname: &str, m: u32, why: &str) -> Status {
        if let Err(s) = self.check(m, fname) {
            return s;
        }
        self.error(&format!("{fname}: not supported: {why}"))
    }

    pub fn do_step(&mut self, t: f64, h: f64) -> Status {
        const F: &str = "fmi2DoStep";
        if self.terminated {
            return self.error(&format!(
                "{F}: the model terminated the simulation at t={}; no further steps are possible (call fmi2Terminate or fmi2Reset)",
                self.last_successful_time
            ));
        }
        if let Err(s) = self.check(mask::DO_STEP, F) {
            return s;
        }
        if !(h.is_finite() && h > 0.0) {
            return self.error(&format!(
                "{F}: communicationStepSize must be finite and > 0, got {h}"
            ));
        }
        let eps = TIME_EPSILON * (1.0 + self.time.abs());
        if !t.is_finite() || (t - self.time).abs() > eps {
            return self.error(&format!(
                "{F}: currentCommunicationPoint {t} does not match the FMU time {}",
                self.time
            ));
        }
        let mut result = self.model.do_step(t, h, &mut self.store, &mut self.log);
        self.store.clear_derivatives();
        if result.is_ok() {
            if let Some(msg) = self.non_finite(&self.store) {
                // the model's state is not trusted any more: the master may restore a state
                result = Err(ModelError::error(format!(
                    "the step [{t}, {}] left {msg}",
                    t + h
                )));
            }
        }
        let st = match result {
            Ok(StepOutcome::Complete) => {
                self.set_time(t + h);
                self.last_successful_time = self.time;
                Status::Ok
            }
            Ok(StepOutcome::Terminated {
                last_successful_time,
            }) => {
                let lst = if last_successful_time.is_finite() {
                    last_successful_time.clamp(t, t + h)
                } else {
                    t
                };
                self.set_time(lst);
                self.last_successful_time = lst;
                self.terminated = true;
                self.state = State::StepFailed;
                self.log.discard(&format!(
                    "{F}: the model terminated the simulation at t={lst}"
                ));
                Status::Discard
            }
            Err(e) => self.model_error(F, e, true),
        };
        self.last_step_status = st;
        st
    }

    pub fn cancel_step(&mut self) -> Status {
        const F: &str = "fmi2CancelStep";
        if let Err(s) = self.check(mask::CANCEL_STEP, F) {
            return s;
        }
        self.error(&format!("{F}: fmi2DoStep never returns fmi2Pending"))
    }

    fn status_check(&mut self, fname: &str) -> Result<(), Status> {
        self.check(mask::GET_STATUS, fname)
    }

    fn no_such_status(&mut self, fname: &str, kind: StatusKind) -> Status {
        match kind {
            StatusKind::Unknown(k) => self.error(&format!("{fname}: unknown fmi2StatusKind {k}")),
            _ => {
                let m = format!("{fname}: status kind {kind:?} is not available from this function (steps are never asynchronous)");
                self.log.discard(&m);
                Status::Discard
            }
        }
    }

    pub fn get_status(&mut self, kind: StatusKind, out: &mut Status) -> Status {
        const F: &str = "fmi2GetStatus";
        if let Err(s) = self.status_check(F) {
            return s;
        }
        match kind {
            StatusKind::DoStepStatus => {
                *out = self.last_step_status;
                Status::Ok
            }
            k => self.no_such_status(F, k),
        }
    }

    pub fn get_real_status(&mut self, kind: StatusKind, out: &mut f64) -> Status {
        const F: &str = "fmi2GetRealStatus";
        if let Err(s) = self.status_check(F) {
            return s;
        }
        match kind {
            StatusKind::LastSuccessfulTime => {
                *out = self.last_successful_time;
                Status::Ok
            }
            k => self.no_such_status(F, k),
        }
    }

    pub fn get_integer_status(&mut self, kind: StatusKind) -> Status {
        const F: &str = "fmi2GetIntegerStatus";
        if let Err(s) = self.status_check(F) {
            return s;
        }
        self.no_such_status(F, kind)
    }

    pub fn get_boolean_status(&mut self, kind: StatusKind, out: &mut bool) -> Status {
        const F: &str = "fmi2GetBooleanStatus";
        if let Err(s) = self.status_check(F) {
            return s;
        }
        match kind {
            StatusKind::Terminated => {
                *out = self.terminated;
                Status::Ok
            }
            k => self.no_such_status(F, k),
        }
    }

    pub fn get_string_status(&mut self, kind: StatusKind) -> Status {
        const F: &str = "fmi2GetStringStatus";
        if let Err(s) = self.status_check(F) {
            return s;
        }
        self.no_such_status(F, kind)
    }

    // ----- FMU state -----

    /// A snapshot of the instance now.
    fn snapshot(&mut self) -> FmuState {
        FmuState {
            guid: self.guid.clone(),
            state: self.state,
            time: self.time,
            terminated: self.terminated,
            last_successful_time: self.last_successful_time,
            experiment: self.experiment(),
            values: self.store.clone(),
            model: self.model.save_state(),
        }
    }

    /// The live FMU state `handle` of this instance, or a logged error.
    fn held(&mut self, fname: &str, handle: usize) -> Result<&mut Held, Status> {
        if !self.states.contains_key(&handle) {
            return Err(self.error(&format!(
                "{fname}: FMUstate {handle:#x} is not a live FMU state of this instance (freed already, or of another instance)"
            )));
        }
        Ok(self.states.get_mut(&handle).expect("checked"))
    }

    /// `fmi2GetFMUstate`: a new state (`into` None), or the live state `into` overwritten.
    /// Returns its handle.
    pub fn get_fmu_state(&mut self, into: Option<usize>) -> Result<usize, Status> {
        const F: &str = "fmi2GetFMUstate";
        self.check(mask::GET_FMU_STATE, F)?;
        if let Some(h) = into {
            self.held(F, h)?;
        }
        let state = self.snapshot();
        let h = into.unwrap_or_else(new_handle);
        self.states.insert(h, Held::new(state));
        Ok(h)
    }

    /// Why the state `s` is not one of this instance: another GUID, a parameter or input that
    /// `fmi2Set*` would refuse.
    fn foreign_state(&self, s: &FmuState) -> Option<String> {
        if s.guid != self.guid {
            return Some(format!(
                "the FMU state belongs to GUID {}, this instance is {}",
                s.guid, self.guid
            ));
        }
        let me_state = matches!(s.state, State::EventMode | State::ContinuousTimeMode);
        let cs_state = matches!(
            s.state,
            State::StepComplete | State::StepFailed | State::StepCanceled
        );
        if (me_state && !self.model_exchange) || (cs_state && self.model_exchange) {
            return Some(format!(
                "the FMU state is of a {} instance (state {:?}), this instance is {}",
                if me_state {
                    "Model Exchange"
                } else {
                    "Co-Simulation"
                },
                s.state,
                if self.model_exchange {
                    "Model Exchange"
                } else {
                    "Co-Simulation"
                }
            ));
        }
        invalid_setting(&s.values).map(|e| format!("the FMU state holds an invalid value: {e}"))
    }

    /// `fmi2SetFMUstate`. A state that is refused leaves the instance as it was.
    pub fn set_fmu_state(&mut self, handle: usize) -> Status {
        const F: &str = "fmi2SetFMUstate";
        if let Err(st) = self.check(mask::SET_FMU_STATE, F) {
            return st;
        }
        if let Err(st) = self.held(F, handle) {
            return st;
        }
        // taken out while the instance changes, and put back whatever happens
        let held = self.states.remove(&handle).expect("checked");
        let st = self.restore(F, &held.state);
        self.states.insert(handle, held);
        st
    }

    fn restore(&mut self, fname: &str, s: &FmuState) -> Status {
        // what fmi2OK leaves: valid parameters and inputs, finite outputs
        let invalid = self.foreign_state(s).or_else(|| {
            self.non_finite(&s.values)
                .map(|e| format!("the FMU state holds an output that is not finite: {e}"))
        });
        if let Some(e) = invalid {
            return self.error(&format!("{fname}: {e}"));
        }
        // the model validates before it changes anything
        if let Err(e) = self.model.restore_state(&s.model, &s.values) {
            return self.error(&format!("{fname}: {}", e.message));
        }
        self.store = s.values.clone();
        self.state = s.state;
        self.time = s.time;
        self.terminated = s.terminated;
        self.last_successful_time = s.last_successful_time;
        self.setup.start_time = s.experiment.start_time;
        self.setup.stop_time = s.experiment.stop_time;
        self.setup.tolerance = s.experiment.tolerance;
        self.init_dirty = true;
        self.me_fresh = 0;
        Status::Ok
    }

    /// `fmi2FreeFMUstate` of `handle` (None: NULL, nothing to do).
    pub fn free_fmu_state(&mut self, handle: Option<usize>) -> Status {
        const F: &str = "fmi2FreeFMUstate";
        if let Err(st) = self.check(mask::FREE_FMU_STATE, F) {
            return st;
        }
        let Some(h) = handle else {
            return Status::Ok;
        };
        if let Err(st) = self.held(F, h) {
            return st;
        }
        self.states.remove(&h);
        Status::Ok
    }

    /// `fmi2SerializedFMUstateSize`.
    pub fn serialized_fmu_state_size(&mut self, handle: usize) -> Result<usize, Status> {
        const F: &str = "fmi2SerializedFMUstateSize";
        self.check(mask::SERIALIZED_FMU_STATE_SIZE, F)?;
        Ok(self.held(F, handle)?.bytes().len())
    }

    /// `fmi2SerializeFMUstate` into `out` (the master's buffer of `size` bytes; None if NULL).
    pub fn serialize_fmu_state(
        &mut self,
        handle: usize,
        size: usize,
        out: Option<&mut [u8]>,
    ) -> Status {
        const F: &str = "fmi2SerializeFMUstate";
        if let Err(st) = self.check(mask::SERIALIZE_FMU_STATE, F) {
            return st;
        }
        let n = match self.held(F, handle) {
            Ok(h) => h.bytes().len(),
            Err(st) => return st,
        };
        if size < n {
            return self.error(&format!(
                "{F}: buffer of {size} bytes is too small, {n} bytes needed (see fmi2SerializedFMUstateSize)"
            ));
        }
        let Some(out) = out else {
            return self.error(&format!("{F}: argument serializedState must not be NULL"));
        };
        let bytes = self.held(F, handle).expect("checked").bytes();
        out[..n].copy_from_slice(bytes);
        Status::Ok
    }

    /// `fmi2DeSerializeFMUstate`: a new live state from `bytes`, validated like set values
    /// (ranges, then the model's own checks on a scratch model), or a logged error.
    pub fn deserialize_fmu_state(&mut self, bytes: &[u8]) -> Result<usize, Status> {
        const F: &str = "fmi2DeSerializeFMUstate";
        self.check(mask::DESERIALIZE_FMU_STATE, F)?;
        let s = FmuState::deserialize(bytes, M::info(), &self.guid)
            .map_err(|e| self.error(&format!("{F}: {e}")))?;
        if let Some(e) = self.foreign_state(&s) {
            return Err(self.error(&format!("{F}: {e}")));
        }
        if let Err(e) = M::new().restore_state(&s.model, &s.values) {
            return Err(self.error(&format!("{F}: {}", e.message)));
        }
        let h = new_handle();
        self.states.insert(h, Held::new(s));
        Ok(h)
    }

    // ----- Model Exchange (FMI 2.0.4 chapter 3) -----

    /// In Event Mode or Continuous-Time Mode (an initialized Model Exchange instance)?
    fn in_me_mode(&self) -> bool {
        matches!(self.state, State::EventMode | State::ContinuousTimeMode)
    }

    /// Instantiated as `fmi2ModelExchange`?
    pub fn is_model_exchange(&self) -> bool {
        self.model_exchange
    }

    /// `Err` with a log line unless the instance is a Model Exchange one in a state of `m`.
    fn check_me(&mut self, m: u32, fname: &str) -> Result<(), Status> {
        if !self.model_exchange {
            return Err(self.error(&format!(
                "{fname}: a Model Exchange function, but the instance was instantiated as fmi2CoSimulation"
            )));
        }
        self.check(m, fname)
    }

    /// `Err` with a log line unless `n` is the number of continuous states (or of event
    /// indicators, `what`).
    fn check_len(&mut self, fname: &str, arg: &str, n: usize, want: usize) -> Result<(), Status> {
        if n == want {
            Ok(())
        } else {
            Err(self.error(&format!(
                "{fname}: {arg} = {n}, but {} has {want}",
                M::info().model_identifier
            )))
        }
    }

    /// Run `f` on the model's Model Exchange interface (with the store, the logger and the
    /// time); a model without one, or an error of `f`, is `fmi2Error` with a log line (a fatal
    /// error makes the instance Fatal). The instance keeps its state otherwise: the model
    /// validates before it changes.
    fn with_me<R>(
        &mut self,
        fname: &str,
        f: impl FnOnce(
            &mut dyn crate::model::ModelExchange,
            &mut Values,
            &mut Logger,
            f64,
        ) -> Result<R, ModelError>,
    ) -> Result<R, Status> {
        let t = self.time;
        let r = match self.model.model_exchange() {
            None => Err(ModelError::error(format!(
                "{} declares continuous states but its model does not implement Model Exchange (or is not initialized)",
                M::info().model_identifier
            ))),
            Some(me) => f(me, &mut self.store, &mut self.log, t),
        };
        r.map_err(|e| match e.severity {
            Severity::Fatal => self.model_error(fname, e, false),
            _ => self.error(&format!("{fname}: {}", e.message)),
        })
    }

    /// Evaluate what `need` asks for ([`fresh`] bits) at the current time, states and inputs,
    /// unless the model has since nothing changed: the outputs (every Real output and
    /// calculated parameter must be finite), the derivatives or the event indicators into
    /// their variables (each must be finite).
    fn me_refresh(&mut self, fname: &str, need: u8) -> Result<(), Status> {
        let todo = need & !self.me_fresh;
        if todo == 0 {
            return Ok(());
        }
        if todo & fresh::OUTPUTS != 0 {
            self.with_me(fname, |me, store, _, t| me.write_outputs(t, store))?;
            self.check_finite(fname)?;
            self.me_fresh |= fresh::OUTPUTS;
        }
        for (bit, derivatives) in [(fresh::DERIVATIVES, true), (fresh::INDICATORS, false)] {
            if todo & bit == 0 {
                continue;
            }
            let vars = if derivatives {
                std::mem::take(&mut self.me_derivatives)
            } else {
                std::mem::take(&mut self.me_indicators)
            };
            let mut x = std::mem::take(&mut self.me_scratch);
            x.clear();
            x.resize(vars.len(), 0.0);
            let r = self.with_me(fname, |me, store, _, t| {
                if derivatives {
                    me.derivatives(t, store, &mut x)
                } else {
                    me.event_indicators(t, store, &mut x)
                }
            });
            let bad = vars.iter().zip(&x).find(|(_, xi)| !xi.is_finite());
            let r = match (r, bad) {
                (Err(s), _) => Err(Ok(s)),
                (Ok(()), Some((v, xi))) => Err(Err(format!(
                    "{fname}: at t={} the model gave {} = {xi}, which is not finite",
                    self.time,
                    var_id(v)
                ))),
                (Ok(()), None) => {
                    for (v, xi) in vars.iter().zip(&x) {
                        self.store.set_real(v.vr, *xi);
                    }
                    Ok(())
                }
            };
            if derivatives {
                self.me_derivatives = vars;
            } else {
                self.me_indicators = vars;
            }
            self.me_scratch = x;
            match r {
                Ok(()) => self.me_fresh |= bit,
                Err(Ok(s)) => return Err(s),
                Err(Err(msg)) => return Err(self.error(&msg)),
            }
        }
        Ok(())
    }

    /// `fmi2SetTime`.
    pub fn me_set_time(&mut self, t: f64) -> Status {
        const F: &str = "fmi2SetTime";
        if let Err(s) = self.check_me(mask::SET_TIME, F) {
            return s;
        }
        if !t.is_finite() {
            return self.error(&format!("{F}: time must be finite, got {t}"));
        }
        if t < self.setup.start_time {
            return self.error(&format!(
                "{F}: time {t} is before the start time {}",
                self.setup.start_time
            ));
        }
        if t != self.time {
            self.set_time(t);
            self.me_fresh = 0;
        }
        Status::Ok
    }

    /// `fmi2SetContinuousStates`: checked (length, finite, the state variables' ranges), then
    /// the model's own checks; a refused vector changes nothing.
    pub fn set_continuous_states(&mut self, x: &[f64]) -> Status {
        const F: &str = "fmi2SetContinuousStates";
        if let Err(s) = self.check_me(mask::SET_CONTINUOUS_STATES, F) {
            return s;
        }
        if let Err(s) = self.check_len(F, "nx", x.len(), self.me_states.len()) {
            return s;
        }
        for (i, (v, xi)) in self.me_states.iter().zip(x).enumerate() {
            let Some(v) = v else { continue };
            if !xi.is_finite() {
                return self.error(&format!(
                    "{F}: x[{i}] ({}) must be finite, got {xi}",
                    var_id(v)
                ));
            }
            if v.min.is_some_and(|lo| *xi < lo) || v.max.is_some_and(|hi| *xi > hi) {
                return self.error(&format!(
                    "{F}: x[{i}] ({}) = {xi} {} is outside its range [{}, {}]",
                    var_id(v),
                    v.unit.unwrap_or(""),
                    v.min.map_or("-inf".into(), |m| m.to_string()),
                    v.max.map_or("inf".into(), |m| m.to_string())
                ));
            }
        }
        if let Err(s) = self.with_me(F, |me, store, _, _| me.set_states(x, store)) {
            return s;
        }
        self.me_fresh = 0;
        Status::Ok
    }

    /// `fmi2GetContinuousStates`.
    pub fn get_continuous_states(&mut self, out: &mut [f64]) -> Status {
        const F: &str = "fmi2GetContinuousStates";
        if let Err(s) = self.check_me(mask::GET_CONTINUOUS_STATES, F) {
            return s;
        }
        let n = self.me_derivatives.len();
        if let Err(s) = self.check_len(F, "nx", out.len(), n) {
            return s;
        }
        if let Err(s) = self.compute_initial_values(F) {
            return s;
        }
        match self.with_me(F, |me, _, _, _| me.get_states(out)) {
            Ok(()) => Status::Ok,
            Err(s) => s,
        }
    }

    /// `fmi2GetDerivatives`: the model's right-hand side at the current time, states and inputs.
    pub fn get_derivatives(&mut self, out: &mut [f64]) -> Status {
        const F: &str = "fmi2GetDerivatives";
        if let Err(s) = self.check_me(mask::GET_DERIVATIVES, F) {
            return s;
        }
        if let Err(s) = self.check_len(F, "nx", out.len(), self.me_derivatives.len()) {
            return s;
        }
        if let Err(s) = self.me_refresh(F, fresh::DERIVATIVES) {
            return s;
        }
        for (o, v) in out.iter_mut().zip(&self.me_derivatives) {
            *o = self.store.real(v.vr);
        }
        Status::Ok
    }

    /// `fmi2GetEventIndicators`.
    pub fn get_event_indicators(&mut self, out: &mut [f64]) -> Status {
        const F: &str = "fmi2GetEventIndicators";
        if let Err(s) = self.check_me(mask::GET_EVENT_INDICATORS, F) {
            return s;
        }
        if let Err(s) = self.check_len(F, "ni", out.len(), self.me_indicators.len()) {
            return s;
        }
        if let Err(s) = self.compute_initial_values(F) {
            return s;
        }
        if let Err(s) = self.me_refresh(F, fresh::INDICATORS) {
            return s;
        }
        for (o, v) in out.iter_mut().zip(&self.me_indicators) {
            *o = self.store.real(v.vr);
        }
        Status::Ok
    }

    /// `fmi2GetNominalsOfContinuousStates`: the state variables' `nominal` (1 if none).
    pub fn get_nominals(&mut self, out: &mut [f64]) -> Status {
        const F: &str = "fmi2GetNominalsOfContinuousStates";
        if let Err(s) = self.check_me(mask::GET_NOMINALS_OF_CONTINUOUS_STATES, F) {
            return s;
        }
        if let Err(s) = self.check_len(F, "nx", out.len(), self.me_states.len()) {
            return s;
        }
        for (o, v) in out.iter_mut().zip(&self.me_states) {
            *o = v.and_then(|v| v.nominal).unwrap_or(1.0);
        }
        Status::Ok
    }

    /// `fmi2EnterEventMode`.
    pub fn enter_event_mode(&mut self) -> Status {
        if let Err(s) = self.check_me(mask::ENTER_EVENT_MODE, "fmi2EnterEventMode") {
            return s;
        }
        self.state = State::EventMode;
        Status::Ok
    }

    /// `fmi2NewDiscreteStates`: one event iteration of the model.
    pub fn new_discrete_states(&mut self) -> Result<EventUpdate, Status> {
        const F: &str = "fmi2NewDiscreteStates";
        self.check_me(mask::NEW_DISCRETE_STATES, F)?;
        if self.terminated {
            // the model ended the simulation: nothing changes any more
            return Ok(EventUpdate {
                terminate_simulation: true,
                ..EventUpdate::default()
            });
        }
        let update = self.with_me(F, |me, store, log, t| me.event_update(t, store, log))?;
        if let Some(te) = update.next_event_time {
            if !(te.is_finite() && te >= self.time) {
                return Err(self.error(&format!(
                    "{F}: the model's next event time {te} is not finite or before t={}",
                    self.time
                )));
            }
        }
        self.me_fresh = 0;
        if update.terminate_simulation {
            self.terminated = true;
            self.last_successful_time = self.time;
            self.log.event(&format!(
                "{F}: the model terminated the simulation at t={}",
                self.time
            ));
        }
        Ok(update)
    }

    /// `fmi2EnterContinuousTimeMode`.
    pub fn enter_continuous_time_mode(&mut self) -> Status {
        const F: &str = "fmi2EnterContinuousTimeMode";
        if let Err(s) = self.check_me(mask::ENTER_CONTINUOUS_TIME_MODE, F) {
            return s;
        }
        if self.terminated {
            return self.error(&format!(
                "{F}: the model terminated the simulation at t={}; call fmi2Terminate or fmi2Reset",
                self.last_successful_time
            ));
        }
        self.state = State::ContinuousTimeMode;
        Status::Ok
    }

    /// `fmi2CompletedIntegratorStep`: (enterEventMode, terminateSimulation), the model's
    /// [`crate::ModelExchange::completed_integrator_step`] at the accepted point.
    pub fn completed_integrator_step(&mut self) -> Result<(bool, bool), Status> {
        const F: &str = "fmi2CompletedIntegratorStep";
        self.check_me(mask::COMPLETED_INTEGRATOR_STEP, F)?;
        // the model sees the accepted point's outputs
        self.me_refresh(F, fresh::OUTPUTS)?;
        let enter = self.with_me(F, |me, store, log, t| {
            me.completed_integrator_step(t, store, log)
        })?;
        self.me_fresh = 0;
        self.last_successful_time = self.time;
        Ok((enter, false))
    }

    /// Log an error coming from argument checking in `abi`.
    pub fn arg_error(&mut self, msg: &str) -> Status {
        self.error(msg)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::variable::{BaseUnit, Capabilities, ModelInfo, UnitDef};

    static VARS: &[Variable] = &[
        Variable::real("time", 0).independent().unit("1"),
        Variable::real("y", 1).output().unit("1"),
    ];
    static INFO: ModelInfo = ModelInfo {
        model_name: "CsOnly",
        model_identifier: "CsOnly",
        description: "",
        author: "",
        version: "",
        copyright: "",
        license: "",
        units: &[UnitDef::new("1", BaseUnit::ONE)],
        types: &[],
        capabilities: Capabilities::NONE,
        variables: VARS,
        default_experiment: None,
    };

    /// A Co-Simulation-only model: no continuous states, no `model_exchange`.
    struct CsOnly;
    impl Model for CsOnly {
        fn info() -> &'static ModelInfo {
            &INFO
        }
        fn new() -> Self {
            CsOnly
        }
        fn exit_initialization(
            &mut self,
            _: &Setup,
            s: &mut Values,
            _: &mut Logger,
        ) -> Result<(), ModelError> {
            s.set_real(1, 1.0);
            Ok(())
        }
        fn do_step(
            &mut self,
            _: f64,
            _: f64,
            _: &mut Values,
            _: &mut Logger,
        ) -> Result<StepOutcome, ModelError> {
            Ok(StepOutcome::Complete)
        }
        fn save_state(&mut self) -> Vec<u8> {
            Vec::new()
        }
        fn restore_state(&mut self, _: &[u8], _: &Values) -> Result<(), ModelError> {
            Ok(())
        }
    }

    struct Null;
    impl LogSink for Null {
        fn emit(&self, _: Status, _: &str, _: &str) {}
    }

    #[test]
    fn a_co_simulation_only_model_refuses_model_exchange() {
        let g = model_guid::<CsOnly>();
        let sink = || Some(Box::new(Null) as Box<dyn LogSink>);
        let e = Instance::<CsOnly>::new("i", false, Some(&g), None, sink(), false)
            .err()
            .expect("refused");
        assert_eq!(
            e,
            "fmi2Instantiate: CsOnly supports only fmi2CoSimulation, not fmi2ModelExchange (its description has no <ModelExchange>)"
        );
        let mut cs = Instance::<CsOnly>::new("i", true, Some(&g), None, sink(), false).unwrap();
        assert_eq!(cs.setup_experiment(None, 0.0, None), Status::Ok);
        assert_eq!(cs.enter_initialization_mode(), Status::Ok);
        assert_eq!(cs.exit_initialization_mode(), Status::Ok);
        assert_eq!(cs.state(), State::StepComplete);
        assert_eq!(cs.me_set_time(1.0), Status::Error);
        assert_eq!(
            cs.last_error(),
            Some("fmi2SetTime: a Model Exchange function, but the instance was instantiated as fmi2CoSimulation")
        );
        assert_eq!(cs.get_derivatives(&mut []), Status::Error);
        assert_eq!(cs.do_step(0.0, 1.0), Status::Ok);
    }
}
