//! The FMI 2.0 Co-Simulation state machine as a bitmask, with one mask of
//! allowed states per `fmi2*` function (after Reference-FMUs `model.h`).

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

pub mod mask {
    use super::*;
    pub const GET_TYPES_PLATFORM: u32 = START_AND_END
        | INSTANTIATED
        | INIT
        | STEP_COMPLETE
        | STEP_IN_PROGRESS
        | STEP_FAILED
        | STEP_CANCELED
        | TERMINATED
        | ERROR;
    pub const GET_VERSION: u32 = GET_TYPES_PLATFORM;
    pub const SET_DEBUG_LOGGING: u32 = INSTANTIATED
        | INIT
        | STEP_COMPLETE
        | STEP_IN_PROGRESS
        | STEP_FAILED
        | STEP_CANCELED
        | TERMINATED
        | ERROR;
    pub const INSTANTIATE: u32 = START_AND_END;
    pub const FREE_INSTANCE: u32 = INSTANTIATED
        | INIT
        | STEP_COMPLETE
        | STEP_FAILED
        | STEP_CANCELED
        | TERMINATED
        | ERROR
        | State::Fatal as u32;
    pub const SETUP_EXPERIMENT: u32 = INSTANTIATED;
    pub const ENTER_INITIALIZATION_MODE: u32 = INSTANTIATED;
    pub const EXIT_INITIALIZATION_MODE: u32 = INIT;
    pub const TERMINATE: u32 = STEP_COMPLETE | STEP_FAILED;
    pub const RESET: u32 =
        INSTANTIATED | INIT | STEP_COMPLETE | STEP_FAILED | STEP_CANCELED | TERMINATED | ERROR;
    pub const GET: u32 = INIT | STEP_COMPLETE | STEP_FAILED | STEP_CANCELED | TERMINATED | ERROR;
    pub const SET: u32 = INSTANTIATED | INIT | STEP_COMPLETE;
    pub const GET_FMU_STATE: u32 =
        INSTANTIATED | INIT | STEP_COMPLETE | STEP_FAILED | STEP_CANCELED | TERMINATED;
    pub const SET_FMU_STATE: u32 = GET_FMU_STATE;
    pub const FREE_FMU_STATE: u32 = GET_FMU_STATE | ERROR;
    pub const SERIALIZED_FMU_STATE_SIZE: u32 = GET_FMU_STATE | ERROR;
    pub const SERIALIZE_FMU_STATE: u32 = GET_FMU_STATE | ERROR;
    pub const DESERIALIZE_FMU_STATE: u32 = GET_FMU_STATE;
    pub const GET_DIRECTIONAL_DERIVATIVE: u32 =
        INIT | STEP_COMPLETE | STEP_FAILED | STEP_CANCELED | TERMINATED | ERROR;
    pub const SET_REAL_INPUT_DERIVATIVES: u32 = INSTANTIATED | INIT | STEP_COMPLETE;
    pub const GET_REAL_OUTPUT_DERIVATIVES: u32 =
        STEP_COMPLETE | STEP_FAILED | STEP_CANCELED | TERMINATED | ERROR;
    pub const DO_STEP: u32 = STEP_COMPLETE;
    pub const CANCEL_STEP: u32 = STEP_IN_PROGRESS;
    pub const GET_STATUS: u32 = STEP_COMPLETE | STEP_IN_PROGRESS | STEP_FAILED | TERMINATED;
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
        for b in 0..10 {
            assert_eq!(State::from_u8(b).unwrap().to_u8(), b);
        }
        assert!(State::from_u8(10).is_none());
    }
}
