//! The one adapter from "one-step physics with a saved state" to an FMU [`Model`].
//!
//! A physics model whose integrator is one-step (the Rosenbrock models of the thermal and
//! power FMUs) is wrapped by implementing [`OneStepPhysics`]; [`OneStep`] then provides
//! `new`, initialization, `do_step`, `on_set` and the versioned `save_state` /
//! `restore_state`. A snapshot is a plain copy of the physics state, so continuing and
//! restoring follow the same path (bit-identical).

use serde::de::DeserializeOwned;
use serde::Serialize;

use crate::log::Logger;
use crate::model::{Model, ModelError, ModelExchange, Setup, StepOutcome};
use crate::saved;
use crate::store::Values;
use crate::variable::ModelInfo;

/// A running one-step simulation, built from the parameters in the store.
pub trait OneStepPhysics: Sized + 'static {
    /// The model description (the binding's variable table).
    fn info() -> &'static ModelInfo;

    /// What a saved state holds besides the store.
    type Saved: Serialize + DeserializeOwned;
    /// Format version of [`OneStepPhysics::Saved`]: bump it when the type changes.
    const STATE_VERSION: u32;

    /// The simulation from the parameters and inputs in the store (Initialization Mode;
    /// may run several times, see [`Model::exit_initialization`]).
    fn build(setup: &Setup, store: &Values, log: &mut Logger) -> Result<Self, ModelError>;

    /// Inputs set in step mode: they act from the current communication point.
    fn set_inputs(&mut self, store: &Values, log: &mut Logger) -> Result<(), ModelError>;

    /// Advances from `t` to `t + h` with the inputs in the store.
    fn step(
        &mut self,
        t: f64,
        h: f64,
        store: &Values,
        log: &mut Logger,
    ) -> Result<StepOutcome, ModelError>;

    /// Every output into the store.
    fn write_outputs(&self, store: &mut Values);

    /// The state to save.
    fn save(&self) -> Self::Saved;

    /// A simulation from the store's parameters and a saved state (validated).
    fn restore(store: &Values, saved: Self::Saved) -> Result<Self, ModelError>;

    /// Its Model Exchange interface, if the table declares continuous states (see
    /// [`Model::model_exchange`]).
    fn model_exchange(&mut self) -> Option<&mut dyn ModelExchange> {
        None
    }
}

/// The FMU model of a [`OneStepPhysics`]: the simulation exists from
/// `fmi2ExitInitializationMode` on.
pub struct OneStep<P>(Option<P>);

impl<P: OneStepPhysics> OneStep<P> {
    /// The simulation, once initialized.
    pub fn physics(&self) -> Option<&P> {
        self.0.as_ref()
    }
}

impl<P: OneStepPhysics> Model for OneStep<P> {
    fn info() -> &'static ModelInfo {
        P::info()
    }

    fn new() -> Self {
        OneStep(None)
    }

    fn exit_initialization(
        &mut self,
        setup: &Setup,
        store: &mut Values,
        log: &mut Logger,
    ) -> Result<(), ModelError> {
        let p = P::build(setup, store, log)?;
        p.write_outputs(store);
        self.0 = Some(p);
        Ok(())
    }

    fn do_step(
        &mut self,
        t: f64,
        h: f64,
        store: &mut Values,
        log: &mut Logger,
    ) -> Result<StepOutcome, ModelError> {
        let p = self.0.as_mut().ok_or_else(|| {
            ModelError::error(format!("{}: not initialized", P::info().model_identifier))
        })?;
        let outcome = p.step(t, h, store, log)?;
        p.write_outputs(store);
        Ok(outcome)
    }

    fn on_set(
        &mut self,
        _vrs: &[u32],
        store: &mut Values,
        log: &mut Logger,
    ) -> Result<(), ModelError> {
        // Inputs apply from the current communication point; the outputs with direct
        // feedthrough follow at once.
        if let Some(p) = self.0.as_mut() {
            p.set_inputs(store, log)?;
            p.write_outputs(store);
        }
        Ok(())
    }

    fn model_exchange(&mut self) -> Option<&mut dyn ModelExchange> {
        self.0.as_mut().and_then(P::model_exchange)
    }

    fn save_state(&mut self) -> Vec<u8> {
        saved::encode(P::STATE_VERSION, &self.0.as_ref().map(P::save))
    }

    fn restore_state(&mut self, bytes: &[u8], store: &Values) -> Result<(), ModelError> {
        let name = P::info().model_identifier;
        let saved: Option<P::Saved> = saved::decode(name, P::STATE_VERSION, bytes)?;
        // A fresh simulation from the state's parameters, then the snapshot: `self` is only
        // changed when everything worked.
        self.0 = saved.map(|s| P::restore(store, s)).transpose()?;
        Ok(())
    }
}
