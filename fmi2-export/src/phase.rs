//! The FMI 2.0 Co-Simulation call-sequence state machine (FMI 2.0.x, section 4.2.4).

use std::fmt;

/// Where an instance is in its life cycle.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    Instantiated,
    InitializationMode,
    StepComplete,
    /// The last fmi2DoStep returned fmi2Discard; the instance holds the last successful state.
    StepFailed,
    Terminated,
    /// A panic was caught: only fmi2FreeInstance is allowed.
    Fatal,
}

impl Phase {
    const fn bit(self) -> u8 {
        1 << (self as u8)
    }

    pub fn to_byte(self) -> u8 {
        self as u8
    }

    pub fn from_byte(b: u8) -> Option<Phase> {
        use Phase::*;
        [
            Instantiated,
            InitializationMode,
            StepComplete,
            StepFailed,
            Terminated,
            Fatal,
        ]
        .into_iter()
        .find(|p| p.to_byte() == b)
    }
}

impl fmt::Display for Phase {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Phase::Instantiated => "Instantiated",
            Phase::InitializationMode => "InitializationMode",
            Phase::StepComplete => "StepComplete",
            Phase::StepFailed => "StepFailed",
            Phase::Terminated => "Terminated",
            Phase::Fatal => "Fatal",
        })
    }
}

/// A set of phases in which a function may be called.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Allowed(u8);

impl Allowed {
    pub const fn of(phases: &[Phase]) -> Allowed {
        let mut bits = 0;
        let mut i = 0;
        while i < phases.len() {
            bits |= phases[i].bit();
            i += 1;
        }
        Allowed(bits)
    }

    pub const fn contains(self, phase: Phase) -> bool {
        self.0 & phase.bit() != 0
    }
}

use Phase::*;

// Which call is allowed in which phase. fmi2CancelStep and the fmi2DoStepStatus query need
// the asynchronous "StepInProgress" phase, which this layer never enters.
pub const SET_DEBUG_LOGGING: Allowed = Allowed::of(&[
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
]);
pub const SETUP_EXPERIMENT: Allowed = Allowed::of(&[Instantiated]);
pub const ENTER_INITIALIZATION_MODE: Allowed = Allowed::of(&[Instantiated]);
pub const EXIT_INITIALIZATION_MODE: Allowed = Allowed::of(&[InitializationMode]);
pub const TERMINATE: Allowed = Allowed::of(&[StepComplete, StepFailed]);
pub const RESET: Allowed = Allowed::of(&[
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
]);
pub const GET_VALUES: Allowed =
    Allowed::of(&[InitializationMode, StepComplete, StepFailed, Terminated]);
pub const SET_VALUES: Allowed = Allowed::of(&[Instantiated, InitializationMode, StepComplete]);
pub const FMU_STATE: Allowed = Allowed::of(&[
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
]);
pub const SET_INPUT_DERIVATIVES: Allowed =
    Allowed::of(&[Instantiated, InitializationMode, StepComplete]);
pub const GET_OUTPUT_DERIVATIVES: Allowed = Allowed::of(&[StepComplete, StepFailed, Terminated]);
pub const DIRECTIONAL_DERIVATIVE: Allowed =
    Allowed::of(&[InitializationMode, StepComplete, StepFailed, Terminated]);
pub const DO_STEP: Allowed = Allowed::of(&[StepComplete]);
pub const CANCEL_STEP: Allowed = Allowed::of(&[]);
pub const GET_STATUS: Allowed = Allowed::of(&[StepComplete, StepFailed, Terminated]);
pub const FREE_INSTANCE: Allowed = Allowed::of(&[
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
    Fatal,
]);
