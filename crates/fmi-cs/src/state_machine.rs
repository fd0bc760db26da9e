//! The states of an instance, shared by both faces, and the table type in
//! which each face says per operation in which states a call is legal.
//!
//! The states are those of FMI 2.0 section 4.2.4; FMI 3.0 Co-Simulation
//! without event mode has the same ones under other names (StepComplete is
//! FMI 3.0's Step Mode; see `fmi3::state_table`). StepInProgress does not
//! exist here: stepping is always synchronous. StepCanceled is kept for
//! completeness of the tables but cannot be reached for the same reason.

use super::model::{Causality, Variability, Variable};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum FmiState {
    StartAndEnd = 0,
    Instantiated = 1,
    InitializationMode = 2,
    StepComplete = 3,
    /// fmi2DoStep returned fmi2Discard (the standard's "stepFailed").
    StepFailed = 4,
    StepCanceled = 5,
    Terminated = 6,
    /// A function returned fmi2Error: only reset, terminate, FMU-state
    /// restore, get (for debugging) and free remain.
    Error = 7,
    /// A function returned fmi2Fatal (a panic): only fmi2FreeInstance.
    Fatal = 8,
}

impl FmiState {
    pub fn name(self) -> &'static str {
        match self {
            FmiState::StartAndEnd => "StartAndEnd",
            FmiState::Instantiated => "Instantiated",
            FmiState::InitializationMode => "InitializationMode",
            FmiState::StepComplete => "StepComplete",
            FmiState::StepFailed => "StepFailed",
            FmiState::StepCanceled => "StepCanceled",
            FmiState::Terminated => "Terminated",
            FmiState::Error => "Error",
            FmiState::Fatal => "Fatal",
        }
    }

    /// Decode a state stored in a serialized FMU state. Only states an FMU
    /// state can be taken in are accepted (never StartAndEnd or Fatal).
    pub fn from_stored(code: u8) -> Option<FmiState> {
        Some(match code {
            1 => FmiState::Instantiated,
            2 => FmiState::InitializationMode,
            3 => FmiState::StepComplete,
            4 => FmiState::StepFailed,
            5 => FmiState::StepCanceled,
            6 => FmiState::Terminated,
            7 => FmiState::Error,
            _ => return None,
        })
    }

    const fn bit(self) -> u16 {
        1 << (self as u16)
    }
}

/// A set of states.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct States(u16);

impl States {
    pub const fn of(states: &[FmiState]) -> States {
        let mut bits = 0;
        let mut i = 0;
        while i < states.len() {
            bits |= states[i].bit();
            i += 1;
        }
        States(bits)
    }

    #[inline]
    pub fn contains(self, s: FmiState) -> bool {
        self.0 & s.bit() != 0
    }
}

use FmiState::*;

/// Every state an instance can be used in (not before it exists, not after a
/// fatal error).
pub const LIVE: States = States::of(&[
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    StepCanceled,
    Terminated,
    Error,
]);

/// Per operation of the runtime, the states in which a face allows it. Each
/// face (`fmi2::state_table`, `fmi3::state_table`) fills one from its
/// standard's calling-sequence table; the runtime checks every call against
/// it before doing anything.
#[derive(Clone, Copy, Debug)]
pub struct Table {
    pub set_debug_logging: States,
    pub setup_experiment: States,
    pub enter_initialization_mode: States,
    pub exit_initialization_mode: States,
    pub terminate: States,
    pub reset: States,
    pub get_values: States,
    /// Which variables may be set in these states is decided by `may_set`.
    pub set_values: States,
    /// Get, free, size, serialize and deserialize FMU states.
    pub fmu_state: States,
    /// Restore an FMU state.
    pub set_fmu_state: States,
    pub do_step: States,
    pub get_status: States,
}

/// Whether `var` may be set in `state` (FMI 2.0 section 4.2.4, footnotes 1-3
/// of the calling-sequence table; FMI 3.0 section 4.2's table says the same
/// for the variables this layer has). `set_values` is the face's set of
/// states in which any Set is legal. `Err` carries the reason for the
/// message.
pub fn may_set(var: &Variable, state: FmiState, set_values: States) -> Result<(), &'static str> {
    match var.causality {
        Causality::Output => Err("is an output; outputs are computed by the FMU and cannot be set"),
        Causality::Input => {
            if set_values.contains(state) {
                Ok(())
            } else {
                Err("is an input and cannot be set in this state")
            }
        }
        Causality::Parameter => match (var.variability, state) {
            (_, Instantiated | InitializationMode) => Ok(()),
            (Variability::Tunable, StepComplete) => Ok(()),
            (Variability::Fixed, _) => {
                Err("is a fixed parameter; it can only be set before initialization mode is exited")
            }
            _ => Err("is a parameter and cannot be set in this state"),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::VarType;

    const SET_VALUES: States = States::of(&[Instantiated, InitializationMode, StepComplete]);

    fn may_set(var: &Variable, state: FmiState) -> Result<(), &'static str> {
        super::may_set(var, state, SET_VALUES)
    }

    fn var(c: Causality, v: Variability) -> Variable {
        Variable {
            name: "v".into(),
            vr: 0,
            ty: VarType::Real,
            causality: c,
            variability: v,
            unit: "",
            description: String::new(),
        }
    }

    #[test]
    fn set_permissions_follow_the_standard_table() {
        let fixed = var(Causality::Parameter, Variability::Fixed);
        let tunable = var(Causality::Parameter, Variability::Tunable);
        let input = var(Causality::Input, Variability::Continuous);
        let output = var(Causality::Output, Variability::Continuous);
        for s in [Instantiated, InitializationMode] {
            assert!(may_set(&fixed, s).is_ok());
            assert!(may_set(&tunable, s).is_ok());
            assert!(may_set(&input, s).is_ok());
            assert!(may_set(&output, s).is_err());
        }
        assert!(may_set(&fixed, StepComplete).is_err());
        assert!(may_set(&tunable, StepComplete).is_ok());
        assert!(may_set(&input, StepComplete).is_ok());
        assert!(may_set(&output, StepComplete).is_err());
        assert!(!SET_VALUES.contains(Terminated));
    }

    #[test]
    fn stored_states_round_trip() {
        for s in [
            Instantiated,
            InitializationMode,
            StepComplete,
            StepFailed,
            StepCanceled,
            Terminated,
            Error,
        ] {
            assert_eq!(FmiState::from_stored(s as u8), Some(s));
        }
        assert_eq!(FmiState::from_stored(StartAndEnd as u8), None);
        assert_eq!(FmiState::from_stored(Fatal as u8), None);
        assert_eq!(FmiState::from_stored(200), None);
    }
}
