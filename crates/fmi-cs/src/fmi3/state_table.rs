//! The FMI 3.0 Co-Simulation state machine (section 4.2, without Event Mode,
//! Configuration Mode or intermediate updates, which this FMU does not
//! offer: hasEventMode="false", no structural parameters,
//! providesIntermediateUpdate="false") as a table of the runtime's states.
//!
//! The runtime's StepComplete is FMI 3.0's Step Mode. A discarded step
//! (fmi3DoStep returns fmi3Discard with terminateSimulation = true) is kept
//! apart as StepFailed, "Step Mode after terminateSimulation": the importer
//! may read values, terminate, reset, restore an FMU state or free, and
//! another fmi3DoStep is refused, as in the FMI 2.0 face.
//!
//! Choices where FMI 3.0 is stricter than FMI 2.0, followed here (section
//! 2.2.3, fmi3Error: "it is possible to restore a previously retrieved FMU
//! state by calling fmi3SetFMUState. Otherwise fmi3FreeInstance or
//! fmi3Reset must be called"): after fmi3Error neither fmi3Terminate nor
//! the getters are legal, only FMU-state operations, fmi3Reset,
//! fmi3SetDebugLogging and fmi3FreeInstance.

use crate::state_machine::{FmiState, States, Table, LIVE};
use FmiState::*;

pub const GET_VALUES: States =
    States::of(&[InitializationMode, StepComplete, StepFailed, Terminated]);
pub const SET_VALUES: States = States::of(&[Instantiated, InitializationMode, StepComplete]);
/// fmi3GetOutputDerivatives: where outputs can be read after a step.
pub const GET_OUTPUT_DERIVATIVES: States = States::of(&[StepComplete, StepFailed, Terminated]);
/// fmi3GetDirectionalDerivative / fmi3GetAdjointDerivative.
pub const GET_DERIVATIVES: States = GET_VALUES;
/// The variable dependencies are static information (the model structure):
/// available in every live state except Error.
pub const GET_DEPENDENCIES: States = States::of(&[
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
]);

pub const TABLE: Table = Table {
    set_debug_logging: LIVE,
    // fmi3EnterInitializationMode carries the experiment.
    setup_experiment: States::of(&[Instantiated]),
    enter_initialization_mode: States::of(&[Instantiated]),
    exit_initialization_mode: States::of(&[InitializationMode]),
    terminate: States::of(&[StepComplete, StepFailed]),
    reset: LIVE,
    get_values: GET_VALUES,
    set_values: SET_VALUES,
    fmu_state: LIVE,
    set_fmu_state: LIVE,
    do_step: States::of(&[StepComplete]),
    // FMI 3.0 has no fmi3GetStatus: the step's outcome is in fmi3DoStep's
    // output arguments.
    get_status: States::of(&[]),
};

/// The standard's names of the states.
pub fn state_name(s: FmiState) -> &'static str {
    match s {
        StartAndEnd => "StartAndEnd",
        Instantiated => "Instantiated",
        InitializationMode => "InitializationMode",
        StepComplete | StepCanceled => "StepMode",
        StepFailed => "StepMode (after a discarded step, terminateSimulation = true)",
        Terminated => "Terminated",
        Error => "Error",
        Fatal => "Fatal",
    }
}
