//! The FMI 2.0 state machine of both interfaces as a bitmask, with one mask of allowed states
//! per `fmi2*` function (FMI 2.0.4 §4.2.4 for Co-Simulation, §3.2.3 for Model Exchange; see
//! [`mask`]). A Co-Simulation instance lives in the Step* states, a Model Exchange instance in
//! EventMode and ContinuousTimeMode; the states before and after (Instantiated,
//! InitializationMode, Terminated, Error, Fatal) are shared, so one mask per function serves
//! both.

/// One state of an instance (a single bit).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum State {
    StartAndEnd = 1 << 0,
    Instantiated = 1 << 1,
    InitializationMode = 1 << 2,
    StepComplete = 1 << 3,
    StepInProgress = 1 << 4,
    StepFailed = 1 << 5,
    StepCanceled = 1 << 6,
    Terminated = 1 << 7,
    Error = 1 << 8,
    Fatal = 1 << 9,
    /// Model Exchange (§3.2.3): discrete states may change (after fmi2ExitInitializationMode,
    /// fmi2EnterEventMode).
    EventMode = 1 << 10,
    /// Model Exchange (§3.2.3): the master integrates the continuous states.
    ContinuousTimeMode = 1 << 11,
}

impl State {
    pub fn bit(self) -> u32 {
        self as u32
    }
    pub(crate) fn to_u8(self) -> u8 {
        (self as u32).trailing_zeros() as u8
    }
    pub(crate) fn from_u8(b: u8) -> Option<State> {
        use State::*;
        [
            StartAndEnd,
            Instantiated,
            InitializationMode,
            StepComplete,
            StepInProgress,
            StepFailed,
            StepCanceled,
            Terminated,
            Error,
            Fatal,
            EventMode,
            ContinuousTimeMode,
        ]
        .get(b as usize)
        .copied()
    }
}

const START_AND_END: u32 = State::StartAndEnd as u32;
const INSTANTIATED: u32 = State::Instantiated as u32;
const INIT: u32 = State::InitializationMode as u32;
const STEP_COMPLETE: u32 = State::StepComplete as u32;
const STEP_IN_PROGRESS: u32 = State::StepInProgress as u32;
const STEP_FAILED: u32 = State::StepFailed as u32;
const STEP_CANCELED: u32 = State::StepCanceled as u32;
const TERMINATED: u32 = State::Terminated as u32;
const ERROR: u32 = State::Error as u32;
const EVENT: u32 = State::EventMode as u32;
const CONTINUOUS: u32 = State::ContinuousTimeMode as u32;
/// The two states of an initialized Model Exchange instance.
const ME: u32 = EVENT | CONTINUOUS;

/// One mask of allowed states per function, checked against the table of FMI 2.0.4 §4.2.4
/// ("State Machine of Calling Sequence from Master to Slave": one row per function, one column
/// per state) and §2.1.3 (status codes: after `fmi2Error` a master may restore a state taken
/// before with `fmi2SetFMUstate`, or reset or free the instance; after `fmi2Fatal` nothing but
/// freeing it). The masks equal the Reference FMUs' (`src/fmi2Functions.c`, `MASK_fmi2*`, the
/// Co-Simulation columns) except where a comment says otherwise.
pub mod mask {
    use super::*;
    /// §4.2.4: every state but Fatal.
    pub const GET_TYPES_PLATFORM: u32 = START_AND_END
        | INSTANTIATED
        | INIT
        | ME
        | STEP_COMPLETE
        | STEP_IN_PROGRESS
        | STEP_FAILED
        | STEP_CANCELED
        | TERMINATED
        | ERROR;
    /// §4.2.4: as fmi2GetTypesPlatform.
    pub const GET_VERSION: u32 = GET_TYPES_PLATFORM;
    /// §4.2.4: every state of an instance but Fatal (Error included, to log more).
    pub const SET_DEBUG_LOGGING: u32 = INSTANTIATED
        | INIT
        | ME
        | STEP_COMPLETE
        | STEP_IN_PROGRESS
        | STEP_FAILED
        | STEP_CANCELED
        | TERMINATED
        | ERROR;
    /// §4.2.4: only before any instance exists.
    pub const INSTANTIATE: u32 = START_AND_END;
    /// §4.2.4: every state of an instance but StepInProgress (which this layer never enters)
    /// and Fatal; §2.1.3 forbids every call after fmi2Fatal, but freeing the instance is what a
    /// master does then, so this layer also frees in Fatal (it does not leak).
    pub const FREE_INSTANCE: u32 = INSTANTIATED
        | INIT
        | ME
        | STEP_COMPLETE
        | STEP_FAILED
        | STEP_CANCELED
        | TERMINATED
        | ERROR
        | State::Fatal as u32;
    /// §4.2.4: Instantiated only.
    pub const SETUP_EXPERIMENT: u32 = INSTANTIATED;
    /// §4.2.4: Instantiated only.
    pub const ENTER_INITIALIZATION_MODE: u32 = INSTANTIATED;
    /// §4.2.4: Initialization Mode only.
    pub const EXIT_INITIALIZATION_MODE: u32 = INIT;
    /// §4.2.4: StepComplete and StepFailed (not after fmi2Error: §2.1.3); §3.2.3: EventMode
    /// and ContinuousTimeMode.
    pub const TERMINATE: u32 = STEP_COMPLETE | STEP_FAILED | ME;
    /// §4.2.4 and §2.1.3: every state of an instance but StepInProgress and Fatal (Error
    /// included: reset is the way out of it).
    pub const RESET: u32 =
        INSTANTIATED | INIT | ME | STEP_COMPLETE | STEP_FAILED | STEP_CANCELED | TERMINATED | ERROR;
    /// §4.2.4 (fmi2GetReal/Integer/Boolean/String): from Initialization Mode on, Error
    /// included (a master may read what the instance holds after an error); §3.2.3: also
    /// EventMode and ContinuousTimeMode.
    pub const GET: u32 =
        INIT | ME | STEP_COMPLETE | STEP_FAILED | STEP_CANCELED | TERMINATED | ERROR;
    /// §4.2.4 (fmi2SetReal/Integer/Boolean/String): Instantiated, Initialization Mode and
    /// StepComplete; which variables may be set in which of them is causality's and
    /// variability's (§2.2.7), checked per variable; §3.2.3: also EventMode (inputs and
    /// tunable parameters) and ContinuousTimeMode (continuous inputs only).
    pub const SET: u32 = INSTANTIATED | INIT | ME | STEP_COMPLETE;
    /// §4.2.4 and §2.1.3: every state of an instance but StepInProgress and Fatal, Error
    /// included: a master may keep the state it failed in (for a look at it).
    /// §3.2.3: also EventMode and ContinuousTimeMode.
    pub const GET_FMU_STATE: u32 =
        INSTANTIATED | INIT | ME | STEP_COMPLETE | STEP_FAILED | STEP_CANCELED | TERMINATED | ERROR;
    /// §2.1.3: "If one of the functions returns fmi2Error, it can be tried to restart the
    /// simulation from a formerly stored FMU state by calling fmi2SetFMUstate"; §4.2.4: as
    /// fmi2GetFMUstate, Error included.
    pub const SET_FMU_STATE: u32 = GET_FMU_STATE;
    /// §4.2.4: as fmi2GetFMUstate.
    pub const FREE_FMU_STATE: u32 = GET_FMU_STATE;
    /// §4.2.4: as fmi2GetFMUstate.
    pub const SERIALIZED_FMU_STATE_SIZE: u32 = GET_FMU_STATE;
    /// §4.2.4: as fmi2GetFMUstate.
    pub const SERIALIZE_FMU_STATE: u32 = GET_FMU_STATE;
    /// §4.2.4: as fmi2GetFMUstate (a state to restore after fmi2Error may come from a file).
    pub const DESERIALIZE_FMU_STATE: u32 = GET_FMU_STATE;
    /// §4.2.4: as the get functions.
    pub const GET_DIRECTIONAL_DERIVATIVE: u32 = GET;
    /// §4.2.4: Instantiated, Initialization Mode and StepComplete (Co-Simulation only).
    pub const SET_REAL_INPUT_DERIVATIVES: u32 = INSTANTIATED | INIT | STEP_COMPLETE;
    /// §4.2.4: after initialization, Error included.
    pub const GET_REAL_OUTPUT_DERIVATIVES: u32 =
        STEP_COMPLETE | STEP_FAILED | STEP_CANCELED | TERMINATED | ERROR;
    /// §4.2.4: StepComplete only.
    pub const DO_STEP: u32 = STEP_COMPLETE;
    /// §4.2.4: StepInProgress only (never entered: fmi2DoStep never returns fmi2Pending).
    pub const CANCEL_STEP: u32 = STEP_IN_PROGRESS;
    /// §4.2.4 (fmi2GetStatus, fmi2Get{Real,Integer,Boolean,String}Status): StepComplete,
    /// StepInProgress, StepFailed and Terminated.
    pub const GET_STATUS: u32 = STEP_COMPLETE | STEP_IN_PROGRESS | STEP_FAILED | TERMINATED;

    // ----- Model Exchange: FMI 2.0.4 §3.2.3 (the state table of the ME calling sequence),
    // equal to the Reference FMUs' `MASK_fmi2*` of the Model Exchange functions -----

    /// §3.2.3: EventMode and ContinuousTimeMode (in EventMode: a time event or a state event
    /// the master found, again).
    pub const ENTER_EVENT_MODE: u32 = ME;
    /// §3.2.3: EventMode only.
    pub const NEW_DISCRETE_STATES: u32 = EVENT;
    /// §3.2.3: EventMode only.
    pub const ENTER_CONTINUOUS_TIME_MODE: u32 = EVENT;
    /// §3.2.3: ContinuousTimeMode only.
    pub const COMPLETED_INTEGRATOR_STEP: u32 = CONTINUOUS;
    /// §3.2.3: EventMode and ContinuousTimeMode.
    pub const SET_TIME: u32 = ME;
    /// §3.2.3: ContinuousTimeMode only (in EventMode a state changes through
    /// fmi2NewDiscreteStates).
    pub const SET_CONTINUOUS_STATES: u32 = CONTINUOUS;
    /// §3.2.3: Initialization Mode, EventMode, ContinuousTimeMode, Terminated and Error.
    pub const GET_EVENT_INDICATORS: u32 = INIT | ME | TERMINATED | ERROR;
    /// §3.2.3: as fmi2GetEventIndicators.
    pub const GET_CONTINUOUS_STATES: u32 = GET_EVENT_INDICATORS;
    /// §3.2.3: EventMode, ContinuousTimeMode, Terminated and Error.
    pub const GET_DERIVATIVES: u32 = ME | TERMINATED | ERROR;
    /// §3.2.3: Instantiated, EventMode, ContinuousTimeMode, Terminated and Error.
    pub const GET_NOMINALS_OF_CONTINUOUS_STATES: u32 = INSTANTIATED | ME | TERMINATED | ERROR;
}

/// `Err("<fname>: illegal call sequence")` unless `state` is in `mask`.
pub(crate) fn check(state: State, mask: u32, fname: &str) -> Result<(), String> {
    if state.bit() & mask != 0 {
        Ok(())
    } else {
        Err(format!("{fname}: illegal call sequence (state {state:?})"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn masks() {
        assert!(check(State::StepComplete, mask::DO_STEP, "fmi2DoStep").is_ok());
        let e = check(State::Instantiated, mask::DO_STEP, "fmi2DoStep").unwrap_err();
        assert!(e.starts_with("fmi2DoStep: illegal call sequence"));
        for b in 0..12 {
            assert_eq!(State::from_u8(b).unwrap().to_u8(), b);
        }
        assert!(State::from_u8(12).is_none());
        // a Co-Simulation function is illegal in the Model Exchange states, and back
        for st in [State::EventMode, State::ContinuousTimeMode] {
            assert!(check(st, mask::DO_STEP, "fmi2DoStep").is_err());
            assert!(check(st, mask::GET_STATUS, "fmi2GetStatus").is_err());
            assert!(check(st, mask::GET, "fmi2GetReal").is_ok());
        }
        for m in [
            mask::ENTER_EVENT_MODE,
            mask::NEW_DISCRETE_STATES,
            mask::COMPLETED_INTEGRATOR_STEP,
            mask::SET_TIME,
            mask::SET_CONTINUOUS_STATES,
            mask::GET_DERIVATIVES,
        ] {
            assert!(check(State::StepComplete, m, "f").is_err());
        }
        assert!(check(State::EventMode, mask::SET_CONTINUOUS_STATES, "f").is_err());
        assert!(check(State::ContinuousTimeMode, mask::NEW_DISCRETE_STATES, "f").is_err());
    }
}
