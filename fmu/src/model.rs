//! The safe trait a model implements. No `unsafe` here or in model crates.

use crate::log::Logger;
use crate::store::Values;
use crate::variable::ModelInfo;
use std::fmt;

/// How severe a [`ModelError`] is; decides the returned `fmi2Status` and the
/// state of the instance afterwards.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Severity {
    /// `fmi2Discard`: the step could not be completed, the instance is still
    /// usable (the master may restore an FMU state or terminate).
    Discard,
    /// `fmi2Error`: the instance must be reset or freed.
    Error,
    /// `fmi2Fatal`: the instance is unusable and can only be freed.
    Fatal,
}

/// An error raised by the model: a message (logged through the master's
/// logger and kept as the instance's last error) and its severity.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ModelError {
    pub severity: Severity,
    pub message: String,
}

impl ModelError {
    pub fn error(message: impl Into<String>) -> Self {
        ModelError {
            severity: Severity::Error,
            message: message.into(),
        }
    }
    pub fn fatal(message: impl Into<String>) -> Self {
        ModelError {
            severity: Severity::Fatal,
            message: message.into(),
        }
    }
    pub fn discard(message: impl Into<String>) -> Self {
        ModelError {
            severity: Severity::Discard,
            message: message.into(),
        }
    }
}

impl fmt::Display for ModelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:?}: {}", self.severity, self.message)
    }
}

impl std::error::Error for ModelError {}

/// Result of one communication step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepOutcome {
    /// The step reached `t + h`.
    Complete,
    /// The model ended the simulation (e.g. the ChipSat landed) at
    /// `last_successful_time` (<= t + h). The layer returns `fmi2Discard`,
    /// then reports `fmi2Terminated = true` and `fmi2LastSuccessfulTime`.
    /// Outputs in the store must hold the values at `last_successful_time`.
    Terminated { last_successful_time: f64 },
}

/// What an event iteration (`fmi2NewDiscreteStates`) did: the fields of `fmi2EventInfo`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EventUpdate {
    /// Another iteration is needed (a discrete change triggered another one at the same time).
    pub new_discrete_states_needed: bool,
    /// The model ends the simulation here (e.g. the ChipSat landed).
    pub terminate_simulation: bool,
    /// The continuous states changed (a reinit): the master reads them again.
    pub values_of_continuous_states_changed: bool,
    /// The next time event, if the model has one.
    pub next_event_time: Option<f64>,
}

/// The Model Exchange interface of a model (FMI 2.0 chapter 3): the master integrates the
/// continuous states the table declares ([`crate::Variable::derivative_of`]), in the order of
/// their derivative variables.
///
/// **The right-hand side is the one the Co-Simulation driver integrates**: a model implements
/// [`ModelExchange::derivatives`] by calling the same physics function its `do_step` solver
/// calls, so only the driver differs. The layer owns the calling sequence (the Model Exchange
/// masks of [`crate::state::mask`]), checks every state vector a master sets (its length,
/// finite values, the state variables' `min`/`max`) before the model sees it, writes the
/// derivatives and event indicators into their variables (so `fmi2GetReal` sees them too) and
/// evaluates lazily: once per change of time, states or inputs.
pub trait ModelExchange {
    /// The continuous states now, into `x` (the table's number of states); an error if the
    /// model's configuration has no Model Exchange form (say, a state count the table cannot
    /// declare).
    fn get_states(&self, x: &mut [f64]) -> Result<(), ModelError>;

    /// `fmi2SetContinuousStates`: `x` is finite, of the right length and within the state
    /// variables' declared ranges (checked by the layer). A state the model cannot evaluate
    /// (out of its domain) is an error naming the state; the model must then be unchanged.
    fn set_states(&mut self, x: &[f64], store: &Values) -> Result<(), ModelError>;

    /// The time derivatives of the states at time `t` with the current states and the inputs
    /// in `store`, into `dx`: the model's right-hand side.
    fn derivatives(&mut self, t: f64, store: &Values, dx: &mut [f64]) -> Result<(), ModelError>;

    /// The event indicators at `t` (the table's event indicator variables, in table order),
    /// into `z`; a sign change between two evaluations is a state event.
    fn event_indicators(
        &mut self,
        _t: f64,
        _store: &Values,
        _z: &mut [f64],
    ) -> Result<(), ModelError> {
        Ok(())
    }

    /// Every output (and calculated local) at `t` with the current states and inputs, into the
    /// store. Not the derivative and event indicator variables: the layer writes those from
    /// [`ModelExchange::derivatives`] and [`ModelExchange::event_indicators`], each evaluated
    /// only when a master asks for it (a right-hand side needs no indicators).
    fn write_outputs(&mut self, t: f64, store: &mut Values) -> Result<(), ModelError>;

    /// `fmi2CompletedIntegratorStep` at time `t`: the master accepted a step there (a model
    /// may record what happens only at accepted points, say a peak of an input-driven flux).
    /// Returns whether the model needs Event Mode now.
    fn completed_integrator_step(
        &mut self,
        _t: f64,
        _store: &mut Values,
        _log: &mut Logger,
    ) -> Result<bool, ModelError> {
        Ok(false)
    }

    /// `fmi2NewDiscreteStates` at time `t` (Event Mode): apply the discrete changes the
    /// current states and inputs demand (mode switches, a reinit, terminating) and say what
    /// changed.
    fn event_update(
        &mut self,
        t: f64,
        store: &mut Values,
        log: &mut Logger,
    ) -> Result<EventUpdate, ModelError>;
}

/// Experiment settings given by the master (`fmi2Instantiate` /
/// `fmi2SetupExperiment`), available when initialization ends.
#[derive(Debug, Clone, PartialEq)]
pub struct Setup {
    pub instance_name: String,
    /// Decoded `fmuResourceLocation` (a `file:` URI as given by the master).
    pub resource_location: Option<String>,
    pub start_time: f64,
    pub stop_time: Option<f64>,
    pub tolerance: Option<f64>,
}

/// A co-simulation model exported through [`crate::export_fmu!`].
///
/// The layer owns the value store ([`Values`]) built from [`Model::info`]; it
/// validates every `fmi2Set*` (state, type, causality, finiteness, min/max)
/// before the model sees a value, and answers every `fmi2Get*` from the store,
/// so the model writes its outputs into the store at the end of each step.
pub trait Model: Sized + 'static {
    /// The description: identity, units and variable table (built once per process).
    fn info() -> &'static ModelInfo;

    /// A fresh, uninitialized model (called by `fmi2Instantiate`).
    fn new() -> Self;

    /// Initialization: read parameters and inputs from `store`, validate
    /// physical ranges, build the simulation and write the initial outputs
    /// (and calculated parameters) into `store`.
    ///
    /// Called lazily in Initialization Mode: by the first `fmi2Get*` after a
    /// parameter or input was set (so a master reads real initial values
    /// there) and by `fmi2ExitInitializationMode` only if something was set
    /// since. It may therefore run several times and must replace whatever an
    /// earlier call built; it must not depend on how often it ran.
    fn exit_initialization(
        &mut self,
        setup: &Setup,
        store: &mut Values,
        log: &mut Logger,
    ) -> Result<(), ModelError>;

    /// `fmi2DoStep`: advance from `t` to `t + h` (inputs are in `store`,
    /// constant over the step) and write the outputs into `store`.
    fn do_step(
        &mut self,
        t: f64,
        h: f64,
        store: &mut Values,
        log: &mut Logger,
    ) -> Result<StepOutcome, ModelError>;

    /// Called after a successful `fmi2Set*` during step mode (inputs or
    /// tunable parameters changed) with the value references written.
    ///
    /// An error refuses the set: the layer puts the previous values back into the store and
    /// calls `on_set` again with them (they were accepted before), then returns `fmi2Error`;
    /// the instance stays in Step Mode. So `on_set` validates before it changes the model,
    /// and applying the same values again leaves it as it was.
    fn on_set(
        &mut self,
        _vrs: &[u32],
        _store: &mut Values,
        _log: &mut Logger,
    ) -> Result<(), ModelError> {
        Ok(())
    }

    /// `fmi2GetRealOutputDerivatives`: write into `out[i]` the `orders[i]`-th
    /// time derivative (1 ..= `info().capabilities.max_output_derivative_order`,
    /// checked by the layer) of the Real output `vrs[i]` at the current
    /// communication point. Only called when the capability is declared.
    fn output_derivatives(
        &mut self,
        _vrs: &[u32],
        _orders: &[i32],
        _store: &Values,
        _out: &mut [f64],
    ) -> Result<(), ModelError> {
        Err(ModelError::error(
            "output derivatives are not implemented by this model",
        ))
    }

    /// Serialize everything that is not in the store (integrator state...), with a format
    /// version (see [`crate::saved`]). `&mut`: a model may have to bring its integrator to a
    /// restartable point first.
    fn save_state(&mut self) -> Vec<u8>;

    /// Restore from bytes produced by [`Model::save_state`] of the same model
    /// type; `store` holds the restored values (already range-checked by the layer). Must
    /// validate `bytes` and the store's parameters before mutating `self` (a corrupt or
    /// forged state must leave `self` unchanged). `fmi2DeSerializeFMUstate` runs it on a
    /// fresh [`Model::new`] to validate a state before handing it out.
    fn restore_state(&mut self, bytes: &[u8], store: &Values) -> Result<(), ModelError>;

    /// The model's Model Exchange interface, if it has one (and once it is built: the layer
    /// calls it from the end of initialization on). A model whose table declares continuous
    /// states implements [`ModelExchange`] and returns `Some(self)` here; the default, `None`,
    /// makes every Model Exchange function refuse with a message.
    fn model_exchange(&mut self) -> Option<&mut dyn ModelExchange> {
        None
    }

    /// `fmi2Reset`: back to the freshly instantiated state. The layer resets
    /// the store to the start values itself.
    fn reset(&mut self) {
        *self = Self::new();
    }
}
