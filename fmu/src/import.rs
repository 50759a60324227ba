//! The master side: a minimal FMI 2.0 Co-Simulation slave over a loaded binding, with the
//! calls a master needs, including `fmi2GetRealOutputDerivatives` and
//! `fmi2SetRealInputDerivatives`, which the `fmi` crate's importer does not offer, and in
//! [`me`] its Model Exchange counterpart. The `aem` master loads and checks FMUs with the `fmi`
//! crate and drives them through these.
//!
//! [`Component`] holds what both interfaces share (setup, initialization, the variable
//! accessors, FMU states, terminate, the free on drop); [`Slave`] and [`me::Model`] dereference
//! to it and add their own calls.
//!
//! Every method is a safe wrapper: the slice lengths passed to C are the slices' own, the
//! component is the one `fmi2Instantiate` returned (freed exactly once, on drop), and the
//! C strings outlive the calls that take them. Messages reach the `log` crate through
//! fmi-sys' logger shim (target: the instance name), as with the `fmi` crate.

use crate::status::Status;
use crate::sys;
use std::ffi::{c_void, CString};
use std::fmt;
use std::ops::{Deref, DerefMut};

pub mod me;

extern "C" {
    fn calloc(n: usize, size: usize) -> *mut c_void;
    fn free(p: *mut c_void);
}

/// `fmi2CallbackAllocateMemory` for the FMU (the C library's calloc).
unsafe extern "C" fn allocate(n: usize, size: usize) -> *mut c_void {
    // SAFETY: calloc accepts any sizes and returns NULL or a fresh block.
    unsafe { calloc(n, size) }
}

/// `fmi2CallbackFreeMemory` for the FMU.
unsafe extern "C" fn release(p: *mut c_void) {
    // SAFETY: the FMU frees only what `allocate` returned (or NULL).
    unsafe { free(p) }
}

impl fmt::Display for Status {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Status::Ok => "fmi2OK",
            Status::Warning => "fmi2Warning",
            Status::Discard => "fmi2Discard",
            Status::Error => "fmi2Error",
            Status::Fatal => "fmi2Fatal",
            Status::Pending => "fmi2Pending",
        })
    }
}

impl std::error::Error for Status {}

impl Status {
    fn from_raw(s: sys::fmi2Status) -> Status {
        match s {
            sys::fmi2Status_fmi2OK => Status::Ok,
            sys::fmi2Status_fmi2Warning => Status::Warning,
            sys::fmi2Status_fmi2Discard => Status::Discard,
            sys::fmi2Status_fmi2Error => Status::Error,
            sys::fmi2Status_fmi2Pending => Status::Pending,
            _ => Status::Fatal,
        }
    }
}

/// `Ok(status)` for fmi2OK and fmi2Warning, `Err(status)` otherwise.
pub type CallResult = Result<Status, Status>;

fn result(s: sys::fmi2Status) -> CallResult {
    match Status::from_raw(s) {
        st @ (Status::Ok | Status::Warning) => Ok(st),
        st => Err(st),
    }
}

/// One instantiated FMU (either interface): the calls both interfaces share.
pub struct Component {
    binding: sys::Fmi2Binding,
    component: sys::fmi2Component,
    _callbacks: Box<sys::fmi2CallbackFunctions>,
    /// FMU states taken with [`Component::get_fmu_state`] and not yet freed: freed on drop,
    /// before the instance.
    states: Vec<sys::fmi2FMUstate>,
}

// SAFETY: the component is used only through &mut self or &self calls that FMI 2.0 allows
// from any one thread at a time; a Component is moved, never shared, between threads.
unsafe impl Send for Component {}

/// One instantiated Co-Simulation FMU.
pub struct Slave(Component);

impl Deref for Slave {
    type Target = Component;
    fn deref(&self) -> &Component {
        &self.0
    }
}

impl DerefMut for Slave {
    fn deref_mut(&mut self) -> &mut Component {
        &mut self.0
    }
}

/// An FMU state taken by [`Component::get_fmu_state`]: restored with
/// [`Component::set_fmu_state`] on the same instance, released with
/// [`Component::free_fmu_state`] (or when the instance is freed).
#[derive(Debug)]
pub struct FmuStateHandle {
    owner: sys::fmi2Component,
    state: sys::fmi2FMUstate,
}

/// Why [`Slave::instantiate`] (or [`me::Model::instantiate`]) failed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum InstantiateError {
    /// An argument (named) has a NUL byte.
    NulByte(&'static str),
    /// The FMU returned NULL (its log says why).
    Null,
}

impl std::fmt::Display for InstantiateError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            InstantiateError::NulByte(what) => {
                write!(f, "fmi2Instantiate: {what} contains a NUL byte")
            }
            InstantiateError::Null => f.write_str("fmi2Instantiate returned NULL"),
        }
    }
}

impl std::error::Error for InstantiateError {}

impl Component {
    /// `fmi2Instantiate(name, kind, guid, resource_location, callbacks, visible = false,
    /// logging_on)` on a loaded binding (`fmi::traits::FmiImport::binding`). Err with a
    /// reason if an argument has a NUL byte or the FMU returns NULL (its log says why).
    fn instantiate(
        binding: sys::Fmi2Binding,
        kind: sys::fmi2Type,
        instance_name: &str,
        guid: &str,
        resource_location: &str,
        logging_on: bool,
    ) -> Result<Component, InstantiateError> {
        let c = |what: &'static str, s: &str| {
            CString::new(s).map_err(|_| InstantiateError::NulByte(what))
        };
        let (name, guid, res) = (
            c("instanceName", instance_name)?,
            c("fmuGUID", guid)?,
            c("fmuResourceLocation", resource_location)?,
        );
        let callbacks = Box::new(sys::fmi2CallbackFunctions {
            logger: Some(sys::logger::callback_logger_handler),
            allocateMemory: Some(allocate),
            freeMemory: Some(release),
            stepFinished: None,
            componentEnvironment: std::ptr::null_mut(),
        });
        // SAFETY: the strings are NUL-terminated and live through the call; the callbacks
        // struct is boxed and kept in the Slave, so it outlives the component.
        let component = unsafe {
            binding.fmi2Instantiate(
                name.as_ptr(),
                kind,
                guid.as_ptr(),
                res.as_ptr(),
                &*callbacks,
                0,
                logging_on as sys::fmi2Boolean,
            )
        };
        if component.is_null() {
            return Err(InstantiateError::Null);
        }
        Ok(Component {
            binding,
            component,
            _callbacks: callbacks,
            states: Vec::new(),
        })
    }

    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> CallResult {
        // SAFETY: a live component; scalar arguments only.
        result(unsafe {
            self.binding.fmi2SetupExperiment(
                self.component,
                tolerance.is_some() as sys::fmi2Boolean,
                tolerance.unwrap_or(0.0),
                start,
                stop.is_some() as sys::fmi2Boolean,
                stop.unwrap_or(0.0),
            )
        })
    }

    pub fn enter_initialization_mode(&mut self) -> CallResult {
        // SAFETY: a live component.
        result(unsafe { self.binding.fmi2EnterInitializationMode(self.component) })
    }

    pub fn exit_initialization_mode(&mut self) -> CallResult {
        // SAFETY: a live component.
        result(unsafe { self.binding.fmi2ExitInitializationMode(self.component) })
    }

    pub fn terminate(&mut self) -> CallResult {
        // SAFETY: a live component.
        result(unsafe { self.binding.fmi2Terminate(self.component) })
    }

    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> CallResult {
        let n = vrs.len().min(out.len());
        // SAFETY: both buffers hold at least n elements.
        result(unsafe {
            self.binding
                .fmi2GetReal(self.component, vrs.as_ptr(), n, out.as_mut_ptr())
        })
    }

    pub fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> CallResult {
        let n = vrs.len().min(out.len());
        // SAFETY: both buffers hold at least n elements.
        result(unsafe {
            self.binding
                .fmi2GetInteger(self.component, vrs.as_ptr(), n, out.as_mut_ptr())
        })
    }

    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [i32]) -> CallResult {
        let n = vrs.len().min(out.len());
        // SAFETY: both buffers hold at least n elements.
        result(unsafe {
            self.binding
                .fmi2GetBoolean(self.component, vrs.as_ptr(), n, out.as_mut_ptr())
        })
    }

    pub fn set_real(&mut self, vrs: &[u32], vals: &[f64]) -> CallResult {
        let n = vrs.len().min(vals.len());
        // SAFETY: both buffers hold at least n elements.
        result(unsafe {
            self.binding
                .fmi2SetReal(self.component, vrs.as_ptr(), n, vals.as_ptr())
        })
    }

    pub fn set_integer(&mut self, vrs: &[u32], vals: &[i32]) -> CallResult {
        let n = vrs.len().min(vals.len());
        // SAFETY: both buffers hold at least n elements.
        result(unsafe {
            self.binding
                .fmi2SetInteger(self.component, vrs.as_ptr(), n, vals.as_ptr())
        })
    }

    pub fn set_boolean(&mut self, vrs: &[u32], vals: &[i32]) -> CallResult {
        let n = vrs.len().min(vals.len());
        // SAFETY: both buffers hold at least n elements.
        result(unsafe {
            self.binding
                .fmi2SetBoolean(self.component, vrs.as_ptr(), n, vals.as_ptr())
        })
    }

    /// Err(Status::Error) without calling the FMU if a value has a NUL byte.
    pub fn set_string(&mut self, vrs: &[u32], vals: &[&str]) -> CallResult {
        let owned: Vec<CString> = vals
            .iter()
            .map(|v| CString::new(*v).map_err(|_| Status::Error))
            .collect::<Result<_, _>>()?;
        let ptrs: Vec<sys::fmi2String> = owned.iter().map(|c| c.as_ptr()).collect();
        let n = vrs.len().min(ptrs.len());
        // SAFETY: both buffers hold at least n elements; the strings outlive the call.
        result(unsafe {
            self.binding
                .fmi2SetString(self.component, vrs.as_ptr(), n, ptrs.as_ptr())
        })
    }

    /// `fmi2GetFMUstate`: a new FMU state, owned by this instance until
    /// [`Component::free_fmu_state`] (or the instance's drop).
    pub fn get_fmu_state(&mut self) -> Result<FmuStateHandle, Status> {
        let mut state: sys::fmi2FMUstate = std::ptr::null_mut();
        // SAFETY: a live component; `state` is a valid out-pointer, NULL asks for a new state.
        result(unsafe { self.binding.fmi2GetFMUstate(self.component, &mut state) })?;
        if state.is_null() {
            return Err(Status::Error);
        }
        self.states.push(state);
        Ok(FmuStateHandle {
            owner: self.component,
            state,
        })
    }

    /// `fmi2SetFMUstate`. Err(Status::Error) without calling the FMU for a state of another
    /// instance or one already freed.
    pub fn set_fmu_state(&mut self, s: &FmuStateHandle) -> CallResult {
        if s.owner != self.component || !self.states.contains(&s.state) {
            return Err(Status::Error);
        }
        // SAFETY: a live component and a state it returned, not yet freed.
        result(unsafe { self.binding.fmi2SetFMUstate(self.component, s.state) })
    }

    /// `fmi2FreeFMUstate`. Err(Status::Error) without calling the FMU for a state of another
    /// instance.
    pub fn free_fmu_state(&mut self, s: FmuStateHandle) -> CallResult {
        let Some(k) = self.states.iter().position(|&p| p == s.state) else {
            return Err(Status::Error);
        };
        if s.owner != self.component {
            return Err(Status::Error);
        }
        let mut state = self.states.swap_remove(k);
        // SAFETY: a live component and a state it returned, freed once (removed above).
        result(unsafe { self.binding.fmi2FreeFMUstate(self.component, &mut state) })
    }
}

impl Slave {
    /// `fmi2Instantiate(name, fmi2CoSimulation, guid, resource_location, callbacks, visible =
    /// false, logging_on)` on a loaded binding (`fmi::traits::FmiImport::binding`). Err with a
    /// reason if an argument has a NUL byte or the FMU returns NULL (its log says why).
    pub fn instantiate(
        binding: sys::Fmi2Binding,
        instance_name: &str,
        guid: &str,
        resource_location: &str,
        logging_on: bool,
    ) -> Result<Slave, InstantiateError> {
        Component::instantiate(
            binding,
            sys::fmi2Type_fmi2CoSimulation,
            instance_name,
            guid,
            resource_location,
            logging_on,
        )
        .map(Slave)
    }

    /// `fmi2GetRealOutputDerivatives` of one order for every `vrs`.
    pub fn get_real_output_derivatives(
        &mut self,
        vrs: &[u32],
        order: i32,
        out: &mut [f64],
    ) -> CallResult {
        let n = vrs.len().min(out.len());
        let orders = vec![order; n];
        // SAFETY: the three buffers hold at least n elements.
        result(unsafe {
            self.binding.fmi2GetRealOutputDerivatives(
                self.component,
                vrs.as_ptr(),
                n,
                orders.as_ptr(),
                out.as_mut_ptr(),
            )
        })
    }

    /// `fmi2SetRealInputDerivatives` of one order for every `vrs`.
    pub fn set_real_input_derivatives(
        &mut self,
        vrs: &[u32],
        order: i32,
        vals: &[f64],
    ) -> CallResult {
        let n = vrs.len().min(vals.len());
        let orders = vec![order; n];
        // SAFETY: the three buffers hold at least n elements.
        result(unsafe {
            self.binding.fmi2SetRealInputDerivatives(
                self.component,
                vrs.as_ptr(),
                n,
                orders.as_ptr(),
                vals.as_ptr(),
            )
        })
    }

    pub fn do_step(&mut self, t: f64, h: f64, no_set_fmu_state_prior: bool) -> CallResult {
        // SAFETY: a live component; scalar arguments only.
        result(unsafe {
            self.binding.fmi2DoStep(
                self.component,
                t,
                h,
                no_set_fmu_state_prior as sys::fmi2Boolean,
            )
        })
    }

    /// `fmi2GetBooleanStatus(fmi2Terminated)`.
    pub fn terminated(&mut self) -> Result<bool, Status> {
        let mut b: sys::fmi2Boolean = 0;
        // SAFETY: `b` is a valid out-pointer for the call.
        result(unsafe {
            self.binding.fmi2GetBooleanStatus(
                self.component,
                sys::fmi2StatusKind_fmi2Terminated,
                &mut b,
            )
        })?;
        Ok(b != 0)
    }

    /// `fmi2GetRealStatus(fmi2LastSuccessfulTime)`.
    pub fn last_successful_time(&mut self) -> Result<f64, Status> {
        let mut t = f64::NAN;
        // SAFETY: `t` is a valid out-pointer for the call.
        result(unsafe {
            self.binding.fmi2GetRealStatus(
                self.component,
                sys::fmi2StatusKind_fmi2LastSuccessfulTime,
                &mut t,
            )
        })?;
        Ok(t)
    }
}

impl Drop for Component {
    fn drop(&mut self) {
        for mut state in std::mem::take(&mut self.states) {
            // SAFETY: a state this live component returned and nobody freed.
            unsafe { self.binding.fmi2FreeFMUstate(self.component, &mut state) };
        }
        // SAFETY: the component came from fmi2Instantiate and is freed exactly once, here.
        unsafe { self.binding.fmi2FreeInstance(self.component) }
    }
}
