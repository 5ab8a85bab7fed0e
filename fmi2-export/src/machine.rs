//! The version-free state machine: the states an FMU instance passes through and the sets of
//! states each function is allowed in. FMI 2.0.4 §4.2.4 and FMI 3.0 §4.2 (Co-Simulation without
//! event mode) describe the same machine under two sets of names: FMI 2's `stepComplete` is FMI
//! 3's `stepMode`; `stepFailed` and `stepCanceled` exist in FMI 2 only and are never produced.

/// The states of FMI 2.0.4 §4.2.4 for Co-Simulation (stepInProgress never occurs: steps are
/// synchronous).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum MachineState {
    /// After `fmi2Instantiate` or `fmi2Reset`.
    Instantiated = 0,
    /// Between `fmi2EnterInitializationMode` and `fmi2ExitInitializationMode`.
    InitializationMode = 1,
    /// Ready for `fmi2DoStep`.
    StepComplete = 2,
    /// A step returned `fmi2Discard` (not produced by this wrapper, kept for the masks).
    StepFailed = 3,
    /// A step was cancelled (not produced by this wrapper, kept for the masks).
    StepCanceled = 4,
    /// After `fmi2Terminate`.
    Terminated = 5,
    /// A call returned `fmi2Error`.
    Error = 6,
    /// A call returned `fmi2Fatal`.
    Fatal = 7,
}

impl MachineState {
    /// Name used in messages (the standard's spelling).
    pub fn name(self) -> &'static str {
        match self {
            MachineState::Instantiated => "instantiated",
            MachineState::InitializationMode => "initializationMode",
            MachineState::StepComplete => "stepComplete",
            MachineState::StepFailed => "stepFailed",
            MachineState::StepCanceled => "stepCanceled",
            MachineState::Terminated => "terminated",
            MachineState::Error => "error",
            MachineState::Fatal => "fatal",
        }
    }

    /// From its `repr(u8)` code.
    pub fn from_code(code: u8) -> Option<Self> {
        use MachineState::*;
        [
            Instantiated,
            InitializationMode,
            StepComplete,
            StepFailed,
            StepCanceled,
            Terminated,
            Error,
            Fatal,
        ]
        .get(code as usize)
        .copied()
    }

    pub(crate) fn bit(self) -> u16 {
        1 << self as u8
    }
}

/// Sets of states in which a function may be called.
pub(crate) mod mask {
    use super::MachineState::*;
    const fn b(s: super::MachineState) -> u16 {
        1 << s as u8
    }
    pub const ANY_BUT_FATAL: u16 = b(Instantiated)
        | b(InitializationMode)
        | b(StepComplete)
        | b(StepFailed)
        | b(StepCanceled)
        | b(Terminated)
        | b(Error);
    pub const INSTANTIATED: u16 = b(Instantiated);
    pub const INITIALIZATION: u16 = b(InitializationMode);
    pub const TERMINATE: u16 = b(StepComplete) | b(StepFailed);
    pub const GET: u16 = b(InitializationMode)
        | b(StepComplete)
        | b(StepFailed)
        | b(StepCanceled)
        | b(Terminated)
        | b(Error);
    pub const SET: u16 = b(Instantiated) | b(InitializationMode) | b(StepComplete);
    pub const SET_INPUT_DERIVATIVES: u16 = SET;
    pub const GET_OUTPUT_DERIVATIVES: u16 =
        b(StepComplete) | b(StepFailed) | b(StepCanceled) | b(Terminated) | b(Error);
    pub const DO_STEP: u16 = b(StepComplete);
    /// Only while an asynchronous step is pending, which never happens here.
    pub const CANCEL_STEP: u16 = 0;
    pub const GET_STATUS: u16 = b(StepComplete) | b(StepFailed) | b(Terminated);
}
