//! A mirror of the FMI 2.0 Co-Simulation state machine (FMI 2.0.4 §4.2.4, the table of the
//! functions allowed per state, and §2.1.3 for the Error state), written from the standard,
//! independently of the export layer's own masks. The fuzzer tracks a *set* of states the
//! instance may be in: after fmi2Error the standard puts the instance in Error, and an FMU that
//! refuses a call without changing state is also accepted, so both stay possible until a call
//! that tells them apart.

pub type States = u16;

pub const START_END: States = 1 << 0;
pub const INSTANTIATED: States = 1 << 1;
pub const INIT: States = 1 << 2;
pub const STEP_COMPLETE: States = 1 << 3;
pub const STEP_IN_PROGRESS: States = 1 << 4;
pub const STEP_FAILED: States = 1 << 5;
pub const STEP_CANCELED: States = 1 << 6;
pub const TERMINATED: States = 1 << 7;
pub const ERROR: States = 1 << 8;
pub const FATAL: States = 1 << 9;

/// States in which an instance exists and its FMU states may be handled, including Error
/// (§2.1.3: after fmi2Error a stored state may be restored; freeing is always allowed).
pub const ALIVE: States =
    INSTANTIATED | INIT | STEP_COMPLETE | STEP_FAILED | STEP_CANCELED | TERMINATED | ERROR;

/// The functions the fuzzer calls, one allowed-state mask each (§4.2.4).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Func {
    Instantiate,
    FreeInstance,
    SetDebugLogging,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    Get,
    Set,
    GetFmuState,
    SetFmuState,
    FreeFmuState,
    SerializedSize,
    Serialize,
    Deserialize,
    DirectionalDerivative,
    DoStep,
    GetStatus,
    SetInputDerivatives,
    GetOutputDerivatives,
}

impl Func {
    pub fn mask(self) -> States {
        use Func::*;
        match self {
            Instantiate => START_END,
            // Every state but start/end and Fatal (§4.2.4: fmi2FreeInstance, fmi2Reset and
            // the FMU-state functions in all states of an existing, non-fatal instance).
            FreeInstance | Reset | GetFmuState | SetFmuState | FreeFmuState | SerializedSize
            | Serialize | Deserialize => ALIVE,
            SetDebugLogging => ALIVE | STEP_IN_PROGRESS,
            SetupExperiment | EnterInitializationMode => INSTANTIATED,
            ExitInitializationMode => INIT,
            Terminate => STEP_COMPLETE | STEP_FAILED,
            Get | DirectionalDerivative => {
                INIT | STEP_COMPLETE | STEP_FAILED | STEP_CANCELED | TERMINATED | ERROR
            }
            Set | SetInputDerivatives => INSTANTIATED | INIT | STEP_COMPLETE,
            GetOutputDerivatives => {
                STEP_COMPLETE | STEP_FAILED | STEP_CANCELED | TERMINATED | ERROR
            }
            DoStep => STEP_COMPLETE,
            GetStatus => STEP_COMPLETE | STEP_IN_PROGRESS | STEP_FAILED | TERMINATED,
        }
    }
}

/// Status sets: bit `s` for fmi2Status `s` (OK 0 … Pending 5).
pub type Statuses = u8;
pub const OK: Statuses = 1 << 0;
pub const WARNING: Statuses = 1 << 1;
pub const DISCARD: Statuses = 1 << 2;
pub const ERR: Statuses = 1 << 3;

pub fn status_name(s: u32) -> &'static str {
    match s {
        0 => "OK",
        1 => "Warning",
        2 => "Discard",
        3 => "Error",
        4 => "Fatal",
        5 => "Pending",
        _ => "(invalid status)",
    }
}

pub fn statuses_name(set: Statuses) -> String {
    (0..6)
        .filter(|s| set & (1 << s) != 0)
        .map(status_name)
        .collect::<Vec<_>>()
        .join("|")
}

pub fn states_name(set: States) -> String {
    const NAMES: [&str; 10] = [
        "StartAndEnd",
        "Instantiated",
        "InitializationMode",
        "StepComplete",
        "StepInProgress",
        "StepFailed",
        "StepCanceled",
        "Terminated",
        "Error",
        "Fatal",
    ];
    (0..10)
        .filter(|b| set & (1 << b) != 0)
        .map(|b| NAMES[b])
        .collect::<Vec<_>>()
        .join("|")
}

/// Each state of `set` on its own.
pub fn each(set: States) -> impl Iterator<Item = States> {
    (0..10).map(|b| 1 << b).filter(move |s| set & s != 0)
}

/// The state after `f` returned `status` in state `from` (one state), when `f` was legal
/// there and `ok_to` is where an accepted call leads. An illegal or failed call leads to Error
/// or leaves the state as it was; Fatal to Fatal.
pub fn next(from: States, f: Func, status: u32, ok_to: States) -> States {
    let legal = f.mask() & from != 0;
    match status {
        0 | 1 if legal => ok_to,
        2 if legal && f == Func::DoStep => STEP_FAILED | TERMINATED,
        2 => from,
        3 => from | ERROR,
        4 => FATAL,
        _ => from,
    }
}
