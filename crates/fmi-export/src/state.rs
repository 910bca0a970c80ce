//! The FMI 2.0 Co-Simulation state machine (standard section 4.2.4, the table of which
//! function may be called in which state).

/// A state of an FMU instance. `StepInProgress` and `StepCanceled` exist in the standard for
/// asynchronous steps; this layer always steps synchronously, so an instance never enters
/// them, but the masks name them as the standard does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum Phase {
    Instantiated = 0,
    InitializationMode = 1,
    StepComplete = 2,
    StepInProgress = 3,
    StepFailed = 4,
    StepCanceled = 5,
    Terminated = 6,
    Error = 7,
    Fatal = 8,
}

impl Phase {
    pub const fn bit(self) -> u16 {
        1 << (self as u8)
    }
    pub fn name(self) -> &'static str {
        match self {
            Phase::Instantiated => "Instantiated",
            Phase::InitializationMode => "InitializationMode",
            Phase::StepComplete => "StepComplete",
            Phase::StepInProgress => "StepInProgress",
            Phase::StepFailed => "StepFailed",
            Phase::StepCanceled => "StepCanceled",
            Phase::Terminated => "Terminated",
            Phase::Error => "Error",
            Phase::Fatal => "Fatal",
        }
    }
    pub fn from_u8(v: u8) -> Option<Phase> {
        use Phase::*;
        [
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
        .get(v as usize)
        .copied()
    }
    /// Names of the phases in `mask`, for error messages.
    pub fn names_in(mask: u16) -> String {
        (0..9u8)
            .filter_map(Phase::from_u8)
            .filter(|p| mask & p.bit() != 0)
            .map(Phase::name)
            .collect::<Vec<_>>()
            .join(", ")
    }
}

use Phase as P;
const INST: u16 = P::Instantiated.bit();
const INIT: u16 = P::InitializationMode.bit();
const DONE: u16 = P::StepComplete.bit();
const BUSY: u16 = P::StepInProgress.bit();
const FAIL: u16 = P::StepFailed.bit();
const CANC: u16 = P::StepCanceled.bit();
const TERM: u16 = P::Terminated.bit();
const ERR: u16 = P::Error.bit();

/// Allowed-state masks, one per function (as in the standard's table; the Reference-FMUs use
/// the same masks).
pub mod mask {
    use super::*;
    pub const SET_DEBUG_LOGGING: u16 = INST | INIT | DONE | BUSY | FAIL | CANC | TERM | ERR;
    pub const RESET: u16 = INST | INIT | DONE | FAIL | CANC | TERM | ERR;
    pub const SETUP_EXPERIMENT: u16 = INST;
    pub const ENTER_INIT: u16 = INST;
    pub const EXIT_INIT: u16 = INIT;
    pub const TERMINATE: u16 = DONE | FAIL;
    pub const GET: u16 = INIT | DONE | FAIL | CANC | TERM | ERR;
    pub const SET: u16 = INST | INIT | DONE;
    pub const FMU_STATE: u16 = INST | INIT | DONE | FAIL | CANC | TERM | ERR;
    pub const DIRECTIONAL_DERIVATIVE: u16 = INIT | DONE | FAIL | CANC | TERM | ERR;
    pub const SET_INPUT_DERIVATIVES: u16 = INST | INIT | DONE;
    pub const GET_OUTPUT_DERIVATIVES: u16 = DONE | FAIL | CANC | TERM | ERR;
    pub const DO_STEP: u16 = DONE;
    pub const CANCEL_STEP: u16 = BUSY;
    pub const STATUS: u16 = DONE | BUSY | FAIL | TERM;
}
