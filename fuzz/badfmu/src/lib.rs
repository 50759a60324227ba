//! A deliberately bad FMI 2.0 Co-Simulation FMU for aem-fuzz's own tests, in plain Rust (no
//! export layer). With its Integer parameter `mode` = 0 it is a small correct FMU
//! (x' = k (u - x), solved exactly per step), on which the fuzzer must find nothing; each
//! other mode breaks one invariant, on which the fuzzer must report exactly that:
//!
//! | mode | violation |
//! |---|---|
//! | 1 | `fmi2DoStep` prints to stdout |
//! | 2 | `fmi2DoStep` returns fmi2OK with x = NaN |
//! | 3 | `fmi2DoStep` hangs |
//! | 4 | `fmi2DoStep` crashes (abort) |
//! | 5 | `fmi2DoStep` returns fmi2Error without a log line |
//! | 6 | `fmi2SetFMUstate` restores x one ulp off |
//! | 7 | `fmi2DoStep` before initialization returns fmi2OK |
//! | 8 | a refused `fmi2SetReal` of u (out of range) stores the value |

use std::ffi::{c_char, c_int, c_uint, c_void, CStr, CString};
use std::ptr;

type Status = c_int;
const OK: Status = 0;
const DISCARD: Status = 2;
const ERROR: Status = 3;
type Logger =
    unsafe extern "C" fn(*mut c_void, *const c_char, Status, *const c_char, *const c_char, ...);

#[repr(C)]
pub struct Callbacks {
    logger: Option<Logger>,
    allocate: *const c_void,
    free: *const c_void,
    step_finished: *const c_void,
    env: *mut c_void,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum St {
    Instantiated,
    Init,
    StepComplete,
    StepFailed,
    Terminated,
    Error,
}

#[derive(Debug, Clone, PartialEq)]
struct Values {
    time: f64,
    mode: i32,
    k: f64,
    u: f64,
    x: f64,
    flag: bool,
    label: CString,
}

impl Default for Values {
    fn default() -> Self {
        Values {
            time: 0.0,
            mode: 0,
            k: 1.0,
            u: 0.0,
            x: 0.0,
            flag: false,
            label: c"a".into(),
        }
    }
}

#[derive(Debug, Clone)]
struct Snapshot {
    st: St,
    v: Values,
}

pub struct Instance {
    st: St,
    v: Values,
    logger: Option<Logger>,
    env: *mut c_void,
    logging_on: bool,
    states: Vec<*mut Snapshot>,
}

impl Instance {
    fn log(&self, status: Status, msg: &str) {
        if status < ERROR && !self.logging_on {
            return;
        }
        let Some(logger) = self.logger else { return };
        let msg = CString::new(msg.replace('%', "%%")).unwrap_or_default();
        let category = if status >= ERROR {
            c"logStatusError"
        } else {
            c"logStatusDiscard"
        };
        // SAFETY: the master's logger with NUL-terminated strings and no variadic arguments
        // (every % of the message is escaped).
        unsafe {
            logger(
                self.env,
                c"bad".as_ptr(),
                status,
                category.as_ptr(),
                msg.as_ptr(),
            )
        };
    }
    fn fail(&mut self, msg: &str) -> Status {
        self.log(ERROR, msg);
        ERROR
    }
    /// A call allowed only in `allowed`.
    fn check(&mut self, f: &str, allowed: &[St]) -> Result<(), Status> {
        if allowed.contains(&self.st) {
            Ok(())
        } else {
            Err(self.fail(&format!("{f}: illegal call sequence ({:?})", self.st)))
        }
    }
}

const GET: &[St] = &[
    St::Init,
    St::StepComplete,
    St::StepFailed,
    St::Terminated,
    St::Error,
];
const SET: &[St] = &[St::Instantiated, St::Init, St::StepComplete];
const ALIVE: &[St] = &[
    St::Instantiated,
    St::Init,
    St::StepComplete,
    St::StepFailed,
    St::Terminated,
    St::Error,
];

/// The instance behind `c`.
///
/// # Safety
/// `c` is NULL or a pointer from `fmi2Instantiate` not yet freed.
unsafe fn inst<'a>(c: *mut c_void) -> Option<&'a mut Instance> {
    // SAFETY: see the function's safety section.
    unsafe { (c as *mut Instance).as_mut() }
}

macro_rules! with {
    ($c:expr, |$i:ident| $body:expr) => {{
        // SAFETY: the master passes a live instance (the standard's obligation).
        match unsafe { inst($c) } {
            Some($i) => match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| $body)) {
                Ok(s) => s,
                Err(_) => ERROR,
            },
            None => ERROR,
        }
    }};
}

/// # Safety
/// The FMI 2.0 contract: valid NUL-terminated strings and a valid callback struct.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Instantiate(
    _name: *const c_char,
    ty: c_uint,
    guid: *const c_char,
    _resources: *const c_char,
    callbacks: *const Callbacks,
    _visible: c_int,
    logging_on: c_int,
) -> *mut c_void {
    // SAFETY: the callback struct is valid for the call (the master's obligation).
    let Some(cb) = (unsafe { callbacks.as_ref() }) else {
        return ptr::null_mut();
    };
    let i = Instance {
        st: St::Instantiated,
        v: Values::default(),
        logger: cb.logger,
        env: cb.env,
        logging_on: logging_on != 0,
        states: Vec::new(),
    };
    // SAFETY: `guid` is NULL or NUL-terminated.
    let guid_ok = !guid.is_null() && unsafe { CStr::from_ptr(guid) } == c"{aem-fuzz-badfmu-1}";
    if ty != 1 || !guid_ok {
        i.log(ERROR, "fmi2Instantiate: wrong GUID or not Co-Simulation");
        return ptr::null_mut();
    }
    Box::into_raw(Box::new(i)) as *mut c_void
}

/// # Safety
/// `c` is a live instance, freed once.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeInstance(c: *mut c_void) {
    if c.is_null() {
        return;
    }
    // SAFETY: `c` came from Box::into_raw in fmi2Instantiate; each state from Box::into_raw.
    unsafe {
        let i = Box::from_raw(c as *mut Instance);
        for s in &i.states {
            drop(Box::from_raw(*s));
        }
    }
}

/// # Safety
/// `c` is a live instance; `categories` holds `n` NUL-terminated strings.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: *mut c_void,
    on: c_int,
    n: usize,
    categories: *const *const c_char,
) -> Status {
    with!(c, |i| {
        for k in 0..n {
            // SAFETY: `categories` has `n` valid strings.
            let name = unsafe { CStr::from_ptr(*categories.add(k)) };
            if ![
                c"logEvents",
                c"logStatusDiscard",
                c"logStatusError",
                c"logAll",
            ]
            .contains(&name)
            {
                return i.fail(&format!("fmi2SetDebugLogging: unknown category {name:?}"));
            }
        }
        i.logging_on = on != 0;
        OK
    })
}

/// # Safety
/// `c` is a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: *mut c_void,
    tol_defined: c_int,
    tol: f64,
    start: f64,
    stop_defined: c_int,
    stop: f64,
) -> Status {
    with!(c, |i| {
        if let Err(s) = i.check("fmi2SetupExperiment", &[St::Instantiated]) {
            return s;
        }
        if !start.is_finite()
            || (stop_defined != 0 && (stop.is_nan() || stop < start))
            || (tol_defined != 0 && (tol.is_nan() || tol <= 0.0))
        {
            return i.fail("fmi2SetupExperiment: bad start, stop or tolerance");
        }
        i.v.time = start;
        OK
    })
}

/// A call that only moves the state machine: from one of `allowed` to `to`.
fn transition(i: &mut Instance, f: &str, allowed: &[St], to: St) -> Status {
    match i.check(f, allowed) {
        Ok(()) => {
            if to == St::Instantiated {
                i.v = Values::default();
            }
            i.st = to;
            OK
        }
        Err(s) => s,
    }
}

/// `fmi2<Name>(c)` that only moves the state machine (see [`transition`]).
macro_rules! transition_fn {
    ($($name:ident: $allowed:expr => $to:expr;)*) => {$(
        /// # Safety
        /// `c` is a live instance.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name(c: *mut c_void) -> Status {
            with!(c, |i| transition(i, stringify!($name), $allowed, $to))
        }
    )*};
}

transition_fn! {
    fmi2EnterInitializationMode: &[St::Instantiated] => St::Init;
    fmi2ExitInitializationMode: &[St::Init] => St::StepComplete;
    fmi2Terminate: &[St::StepComplete, St::StepFailed] => St::Terminated;
    fmi2Reset: ALIVE => St::Instantiated;
}

/// # Safety
/// `c` is a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DoStep(c: *mut c_void, t: f64, h: f64, _no_prior: c_int) -> Status {
    with!(c, |i| {
        let before_init = i.v.mode == 7 && i.st == St::Instantiated;
        if !before_init {
            if let Err(s) = i.check("fmi2DoStep", &[St::StepComplete]) {
                return s;
            }
        }
        if t != i.v.time || h.is_nan() || h <= 0.0 || !(t + h).is_finite() {
            return i.fail(&format!(
                "fmi2DoStep: bad time {t} or step {h} (time is {})",
                i.v.time
            ));
        }
        match i.v.mode {
            1 => println!("fmi2DoStep: hello from the FMU"),
            3 => loop {
                std::thread::sleep(std::time::Duration::from_secs(1));
            },
            4 => std::process::abort(),
            5 => {
                i.st = St::Error;
                return ERROR;
            }
            _ => {}
        }
        let decay = (-i.v.k * h).exp();
        i.v.x = i.v.u + (i.v.x - i.v.u) * decay;
        if i.v.mode == 2 {
            i.v.x = f64::NAN;
        }
        i.v.time = t + h;
        OK
    })
}

fn settable(st: St, vr: u32) -> bool {
    matches!(
        (st, vr),
        (St::Instantiated | St::Init, 1..=3 | 5 | 6) | (St::StepComplete, 2 | 3 | 5)
    )
}

/// # Safety
/// `c` is a live instance; `vr` and `value` have `n` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetReal(
    c: *mut c_void,
    vr: *const c_uint,
    n: usize,
    value: *const f64,
) -> Status {
    with!(c, |i| {
        if let Err(s) = i.check("fmi2SetReal", SET) {
            return s;
        }
        // SAFETY: `n` elements each (the master's obligation).
        let (vr, value) = unsafe { (slice(vr, n), slice(value, n)) };
        let mut next = i.v.clone();
        for (&r, &x) in vr.iter().zip(value) {
            let (lo, hi) = match r {
                2 => (0.0, 10.0),
                3 => (-1e6, 1e6),
                _ => return i.fail(&format!("fmi2SetReal: vr {r} is not a settable Real")),
            };
            if !settable(i.st, r) {
                return i.fail(&format!("fmi2SetReal: vr {r} not settable now"));
            }
            if !(lo..=hi).contains(&x) {
                if i.v.mode == 8 && r == 3 {
                    i.v.u = x;
                }
                return i.fail(&format!("fmi2SetReal: vr {r} = {x} out of range"));
            }
            if r == 2 {
                next.k = x;
            } else {
                next.u = x;
            }
        }
        i.v = next;
        OK
    })
}

/// `n` elements at `p` (an empty slice when `n` is 0, whatever `p`).
///
/// # Safety
/// `p` points to `n` valid elements when `n > 0`.
unsafe fn slice<'a, T>(p: *const T, n: usize) -> &'a [T] {
    if n == 0 || p.is_null() {
        &[]
    } else {
        // SAFETY: see the function's safety section.
        unsafe { std::slice::from_raw_parts(p, n) }
    }
}

/// # Safety
/// `c` is a live instance; `vr` and `value` have `n` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetInteger(
    c: *mut c_void,
    vr: *const c_uint,
    n: usize,
    value: *const c_int,
) -> Status {
    with!(c, |i| set_ints(i, "fmi2SetInteger", 1, vr, n, value))
}

/// # Safety
/// `c` is a live instance; `vr` and `value` have `n` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: *mut c_void,
    vr: *const c_uint,
    n: usize,
    value: *const c_int,
) -> Status {
    with!(c, |i| set_ints(i, "fmi2SetBoolean", 5, vr, n, value))
}

/// `fmi2SetInteger` (vr 1, mode in 0..=8) or `fmi2SetBoolean` (vr 5, flag).
fn set_ints(
    i: &mut Instance,
    f: &str,
    only: u32,
    vr: *const c_uint,
    n: usize,
    value: *const c_int,
) -> Status {
    if let Err(s) = i.check(f, SET) {
        return s;
    }
    // SAFETY: `n` elements each (the caller's obligation, passed through).
    let (vr, value) = unsafe { (slice(vr, n), slice(value, n)) };
    let mut next = i.v.clone();
    for (&r, &x) in vr.iter().zip(value) {
        if r != only || !settable(i.st, r) {
            return i.fail(&format!("{f}: vr {r} not settable"));
        }
        if only == 1 && !(0..=8).contains(&x) {
            return i.fail(&format!("{f}: mode {x} out of range"));
        }
        if only == 1 {
            next.mode = x;
        } else {
            next.flag = x != 0;
        }
    }
    i.v = next;
    OK
}

/// # Safety
/// `c` is a live instance; `vr` and `value` have `n` elements, each string NULL or
/// NUL-terminated.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetString(
    c: *mut c_void,
    vr: *const c_uint,
    n: usize,
    value: *const *const c_char,
) -> Status {
    with!(c, |i| {
        if let Err(s) = i.check("fmi2SetString", SET) {
            return s;
        }
        // SAFETY: `n` elements each.
        let (vr, value) = unsafe { (slice(vr, n), slice(value, n)) };
        let mut next = i.v.clone();
        for (&r, &p) in vr.iter().zip(value) {
            if r != 6 || !settable(i.st, r) || p.is_null() {
                return i.fail(&format!("fmi2SetString: vr {r} not settable, or NULL"));
            }
            // SAFETY: a NUL-terminated string.
            let s = unsafe { CStr::from_ptr(p) };
            if s.to_str().is_err() {
                return i.fail("fmi2SetString: not UTF-8");
            }
            next.label = s.into();
        }
        i.v = next;
        OK
    })
}

/// # Safety
/// `c` is a live instance; `vr` and `value` have `n` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetReal(
    c: *mut c_void,
    vr: *const c_uint,
    n: usize,
    value: *mut f64,
) -> Status {
    with!(c, |i| {
        if let Err(s) = i.check("fmi2GetReal", GET) {
            return s;
        }
        // SAFETY: `n` elements.
        let vr = unsafe { slice(vr, n) };
        let mut out = Vec::with_capacity(n);
        for &r in vr {
            out.push(match r {
                0 => i.v.time,
                2 => i.v.k,
                3 => i.v.u,
                4 => i.v.x,
                _ => return i.fail(&format!("fmi2GetReal: unknown vr {r}")),
            });
        }
        for (k, x) in out.into_iter().enumerate() {
            // SAFETY: `value` has `n` elements.
            unsafe { *value.add(k) = x };
        }
        OK
    })
}

/// # Safety
/// `c` is a live instance; `vr` and `value` have `n` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetInteger(
    c: *mut c_void,
    vr: *const c_uint,
    n: usize,
    value: *mut c_int,
) -> Status {
    with!(c, |i| get_ints(i, "fmi2GetInteger", 1, vr, n, value))
}

/// # Safety
/// `c` is a live instance; `vr` and `value` have `n` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: *mut c_void,
    vr: *const c_uint,
    n: usize,
    value: *mut c_int,
) -> Status {
    with!(c, |i| get_ints(i, "fmi2GetBoolean", 5, vr, n, value))
}

fn get_ints(
    i: &mut Instance,
    f: &str,
    only: u32,
    vr: *const c_uint,
    n: usize,
    value: *mut c_int,
) -> Status {
    if let Err(s) = i.check(f, GET) {
        return s;
    }
    // SAFETY: `n` elements (the caller's obligation, passed through).
    let vr = unsafe { slice(vr, n) };
    if let Some(r) = vr.iter().find(|&&r| r != only) {
        return i.fail(&format!("{f}: unknown vr {r}"));
    }
    let x = if only == 1 {
        i.v.mode
    } else {
        i.v.flag as c_int
    };
    for k in 0..n {
        // SAFETY: `value` has `n` elements.
        unsafe { *value.add(k) = x };
    }
    OK
}

/// # Safety
/// `c` is a live instance; `vr` and `value` have `n` elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetString(
    c: *mut c_void,
    vr: *const c_uint,
    n: usize,
    value: *mut *const c_char,
) -> Status {
    with!(c, |i| {
        if let Err(s) = i.check("fmi2GetString", GET) {
            return s;
        }
        // SAFETY: `n` elements.
        let vr = unsafe { slice(vr, n) };
        if let Some(r) = vr.iter().find(|&&r| r != 6) {
            return i.fail(&format!("fmi2GetString: unknown vr {r}"));
        }
        for k in 0..n {
            // SAFETY: `value` has `n` elements; the string lives until the next set.
            unsafe { *value.add(k) = i.v.label.as_ptr() };
        }
        OK
    })
}

/// # Safety
/// `c` is a live instance; `state` a valid out-pointer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetFMUstate(c: *mut c_void, state: *mut *mut c_void) -> Status {
    with!(c, |i| {
        if let Err(s) = i.check("fmi2GetFMUstate", ALIVE) {
            return s;
        }
        let p = Box::into_raw(Box::new(Snapshot {
            st: i.st,
            v: i.v.clone(),
        }));
        i.states.push(p);
        // SAFETY: a valid out-pointer.
        unsafe { *state = p as *mut c_void };
        OK
    })
}

fn find(i: &mut Instance, f: &str, s: *mut c_void) -> Result<*mut Snapshot, Status> {
    match i.states.iter().find(|&&p| p as *mut c_void == s) {
        Some(&p) => Ok(p),
        None => Err(i.fail(&format!("{f}: not a state of this instance"))),
    }
}

/// # Safety
/// `c` is a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetFMUstate(c: *mut c_void, state: *mut c_void) -> Status {
    with!(c, |i| {
        if let Err(s) = i.check("fmi2SetFMUstate", ALIVE) {
            return s;
        }
        let p = match find(i, "fmi2SetFMUstate", state) {
            Ok(p) => p,
            Err(s) => return s,
        };
        // SAFETY: `p` is one of this instance's live states.
        let snap = unsafe { (*p).clone() };
        let mode = i.v.mode;
        i.st = snap.st;
        i.v = snap.v;
        if mode == 6 {
            i.v.x = i.v.x.next_up();
        }
        OK
    })
}

/// # Safety
/// `c` is a live instance; `state` a valid pointer to a state pointer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: *mut c_void, state: *mut *mut c_void) -> Status {
    with!(c, |i| {
        // SAFETY: a valid pointer (the master's obligation).
        let s = unsafe { *state };
        if s.is_null() {
            return OK;
        }
        let p = match find(i, "fmi2FreeFMUstate", s) {
            Ok(p) => p,
            Err(s) => return s,
        };
        i.states.retain(|&q| q != p);
        // SAFETY: `p` came from Box::into_raw and leaves the registry now.
        unsafe {
            drop(Box::from_raw(p));
            *state = ptr::null_mut();
        }
        OK
    })
}

const MAGIC: &[u8; 4] = b"BAD1";

fn encode(s: &Snapshot) -> Vec<u8> {
    let mut b = MAGIC.to_vec();
    b.push(s.st as u8);
    for x in [s.v.time, s.v.k, s.v.u, s.v.x] {
        b.extend(x.to_bits().to_le_bytes());
    }
    b.extend(s.v.mode.to_le_bytes());
    b.push(s.v.flag as u8);
    b.extend(s.v.label.as_bytes());
    let sum = fnv(&b);
    b.extend(sum.to_le_bytes());
    b
}

fn fnv(b: &[u8]) -> u64 {
    b.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &x| {
        (h ^ x as u64).wrapping_mul(0x100_0000_01b3)
    })
}

fn decode(b: &[u8]) -> Result<Snapshot, String> {
    const HEAD: usize = 4 + 1 + 32 + 4 + 1;
    if b.len() < HEAD + 8 || &b[..4] != MAGIC {
        return Err("not a BadFmu state".into());
    }
    let (body, sum) = b.split_at(b.len() - 8);
    if fnv(body).to_le_bytes() != sum {
        return Err("checksum mismatch".into());
    }
    let st = [
        St::Instantiated,
        St::Init,
        St::StepComplete,
        St::StepFailed,
        St::Terminated,
        St::Error,
    ]
    .get(body[4] as usize)
    .copied()
    .ok_or("bad state byte")?;
    let f = |k: usize| {
        f64::from_bits(u64::from_le_bytes(
            body[5 + 8 * k..13 + 8 * k].try_into().unwrap_or_default(),
        ))
    };
    let v = Values {
        time: f(0),
        k: f(1),
        u: f(2),
        x: f(3),
        mode: i32::from_le_bytes(body[37..41].try_into().unwrap_or_default()),
        flag: body[41] != 0,
        label: CString::new(&body[42..]).map_err(|_| "NUL in label")?,
    };
    if !(0.0..=10.0).contains(&v.k)
        || !v.u.is_finite()
        || !v.x.is_finite()
        || !v.time.is_finite()
        || !(0..=8).contains(&v.mode)
    {
        return Err("a value out of range".into());
    }
    Ok(Snapshot { st, v })
}

/// # Safety
/// `c` is a live instance; `size` a valid out-pointer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: *mut c_void,
    state: *mut c_void,
    size: *mut usize,
) -> Status {
    with!(c, |i| {
        let p = match find(i, "fmi2SerializedFMUstateSize", state) {
            Ok(p) => p,
            Err(s) => return s,
        };
        // SAFETY: a live state; a valid out-pointer.
        unsafe { *size = encode(&*p).len() };
        OK
    })
}

/// # Safety
/// `c` is a live instance; `buf` has `size` bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: *mut c_void,
    state: *mut c_void,
    buf: *mut c_char,
    size: usize,
) -> Status {
    with!(c, |i| {
        let p = match find(i, "fmi2SerializeFMUstate", state) {
            Ok(p) => p,
            Err(s) => return s,
        };
        // SAFETY: a live state.
        let b = encode(unsafe { &*p });
        if b.len() > size {
            return i.fail("fmi2SerializeFMUstate: buffer too small");
        }
        // SAFETY: `buf` has `size` >= b.len() bytes.
        unsafe { ptr::copy_nonoverlapping(b.as_ptr(), buf as *mut u8, b.len()) };
        OK
    })
}

/// # Safety
/// `c` is a live instance; `buf` has `size` bytes; `state` a valid out-pointer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: *mut c_void,
    buf: *const c_char,
    size: usize,
    state: *mut *mut c_void,
) -> Status {
    with!(c, |i| {
        if let Err(s) = i.check("fmi2DeSerializeFMUstate", ALIVE) {
            return s;
        }
        // SAFETY: `size` bytes.
        let b = unsafe { slice(buf as *const u8, size) };
        match decode(b) {
            Ok(snap) => {
                let p = Box::into_raw(Box::new(snap));
                i.states.push(p);
                // SAFETY: a valid out-pointer.
                unsafe { *state = p as *mut c_void };
                OK
            }
            Err(e) => i.fail(&format!("fmi2DeSerializeFMUstate: {e}")),
        }
    })
}

/// # Safety
/// `c` is a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: *mut c_void,
    _: *const c_uint,
    _: usize,
    _: *const c_uint,
    _: usize,
    _: *const f64,
    _: *mut f64,
) -> Status {
    with!(c, |i| i.fail("fmi2GetDirectionalDerivative: not provided"))
}

/// # Safety
/// `c` is a live instance; `value` a valid out-pointer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStatus(c: *mut c_void, _kind: c_int, value: *mut Status) -> Status {
    with!(c, |i| {
        if let Err(s) = i.check(
            "fmi2GetStatus",
            &[St::StepComplete, St::StepFailed, St::Terminated],
        ) {
            return s;
        }
        i.log(DISCARD, "fmi2GetStatus: no asynchronous step");
        // SAFETY: a valid out-pointer.
        unsafe { *value = OK };
        DISCARD
    })
}

/// # Safety
/// `c` is a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: *mut c_void,
    _: *const c_uint,
    _: usize,
    _: *const c_int,
    _: *const f64,
) -> Status {
    with!(c, |i| i.fail(
        "fmi2SetRealInputDerivatives: canInterpolateInputs is false"
    ))
}

/// # Safety
/// `c` is a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: *mut c_void,
    _: *const c_uint,
    _: usize,
    _: *const c_int,
    _: *mut f64,
) -> Status {
    with!(c, |i| i.fail(
        "fmi2GetRealOutputDerivatives: maxOutputDerivativeOrder is 0"
    ))
}
