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

    /// `fmi2Reset`: back to the freshly instantiated state. The layer resets
    /// the store to the start values itself.
    fn reset(&mut self) {
        *self = Self::new();
    }
}
