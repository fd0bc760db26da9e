//! The FMI 2.0 Co-Simulation calling-sequence table (section 4.2.4): per
//! function, the states in which a call is legal. The runtime's states are
//! FMI 2.0's own, so the names are the standard's.

use crate::state_machine::{FmiState, States, Table, LIVE};
use FmiState::*;

/// Values may be read for debugging even after a failure (standard table,
/// footnotes 7 and 8).
pub const GET_VALUES: States = States::of(&[
    InitializationMode,
    StepComplete,
    StepFailed,
    StepCanceled,
    Terminated,
    Error,
]);
pub const SET_VALUES: States = States::of(&[Instantiated, InitializationMode, StepComplete]);
pub const GET_DIRECTIONAL_DERIVATIVE: States = GET_VALUES;
pub const SET_REAL_INPUT_DERIVATIVES: States =
    States::of(&[Instantiated, InitializationMode, StepComplete]);
pub const GET_REAL_OUTPUT_DERIVATIVES: States =
    States::of(&[StepComplete, StepFailed, StepCanceled, Terminated, Error]);
/// Only legal in StepInProgress, which this FMU never enters.
pub const CANCEL_STEP: States = States::of(&[]);

pub const TABLE: Table = Table {
    set_debug_logging: LIVE,
    setup_experiment: States::of(&[Instantiated]),
    enter_initialization_mode: States::of(&[Instantiated]),
    exit_initialization_mode: States::of(&[InitializationMode]),
    // The standard lists StepComplete and StepFailed; Error is added because
    // after fmi2Error an importer may still terminate (FMI-CHECKLIST), and
    // StepCanceled is where a canceled step would end up.
    terminate: States::of(&[StepComplete, StepFailed, StepCanceled, Error]),
    reset: LIVE,
    get_values: GET_VALUES,
    set_values: SET_VALUES,
    fmu_state: LIVE,
    set_fmu_state: LIVE,
    do_step: States::of(&[StepComplete]),
    get_status: States::of(&[StepComplete, StepFailed, Terminated]),
};

/// The standard's names of the states.
pub fn state_name(s: FmiState) -> &'static str {
    s.name()
}
