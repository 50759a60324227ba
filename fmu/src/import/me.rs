//! The master side of FMI 2.0 Model Exchange: one instance (`fmi2ModelExchange`) over a loaded
//! binding, with the calls an integrator drives it by (FMI 2.0 §3.2): time and continuous
//! states in, derivatives and event indicators out, the event iteration
//! (`fmi2EnterEventMode`, `fmi2NewDiscreteStates`, `fmi2EnterContinuousTimeMode`) and
//! `fmi2CompletedIntegratorStep`. Setup, initialization, the variable accessors, FMU states
//! and terminate are the shared [`Component`]'s ([`Model`] dereferences to it).
//!
//! As [`super::Slave`]: every length passed to C is the slice's own, the instance is freed
//! exactly once (on drop) and statuses are mapped (`Ok` for fmi2OK and fmi2Warning, `Err`
//! otherwise).

use std::ops::{Deref, DerefMut};

use super::{result, CallResult, Component, InstantiateError};
use crate::status::Status;
use crate::sys;

/// One instantiated Model Exchange FMU.
pub struct Model(Component);

impl Deref for Model {
    type Target = Component;
    fn deref(&self) -> &Component {
        &self.0
    }
}

impl DerefMut for Model {
    fn deref_mut(&mut self) -> &mut Component {
        &mut self.0
    }
}

/// What `fmi2NewDiscreteStates` reported (`fmi2EventInfo`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EventInfo {
    /// The FMU needs another `fmi2NewDiscreteStates` (event iteration not converged).
    pub new_discrete_states_needed: bool,
    /// The FMU asks the master to end the simulation.
    pub terminate_simulation: bool,
    /// The nominals of the continuous states changed.
    pub nominals_of_continuous_states_changed: bool,
    /// The continuous states changed (the master must read them again).
    pub values_of_continuous_states_changed: bool,
    /// The next time event, if the FMU has one.
    pub next_event_time: Option<f64>,
}

/// What `fmi2CompletedIntegratorStep` reported.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StepCompleted {
    /// The FMU asks for event mode now (a step event).
    pub enter_event_mode: bool,
    /// The FMU asks the master to end the simulation.
    pub terminate_simulation: bool,
}

impl Model {
    /// `fmi2Instantiate(name, fmi2ModelExchange, guid, resource_location, callbacks, visible =
    /// false, logging_on)` on a loaded binding. Err with a reason if an argument has a NUL
    /// byte or the FMU returns NULL (its log says why).
    pub fn instantiate(
        binding: sys::Fmi2Binding,
        instance_name: &str,
        guid: &str,
        resource_location: &str,
        logging_on: bool,
    ) -> Result<Model, InstantiateError> {
        Component::instantiate(
            binding,
            sys::fmi2Type_fmi2ModelExchange,
            instance_name,
            guid,
            resource_location,
            logging_on,
        )
        .map(Model)
    }

    /// `fmi2SetTime`.
    pub fn set_time(&mut self, t: f64) -> CallResult {
        // SAFETY: a live component; a scalar argument.
        result(unsafe { self.binding.fmi2SetTime(self.component, t) })
    }

    /// `fmi2SetContinuousStates` with `nx = x.len()`.
    pub fn set_continuous_states(&mut self, x: &[f64]) -> CallResult {
        // SAFETY: `x` holds x.len() values.
        result(unsafe {
            self.binding
                .fmi2SetContinuousStates(self.component, x.as_ptr(), x.len())
        })
    }

    /// `fmi2GetContinuousStates` with `nx = x.len()`.
    pub fn get_continuous_states(&mut self, x: &mut [f64]) -> CallResult {
        // SAFETY: `x` has room for x.len() values.
        result(unsafe {
            self.binding
                .fmi2GetContinuousStates(self.component, x.as_mut_ptr(), x.len())
        })
    }

    /// `fmi2GetNominalsOfContinuousStates` with `nx = nominals.len()`.
    pub fn get_nominals_of_continuous_states(&mut self, nominals: &mut [f64]) -> CallResult {
        // SAFETY: `nominals` has room for nominals.len() values.
        result(unsafe {
            self.binding.fmi2GetNominalsOfContinuousStates(
                self.component,
                nominals.as_mut_ptr(),
                nominals.len(),
            )
        })
    }

    /// `fmi2GetDerivatives` with `nx = dx.len()`.
    pub fn get_derivatives(&mut self, dx: &mut [f64]) -> CallResult {
        // SAFETY: `dx` has room for dx.len() values.
        result(unsafe {
            self.binding
                .fmi2GetDerivatives(self.component, dx.as_mut_ptr(), dx.len())
        })
    }

    /// `fmi2GetEventIndicators` with `ni = z.len()`.
    pub fn get_event_indicators(&mut self, z: &mut [f64]) -> CallResult {
        // SAFETY: `z` has room for z.len() values.
        result(unsafe {
            self.binding
                .fmi2GetEventIndicators(self.component, z.as_mut_ptr(), z.len())
        })
    }

    /// `fmi2EnterEventMode`.
    pub fn enter_event_mode(&mut self) -> CallResult {
        // SAFETY: a live component.
        result(unsafe { self.binding.fmi2EnterEventMode(self.component) })
    }

    /// `fmi2NewDiscreteStates`: one step of the event iteration.
    pub fn new_discrete_states(&mut self) -> Result<EventInfo, Status> {
        let mut info = sys::fmi2EventInfo::default();
        // SAFETY: `info` is a valid out-pointer for the call.
        result(unsafe {
            self.binding
                .fmi2NewDiscreteStates(self.component, &mut info)
        })?;
        Ok(EventInfo {
            new_discrete_states_needed: info.newDiscreteStatesNeeded != 0,
            terminate_simulation: info.terminateSimulation != 0,
            nominals_of_continuous_states_changed: info.nominalsOfContinuousStatesChanged != 0,
            values_of_continuous_states_changed: info.valuesOfContinuousStatesChanged != 0,
            next_event_time: (info.nextEventTimeDefined != 0).then_some(info.nextEventTime),
        })
    }

    /// `fmi2EnterContinuousTimeMode`.
    pub fn enter_continuous_time_mode(&mut self) -> CallResult {
        // SAFETY: a live component.
        result(unsafe { self.binding.fmi2EnterContinuousTimeMode(self.component) })
    }

    /// `fmi2CompletedIntegratorStep(noSetFMUStatePriorToCurrentPoint)`.
    pub fn completed_integrator_step(
        &mut self,
        no_set_fmu_state_prior: bool,
    ) -> Result<StepCompleted, Status> {
        let (mut enter, mut terminate): (sys::fmi2Boolean, sys::fmi2Boolean) = (0, 0);
        // SAFETY: both out-pointers are valid for the call.
        result(unsafe {
            self.binding.fmi2CompletedIntegratorStep(
                self.component,
                no_set_fmu_state_prior as sys::fmi2Boolean,
                &mut enter,
                &mut terminate,
            )
        })?;
        Ok(StepCompleted {
            enter_event_mode: enter != 0,
            terminate_simulation: terminate != 0,
        })
    }
}
