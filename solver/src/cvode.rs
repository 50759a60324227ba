//! Safe RAII wrapper around SUNDIALS CVODE (BDF, Newton iteration, dense direct linear solver).
//!
//! This module is the only place in the physics and solver crates that contains `unsafe`
//! (aem-model, aem-thermal and aem-power forbid it, and so does aem-solver without the `cvode`
//! feature). Every SUNDIALS object (context, vectors, matrix, linear solver, integrator memory)
//! is owned by [`Cvode`] and released in `Drop`, in reverse order of creation, with the
//! `SUNContext` freed last.
//!
//! The user's system lives in a pinned box whose address is handed to CVODE as `user_data`. The
//! right-hand side and root functions report [`RhsResult::Ok`], [`RhsResult::Recoverable`]
//! (CVODE retries with a smaller step) or [`RhsResult::Fatal`]. Panics inside the callbacks are
//! caught and turned into a fatal return: they never unwind through C frames.
//!
//! SUNDIALS error messages are captured through a custom error handler instead of being printed
//! to stderr, so that an FMU can forward them to its master's logger. CVODE's only warnings in
//! this configuration (the step size below the resolution of t, "t + h = t", which SUNDIALS'
//! logger would print to stdout; the inactive-roots warning is switched off) are switched off
//! in CVODE and detected by the wrapper itself after every call instead: they are queued for
//! [`Cvode::take_warnings`]. Nothing is written to stdout or stderr.
//!
//! Time is relative to the start: CVODE integrates in tau = t - t0 (t0 given to
//! [`Cvode::new`]), so a start at t0 = 1e17 s loses nothing of a 1 ms step (at 1e17 an f64
//! resolves only 16 s). The API takes and returns absolute times; the system sees
//! t0 + tau.

use std::ffi::{c_char, c_int, c_void, CStr};
use std::fmt;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::pin::Pin;
use std::ptr;

use sundials_sys as sys;

/// Result of a right-hand-side or root-function evaluation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RhsResult {
    /// The evaluation succeeded.
    Ok,
    /// The evaluation failed at this trial point; CVODE may retry with a smaller step.
    Recoverable,
    /// The evaluation failed irrecoverably; integration stops with an error.
    Fatal,
}

impl RhsResult {
    fn code(self) -> c_int {
        match self {
            RhsResult::Ok => 0,
            RhsResult::Recoverable => 1,
            RhsResult::Fatal => -1,
        }
    }
}

/// An ODE system y' = f(t, y) with optional root functions g(t, y).
pub trait OdeSystem {
    /// Evaluates the right-hand side into `ydot`.
    fn rhs(&mut self, t: f64, y: &[f64], ydot: &mut [f64]) -> RhsResult;

    /// Number of root functions (0 disables root finding).
    fn n_roots(&self) -> usize {
        0
    }

    /// Evaluates the root functions into `g` (length [`OdeSystem::n_roots`]).
    fn roots(&mut self, _t: f64, _y: &[f64], _g: &mut [f64]) -> RhsResult {
        RhsResult::Ok
    }
}

/// Integrator settings.
#[derive(Debug, Clone, PartialEq)]
pub struct CvodeOptions {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance, one per state component.
    pub atol: Vec<f64>,
    /// Maximum number of internal steps per call to CVODE (CVODE's default is 500).
    pub max_num_steps: i64,
    /// Maximum step size, or 0 for unlimited.
    pub max_step: f64,
    /// Direction of root crossings to report, one per root function: -1 decreasing, +1
    /// increasing, 0 both. Empty means both directions for every root.
    pub root_directions: Vec<i32>,
}

impl CvodeOptions {
    /// Options with the given relative tolerance and a scalar absolute tolerance for `n` states.
    pub fn new(n: usize, rtol: f64, atol: f64) -> Self {
        Self {
            rtol,
            atol: vec![atol; n],
            max_num_steps: 100_000,
            max_step: 0.0,
            root_directions: Vec::new(),
        }
    }
}

/// An error reported by CVODE or by this wrapper.
#[derive(Debug, Clone, PartialEq)]
pub struct CvodeError {
    /// The CVODE function that failed.
    pub function: &'static str,
    /// CVODE's return flag (negative), or 0 for wrapper errors.
    pub flag: i32,
    /// CVODE's flag name and the message captured from its error handler.
    pub message: String,
}

impl fmt::Display for CvodeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} failed (flag {}): {}",
            self.function, self.flag, self.message
        )
    }
}

impl std::error::Error for CvodeError {}

/// What one call to [`Cvode::step`] or [`Cvode::advance`] ended on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepEvent {
    /// An internal step (one-step mode) or the requested output time (normal mode) was reached.
    Step(f64),
    /// A root was located at this time; see [`Cvode::root_info`].
    Root(f64),
    /// The stop time set by [`Cvode::set_stop_time`] was reached.
    StopTime(f64),
}

impl StepEvent {
    /// The time the integrator returned at.
    pub fn time(self) -> f64 {
        match self {
            StepEvent::Step(t) | StepEvent::Root(t) | StepEvent::StopTime(t) => t,
        }
    }
}

/// Cumulative integrator statistics.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct SolverStats {
    pub steps: i64,
    pub rhs_evals: i64,
    pub lin_setups: i64,
    pub err_test_fails: i64,
    pub nonlin_iters: i64,
    pub nonlin_conv_fails: i64,
    pub root_evals: i64,
}

impl std::ops::Add for SolverStats {
    type Output = SolverStats;
    fn add(self, o: SolverStats) -> SolverStats {
        SolverStats {
            steps: self.steps + o.steps,
            rhs_evals: self.rhs_evals + o.rhs_evals,
            lin_setups: self.lin_setups + o.lin_setups,
            err_test_fails: self.err_test_fails + o.err_test_fails,
            nonlin_iters: self.nonlin_iters + o.nonlin_iters,
            nonlin_conv_fails: self.nonlin_conv_fails + o.nonlin_conv_fails,
            root_evals: self.root_evals + o.root_evals,
        }
    }
}

/// The data CVODE's callbacks see: the system and the last error message.
struct UserData<S> {
    system: S,
    n: usize,
    n_roots: usize,
    /// The start time: CVODE's time is t - origin.
    origin: f64,
    last_error: String,
}

/// At most this many "t + h = t" warnings per integrator (CVODE's own default, mxhnil).
const MAX_HNIL_WARNINGS: u32 = 10;

/// A CVODE integrator that owns its system `S`.
pub struct Cvode<S: OdeSystem> {
    ctx: sys::SUNContext,
    y: sys::N_Vector,
    atol: sys::N_Vector,
    /// Output vector of [`Cvode::dky`], allocated once.
    dky_v: sys::N_Vector,
    mat: sys::SUNMatrix,
    ls: sys::SUNLinearSolver,
    mem: *mut c_void,
    data: Pin<Box<UserData<S>>>,
    roots_found: Vec<c_int>,
    /// The absolute time of the last value returned (origin + tau).
    t: f64,
    /// CVODE's time of the last value returned (t - origin, exact).
    tau: f64,
    opts: CvodeOptions,
    /// Warnings not yet taken by [`Cvode::take_warnings`].
    warnings: Vec<String>,
    hnil_warnings: u32,
}

// SAFETY: every SUNDIALS object is owned exclusively by this value, and SUNDIALS keeps no
// global mutable state for serial vectors and dense solvers; moving the owner to another
// thread moves all of it. `S: Send` keeps the system itself sendable.
unsafe impl<S: OdeSystem + Send> Send for Cvode<S> {}

fn flag_name(flag: c_int) -> String {
    // SAFETY: CVodeGetReturnFlagName returns a malloc'ed, NUL-terminated string (or NULL).
    unsafe {
        let p = sys::CVodeGetReturnFlagName(flag as std::ffi::c_long);
        if p.is_null() {
            return format!("flag {flag}");
        }
        let s = CStr::from_ptr(p).to_string_lossy().into_owned();
        libc_free(p as *mut c_void);
        s
    }
}

extern "C" {
    #[link_name = "free"]
    fn libc_free(p: *mut c_void);
}

unsafe extern "C" fn rhs_trampoline<S: OdeSystem>(
    t: f64,
    y: sys::N_Vector,
    ydot: sys::N_Vector,
    user_data: *mut c_void,
) -> c_int {
    // SAFETY: user_data is the pinned UserData<S> installed by Cvode::new; y and ydot are
    // serial vectors of length n created by SUNDIALS for this integrator.
    let (data, ys, yd) = unsafe {
        let data = &mut *(user_data as *mut UserData<S>);
        let n = data.n;
        let ys = std::slice::from_raw_parts(sys::N_VGetArrayPointer(y), n);
        let yd = std::slice::from_raw_parts_mut(sys::N_VGetArrayPointer(ydot), n);
        (data, ys, yd)
    };
    let t = data.origin + t;
    match catch_unwind(AssertUnwindSafe(|| data.system.rhs(t, ys, yd))) {
        Ok(r) => r.code(),
        Err(_) => {
            data.last_error = format!("panic in the right-hand side at t = {t}");
            -1
        }
    }
}

unsafe extern "C" fn root_trampoline<S: OdeSystem>(
    t: f64,
    y: sys::N_Vector,
    g: *mut f64,
    user_data: *mut c_void,
) -> c_int {
    // SAFETY: as in rhs_trampoline; g has n_roots entries (the count given to CVodeRootInit).
    let (data, ys, gs) = unsafe {
        let data = &mut *(user_data as *mut UserData<S>);
        let ys = std::slice::from_raw_parts(sys::N_VGetArrayPointer(y), data.n);
        let gs = std::slice::from_raw_parts_mut(g, data.n_roots);
        (data, ys, gs)
    };
    let t = data.origin + t;
    match catch_unwind(AssertUnwindSafe(|| data.system.roots(t, ys, gs))) {
        Ok(RhsResult::Ok) => 0,
        Ok(_) => -1,
        Err(_) => {
            data.last_error = format!("panic in the root function at t = {t}");
            -1
        }
    }
}

unsafe extern "C" fn error_handler<S>(
    _line: c_int,
    func: *const c_char,
    _file: *const c_char,
    msg: *const c_char,
    _err_code: sys::SUNErrCode,
    err_user_data: *mut c_void,
    _ctx: sys::SUNContext,
) {
    // SAFETY: err_user_data is the pinned UserData<S>; func and msg are NUL-terminated C strings
    // owned by SUNDIALS for the duration of the call (either may be NULL, checked here).
    let (data, f, m) = unsafe {
        let data = &mut *(err_user_data as *mut UserData<S>);
        let f = if func.is_null() {
            ""
        } else {
            CStr::from_ptr(func).to_str().unwrap_or("")
        };
        let m = if msg.is_null() {
            ""
        } else {
            CStr::from_ptr(msg).to_str().unwrap_or("")
        };
        (data, f, m)
    };
    data.last_error = format!("{f}: {m}");
}

impl<S: OdeSystem> Cvode<S> {
    /// Creates an integrator for `system` starting at (t0, y0).
    pub fn new(system: S, t0: f64, y0: &[f64], opts: &CvodeOptions) -> Result<Self, CvodeError> {
        let n = y0.len();
        if n == 0 {
            return Err(wrapper_error("Cvode::new", "the state vector is empty"));
        }
        if opts.atol.len() != n {
            return Err(wrapper_error(
                "Cvode::new",
                &format!("atol has {} entries for {} states", opts.atol.len(), n),
            ));
        }
        if !(opts.rtol.is_finite() && opts.rtol > 0.0)
            || opts.atol.iter().any(|a| !(a.is_finite() && *a > 0.0))
        {
            return Err(wrapper_error(
                "Cvode::new",
                "tolerances must be finite and positive",
            ));
        }
        if !t0.is_finite() || y0.iter().any(|v| !v.is_finite()) {
            return Err(wrapper_error(
                "Cvode::new",
                "initial time and state must be finite",
            ));
        }
        let n_roots = system.n_roots();
        if !opts.root_directions.is_empty() && opts.root_directions.len() != n_roots {
            return Err(wrapper_error(
                "Cvode::new",
                "root_directions must have one entry per root",
            ));
        }
        let data = Box::pin(UserData {
            system,
            n,
            n_roots,
            origin: t0,
            last_error: String::new(),
        });
        let mut me = Cvode {
            ctx: ptr::null_mut(),
            y: ptr::null_mut(),
            atol: ptr::null_mut(),
            dky_v: ptr::null_mut(),
            mat: ptr::null_mut(),
            ls: ptr::null_mut(),
            mem: ptr::null_mut(),
            data,
            roots_found: vec![0; n_roots],
            t: t0,
            tau: 0.0,
            opts: opts.clone(),
            warnings: Vec::new(),
            hnil_warnings: 0,
        };
        me.build(t0, y0)?;
        Ok(me)
    }

    /// Frees every SUNDIALS object and builds them anew at (t0, y0): unlike [`Cvode::reinit`],
    /// no history of earlier steps survives, so the continuation is identical to that of a new
    /// integrator created at (t0, y0) with the same system.
    pub fn recreate(&mut self, t0: f64, y0: &[f64]) -> Result<(), CvodeError> {
        if y0.len() != self.data.n || !t0.is_finite() || y0.iter().any(|v| !v.is_finite()) {
            return Err(wrapper_error(
                "Cvode::recreate",
                "state has the wrong length or is not finite",
            ));
        }
        self.free_sundials();
        self.t = t0;
        self.tau = t0 - self.data.origin;
        self.build(t0, y0)
    }

    fn build(&mut self, t0: f64, y0: &[f64]) -> Result<(), CvodeError> {
        let tau0 = t0 - self.data.origin;
        let n = self.data.n;
        let n_roots = self.data.n_roots;
        let opts = self.opts.clone();
        let me = self;
        // SAFETY: each SUNDIALS object is created once, checked for NULL and stored in `me`, whose
        // Drop (or free_sundials) releases whatever was created even if a later step fails.
        unsafe {
            let mut ctx: sys::SUNContext = ptr::null_mut();
            if sys::SUNContext_Create(sys::SUN_COMM_NULL, &mut ctx) != 0 || ctx.is_null() {
                return Err(wrapper_error(
                    "SUNContext_Create",
                    "could not create a SUNDIALS context",
                ));
            }
            me.ctx = ctx;
            let ud = me.user_data_ptr();
            sys::SUNContext_ClearErrHandlers(ctx);
            sys::SUNContext_PushErrHandler(ctx, Some(error_handler::<S>), ud);

            me.y = sys::N_VNew_Serial(n as sys::sunindextype, ctx);
            me.atol = sys::N_VNew_Serial(n as sys::sunindextype, ctx);
            me.dky_v = sys::N_VNew_Serial(n as sys::sunindextype, ctx);
            if me.y.is_null() || me.atol.is_null() || me.dky_v.is_null() {
                return Err(wrapper_error("N_VNew_Serial", "out of memory"));
            }
            me.y_slice_mut().copy_from_slice(y0);
            std::slice::from_raw_parts_mut(sys::N_VGetArrayPointer(me.atol), n)
                .copy_from_slice(&opts.atol);

            me.mem = sys::CVodeCreate(sys::CV_BDF, ctx);
            if me.mem.is_null() {
                return Err(wrapper_error("CVodeCreate", "out of memory"));
            }
            me.check(
                "CVodeInit",
                sys::CVodeInit(me.mem, Some(rhs_trampoline::<S>), tau0, me.y),
            )?;
            // No "t + h = t" warnings from CVODE (its logger prints them to stdout): the
            // wrapper detects the condition itself (see `solve`).
            me.check(
                "CVodeSetMaxHnilWarns",
                sys::CVodeSetMaxHnilWarns(me.mem, -1),
            )?;
            me.check(
                "CVodeSVtolerances",
                sys::CVodeSVtolerances(me.mem, opts.rtol, me.atol),
            )?;
            me.check("CVodeSetUserData", sys::CVodeSetUserData(me.mem, ud))?;
            me.mat = sys::SUNDenseMatrix(n as sys::sunindextype, n as sys::sunindextype, ctx);
            if me.mat.is_null() {
                return Err(wrapper_error("SUNDenseMatrix", "out of memory"));
            }
            me.ls = sys::SUNLinSol_Dense(me.y, me.mat, ctx);
            if me.ls.is_null() {
                return Err(wrapper_error("SUNLinSol_Dense", "out of memory"));
            }
            me.check(
                "CVodeSetLinearSolver",
                sys::CVodeSetLinearSolver(me.mem, me.ls, me.mat),
            )?;
            me.check(
                "CVodeSetMaxNumSteps",
                sys::CVodeSetMaxNumSteps(me.mem, opts.max_num_steps as _),
            )?;
            if opts.max_step > 0.0 {
                me.check(
                    "CVodeSetMaxStep",
                    sys::CVodeSetMaxStep(me.mem, opts.max_step),
                )?;
            }
            if n_roots > 0 {
                me.check(
                    "CVodeRootInit",
                    sys::CVodeRootInit(me.mem, n_roots as c_int, Some(root_trampoline::<S>)),
                )?;
                if !opts.root_directions.is_empty() {
                    let mut dirs: Vec<c_int> =
                        opts.root_directions.iter().map(|&d| d as c_int).collect();
                    me.check(
                        "CVodeSetRootDirection",
                        sys::CVodeSetRootDirection(me.mem, dirs.as_mut_ptr()),
                    )?;
                }
                me.check(
                    "CVodeSetNoInactiveRootWarn",
                    sys::CVodeSetNoInactiveRootWarn(me.mem),
                )?;
            }
        }
        Ok(())
    }

    fn user_data_ptr(&mut self) -> *mut c_void {
        // SAFETY: the pointer is only handed to CVODE; the UserData never moves (pinned box).
        unsafe { self.data.as_mut().get_unchecked_mut() as *mut UserData<S> as *mut c_void }
    }

    fn y_slice_mut(&mut self) -> &mut [f64] {
        // SAFETY: self.y is a live serial vector of length n owned by self.
        unsafe { std::slice::from_raw_parts_mut(sys::N_VGetArrayPointer(self.y), self.data.n) }
    }

    fn check(&mut self, function: &'static str, flag: c_int) -> Result<c_int, CvodeError> {
        if flag < 0 {
            let captured = std::mem::take(&mut self.data_mut().last_error);
            let message = if captured.is_empty() {
                flag_name(flag)
            } else {
                format!("{}: {}", flag_name(flag), captured)
            };
            Err(CvodeError {
                function,
                flag,
                message,
            })
        } else {
            Ok(flag)
        }
    }

    fn data_mut(&mut self) -> &mut UserData<S> {
        // SAFETY: UserData is Unpin-agnostic data; we never move it out of the box.
        unsafe { self.data.as_mut().get_unchecked_mut() }
    }

    /// Number of state components.
    pub fn len(&self) -> usize {
        self.data.n
    }

    /// Always false: an integrator has at least one state.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The system.
    pub fn system(&self) -> &S {
        &self.data.system
    }

    /// The system, mutably. Changing its equations discontinuously requires [`Cvode::reinit`].
    pub fn system_mut(&mut self) -> &mut S {
        &mut self.data_mut().system
    }

    /// Time of the last value returned by the integrator.
    pub fn time(&self) -> f64 {
        self.t
    }

    /// Whether the integrator has reached `t` (compared in time since the start, exactly:
    /// far from 0 the absolute [`Cvode::time`] is rounded).
    pub fn reached(&self, t: f64) -> bool {
        self.tau >= t - self.data.origin
    }

    /// Whether the integrator is exactly at `t` (in time since the start).
    pub fn is_at(&self, t: f64) -> bool {
        self.tau == t - self.data.origin
    }

    /// State at [`Cvode::time`].
    pub fn state(&self) -> &[f64] {
        // SAFETY: self.y is a live serial vector of length n owned by self; CVODE writes it only
        // during calls that take &mut self.
        unsafe { std::slice::from_raw_parts(sys::N_VGetArrayPointer(self.y), self.data.n) }
    }

    /// Sets a time CVODE must not step past. Cleared with [`Cvode::clear_stop_time`].
    pub fn set_stop_time(&mut self, t_stop: f64) -> Result<(), CvodeError> {
        // SAFETY: mem is live.
        let flag = unsafe { sys::CVodeSetStopTime(self.mem, t_stop - self.data.origin) };
        self.check("CVodeSetStopTime", flag).map(|_| ())
    }

    /// Removes the stop time.
    pub fn clear_stop_time(&mut self) -> Result<(), CvodeError> {
        // SAFETY: mem is live.
        let flag = unsafe { sys::CVodeClearStopTime(self.mem) };
        self.check("CVodeClearStopTime", flag).map(|_| ())
    }

    fn solve(
        &mut self,
        tout: f64,
        task: c_int,
        function: &'static str,
    ) -> Result<StepEvent, CvodeError> {
        let mut tret = self.tau;
        let origin = self.data.origin;
        // SAFETY: mem and y are live; CVode writes the new state into y.
        let flag = unsafe { sys::CVode(self.mem, tout - origin, self.y, &mut tret, task) };
        self.note_tiny_step();
        let flag = self.check(function, flag)?;
        self.tau = tret;
        self.t = origin + tret;
        let tret = self.t;
        Ok(match flag {
            f if f == sys::CV_ROOT_RETURN => {
                // SAFETY: roots_found has n_roots entries, as CVodeGetRootInfo requires.
                let f2 = unsafe { sys::CVodeGetRootInfo(self.mem, self.roots_found.as_mut_ptr()) };
                self.check("CVodeGetRootInfo", f2)?;
                StepEvent::Root(tret)
            }
            f if f == sys::CV_TSTOP_RETURN => StepEvent::StopTime(tret),
            _ => StepEvent::Step(tret),
        })
    }

    /// Queues a warning when the next step size is below the resolution of CVODE's time
    /// (CVODE's "t + h = t", which it would print), at most [`MAX_HNIL_WARNINGS`] times.
    fn note_tiny_step(&mut self) {
        let (mut tn, mut h) = (0.0, 0.0);
        // SAFETY: mem is live; each getter writes one double.
        unsafe {
            sys::CVodeGetCurrentTime(self.mem, &mut tn);
            sys::CVodeGetCurrentStep(self.mem, &mut h);
        }
        if tn + h != tn || self.hnil_warnings >= MAX_HNIL_WARNINGS {
            return;
        }
        self.hnil_warnings += 1;
        let mut w = format!(
            "CVODE: at t = {} the step size h = {h:e} is below the resolution of t (t + h = t)",
            self.data.origin + tn
        );
        if self.hnil_warnings == MAX_HNIL_WARNINGS {
            w.push_str("; further warnings of this kind are suppressed");
        }
        self.warnings.push(w);
    }

    /// The warnings of the calls since the last call of this (messages SUNDIALS would have
    /// printed), oldest first.
    pub fn take_warnings(&mut self) -> Vec<String> {
        std::mem::take(&mut self.warnings)
    }

    /// Takes one internal step towards `tout` (CV_ONE_STEP). Returns at the step's end or at a root.
    pub fn step(&mut self, tout: f64) -> Result<StepEvent, CvodeError> {
        self.solve(tout, sys::CV_ONE_STEP, "CVode(CV_ONE_STEP)")
    }

    /// Integrates to `tout` (CV_NORMAL), stopping early at a root or the stop time.
    pub fn advance(&mut self, tout: f64) -> Result<StepEvent, CvodeError> {
        self.solve(tout, sys::CV_NORMAL, "CVode(CV_NORMAL)")
    }

    /// For each root function, +1 / -1 if it crossed increasing / decreasing at the last root
    /// return, 0 otherwise.
    pub fn root_info(&self) -> &[c_int] {
        &self.roots_found
    }

    /// Interpolates the k-th derivative of the solution at `t`, which must lie within the last
    /// internal step, into `out`.
    pub fn dky(&mut self, t: f64, k: i32, out: &mut [f64]) -> Result<(), CvodeError> {
        if out.len() != self.data.n {
            return Err(wrapper_error(
                "CVodeGetDky",
                "output slice has the wrong length",
            ));
        }
        let tau = t - self.data.origin;
        // SAFETY: mem and dky_v (a serial vector of length n owned by self) are live; the result
        // is copied out of dky_v before it can be reused.
        unsafe {
            let flag = sys::CVodeGetDky(self.mem, tau, k, self.dky_v);
            self.check("CVodeGetDky", flag)?;
            out.copy_from_slice(std::slice::from_raw_parts(
                sys::N_VGetArrayPointer(self.dky_v),
                self.data.n,
            ));
        }
        Ok(())
    }

    /// Restarts the integrator at (t0, y0) without rebuilding it (after a discontinuity).
    pub fn reinit(&mut self, t0: f64, y0: &[f64]) -> Result<(), CvodeError> {
        if y0.len() != self.data.n {
            return Err(wrapper_error("CVodeReInit", "state has the wrong length"));
        }
        self.y_slice_mut().copy_from_slice(y0);
        let tau0 = t0 - self.data.origin;
        // SAFETY: mem and y are live.
        let flag = unsafe { sys::CVodeReInit(self.mem, tau0, self.y) };
        self.check("CVodeReInit", flag)?;
        self.t = t0;
        self.tau = tau0;
        Ok(())
    }

    /// Cumulative statistics since creation (CVodeReInit resets CVODE's counters; this wrapper
    /// does not add them up, see callers).
    pub fn stats(&self) -> SolverStats {
        let mut s = SolverStats::default();
        // SAFETY: mem is live; each getter writes one long.
        unsafe {
            let mut v: std::ffi::c_long = 0;
            sys::CVodeGetNumSteps(self.mem, &mut v);
            s.steps = v as i64;
            sys::CVodeGetNumRhsEvals(self.mem, &mut v);
            s.rhs_evals = v as i64;
            sys::CVodeGetNumLinSolvSetups(self.mem, &mut v);
            s.lin_setups = v as i64;
            sys::CVodeGetNumErrTestFails(self.mem, &mut v);
            s.err_test_fails = v as i64;
            sys::CVodeGetNumNonlinSolvIters(self.mem, &mut v);
            s.nonlin_iters = v as i64;
            sys::CVodeGetNumNonlinSolvConvFails(self.mem, &mut v);
            s.nonlin_conv_fails = v as i64;
            if self.data.n_roots > 0 {
                sys::CVodeGetNumGEvals(self.mem, &mut v);
                s.root_evals = v as i64;
            }
        }
        s
    }

    /// Size of the last internal step taken.
    pub fn last_step(&self) -> f64 {
        let mut h = 0.0;
        // SAFETY: mem is live.
        unsafe { sys::CVodeGetLastStep(self.mem, &mut h) };
        h
    }
}

fn wrapper_error(function: &'static str, msg: &str) -> CvodeError {
    CvodeError {
        function,
        flag: 0,
        message: msg.to_string(),
    }
}

impl<S: OdeSystem> Cvode<S> {
    fn free_sundials(&mut self) {
        // SAFETY: each pointer is either NULL or an object created in `build` and owned by self;
        // the context is freed last, after every object created in it. Pointers are reset to
        // NULL so that a second call is harmless.
        unsafe {
            if !self.mem.is_null() {
                sys::CVodeFree(&mut self.mem);
            }
            if !self.ls.is_null() {
                sys::SUNLinSolFree(self.ls);
            }
            if !self.mat.is_null() {
                sys::SUNMatDestroy(self.mat);
            }
            if !self.atol.is_null() {
                sys::N_VDestroy(self.atol);
            }
            if !self.dky_v.is_null() {
                sys::N_VDestroy(self.dky_v);
            }
            if !self.y.is_null() {
                sys::N_VDestroy(self.y);
            }
            if !self.ctx.is_null() {
                sys::SUNContext_Free(&mut self.ctx);
            }
        }
        self.mem = ptr::null_mut();
        self.ls = ptr::null_mut();
        self.mat = ptr::null_mut();
        self.atol = ptr::null_mut();
        self.dky_v = ptr::null_mut();
        self.y = ptr::null_mut();
        self.ctx = ptr::null_mut();
    }
}

impl<S: OdeSystem> Drop for Cvode<S> {
    fn drop(&mut self) {
        self.free_sundials();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// y' = -k y, with a root where y = 0.5.
    struct Decay {
        k: f64,
    }
    impl OdeSystem for Decay {
        fn rhs(&mut self, _t: f64, y: &[f64], yd: &mut [f64]) -> RhsResult {
            yd[0] = -self.k * y[0];
            RhsResult::Ok
        }
        fn n_roots(&self) -> usize {
            1
        }
        fn roots(&mut self, _t: f64, y: &[f64], g: &mut [f64]) -> RhsResult {
            g[0] = y[0] - 0.5;
            RhsResult::Ok
        }
    }

    #[test]
    fn decay_matches_analytic_solution_and_finds_root() {
        let opts = CvodeOptions::new(1, 1e-10, 1e-14);
        let mut cv = Cvode::new(Decay { k: 2.0 }, 0.0, &[1.0], &opts).unwrap();
        let ev = cv.advance(10.0).unwrap();
        let t_root = (2.0f64).ln() / 2.0;
        match ev {
            StepEvent::Root(t) => {
                assert!((t - t_root).abs() < 1e-8, "root at {t}, expected {t_root}")
            }
            other => panic!("expected a root, got {other:?}"),
        }
        assert_eq!(cv.root_info(), &[-1]);
        let ev = cv.advance(1.0).unwrap();
        assert_eq!(ev, StepEvent::Step(1.0));
        assert!((cv.state()[0] - (-2.0f64).exp()).abs() < 1e-9);
        let mut d = [0.0];
        cv.dky(1.0, 1, &mut d).unwrap();
        assert!((d[0] + 2.0 * (-2.0f64).exp()).abs() < 1e-6);
    }

    #[test]
    fn reinit_restarts_without_rebuilding() {
        let opts = CvodeOptions::new(1, 1e-10, 1e-14);
        let mut cv = Cvode::new(Decay { k: 1.0 }, 0.0, &[0.4], &opts).unwrap();
        cv.advance(1.0).unwrap();
        cv.system_mut().k = 3.0;
        cv.reinit(1.0, &[2.0]).unwrap();
        // The root at y = 0.5 is crossed on the way; continue past it.
        let ev = cv.advance(2.0).unwrap();
        assert!(
            matches!(ev, StepEvent::Root(t) if (t - (1.0 + (4.0f64).ln() / 3.0)).abs() < 1e-8),
            "{ev:?}"
        );
        assert_eq!(cv.advance(2.0).unwrap(), StepEvent::Step(2.0));
        assert!((cv.state()[0] - 2.0 * (-3.0f64).exp()).abs() < 1e-9);
    }

    struct Failing;
    impl OdeSystem for Failing {
        fn rhs(&mut self, _t: f64, _y: &[f64], _yd: &mut [f64]) -> RhsResult {
            RhsResult::Fatal
        }
    }

    #[test]
    fn fatal_rhs_is_an_error_not_a_crash() {
        let opts = CvodeOptions::new(1, 1e-6, 1e-10);
        let mut cv = Cvode::new(Failing, 0.0, &[1.0], &opts).unwrap();
        let e = cv.advance(1.0).unwrap_err();
        assert!(e.flag < 0);
        assert!(
            e.message.contains("CV_RHSFUNC_FAIL") || e.message.contains("CV_FIRST_RHSFUNC_ERR"),
            "{e}"
        );
    }

    struct Panicking;
    impl OdeSystem for Panicking {
        fn rhs(&mut self, _t: f64, _y: &[f64], _yd: &mut [f64]) -> RhsResult {
            panic!("boom")
        }
    }

    #[test]
    fn panicking_rhs_does_not_unwind_into_c() {
        let opts = CvodeOptions::new(1, 1e-6, 1e-10);
        let mut cv = Cvode::new(Panicking, 0.0, &[1.0], &opts).unwrap();
        let prev = std::panic::take_hook();
        std::panic::set_hook(Box::new(|_| {}));
        let e = cv.advance(1.0);
        std::panic::set_hook(prev);
        assert!(e.is_err());
    }

    /// y' = -sign(y) from y(0) = 1e6: the solution reaches 0 at t = 1e6 and then chatters
    /// about it, so the steps shrink below the resolution of t (t + h = t).
    struct Chattering;
    impl OdeSystem for Chattering {
        fn rhs(&mut self, _t: f64, y: &[f64], yd: &mut [f64]) -> RhsResult {
            yd[0] = if y[0] > 0.0 { -1.0 } else { 1.0 };
            RhsResult::Ok
        }
    }

    /// SUNDIALS' "t + h = t" warnings are the wrapper's warnings (an FMU logs them), and
    /// nothing reaches the process stdout: the run is repeated in a child process (this test
    /// binary, with AEM_HNIL_CHILD set) whose stdout is read.
    #[test]
    fn tiny_step_warnings_are_queued_not_printed() {
        const NAME: &str = "cvode::tests::tiny_step_warnings_are_queued_not_printed";
        if std::env::var_os("AEM_HNIL_CHILD").is_none() {
            let out = std::process::Command::new(std::env::current_exe().unwrap())
                .args(["--exact", NAME, "--nocapture", "--test-threads=1"])
                .env("AEM_HNIL_CHILD", "1")
                .output()
                .unwrap();
            let stdout = String::from_utf8_lossy(&out.stdout);
            assert!(out.status.success(), "{stdout}");
            assert!(stdout.contains("CHILD DONE"), "{stdout}");
            assert!(
                !stdout.contains("[WARNING]") && !stdout.contains("t + h = t"),
                "{stdout}"
            );
            return;
        }
        let opts = CvodeOptions::new(1, 1e-10, 1e-14);
        let mut cv = Cvode::new(Chattering, 0.0, &[1e6], &opts).unwrap();
        let result = cv.advance(2e6);
        let w = cv.take_warnings();
        assert!(result.is_err(), "{result:?}");
        assert!(!w.is_empty(), "{result:?}");
        // at the chattering point t = 1e6, where an f64 resolves 1.2e-10
        let t: f64 = w[0]
            .strip_prefix("CVODE: at t = ")
            .and_then(|r| r.split(' ').next())
            .and_then(|x| x.parse().ok())
            .unwrap_or_else(|| panic!("{w:?}"));
        assert!((t - 1e6).abs() < 1e-6, "{w:?}");
        assert!(
            w[0].ends_with("is below the resolution of t (t + h = t)"),
            "{w:?}"
        );
        assert!(w.len() <= MAX_HNIL_WARNINGS as usize, "{w:?}");
        println!("CHILD DONE");
    }

    #[test]
    fn bad_tolerances_are_rejected() {
        let opts = CvodeOptions::new(1, -1.0, 1e-10);
        assert!(Cvode::new(Decay { k: 1.0 }, 0.0, &[1.0], &opts).is_err());
        let opts = CvodeOptions::new(1, 1e-6, 1e-10);
        assert!(Cvode::new(Decay { k: 1.0 }, 0.0, &[f64::NAN], &opts).is_err());
    }
}
