//! Every function of FMI 3.0 (fmi3FunctionTypes.h) with the standard's
//! names and signatures, on the shared runtime. The Co-Simulation API is
//! implemented; the rest (Model Exchange, Scheduled Execution, clocks,
//! intervals and shifts, event and configuration modes, derivatives, the
//! types this FMU has no variables of) is exported because the standard
//! requires every function to exist, and returns fmi3Error with a message
//! saying why.
//!
//! What both faces share (freeing, FMU states, the instantiation guard,
//! absent types, the functions not provided) is one body in
//! `crate::exports`. The pointer, panic and error policy is the runtime's
//! (`crate::abi`): a NULL
//! or foreign instance gets fmi3Error, nValueReferences == 0 is fmi3OK
//! before any pointer check, a panic becomes fmi3Fatal, fmi3Error moves the
//! instance to the Error state.
//!
//! # Safety
//! Every export has the contract FMI 3.0 gives it: pointers are NULL or
//! valid for the documented length, and an instance is only used by one
//! thread at a time. NULL pointers are checked; dangling ones cannot be.
#![allow(non_snake_case, clippy::missing_safety_doc, clippy::too_many_arguments)]

use std::ffi::{CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::ptr;

use super::state_table::{self as sm, state_name, TABLE};
use super::types::*;
use crate::abi::{
    category_names, create_instance, find_model, get_reals, get_values, opt_mut, set_reals,
    set_values, with_instance as with_face_instance,
};
use crate::exports;
use crate::face::Face;
use crate::instance::Instance;
use crate::logging::{Logger, Sink};
use crate::model::{Causality, ModelInfo, VarType};
use crate::state_machine::LIVE;

fn discard_note(t: f64) -> String {
    format!("terminateSimulation = true, lastSuccessfulTime = {t:?}")
}

/// FMI 3.0's names of the variable types this layer has.
pub fn type_name(t: VarType) -> &'static str {
    match t {
        VarType::Real => "Float64",
        VarType::Integer => "Int32",
        VarType::Boolean => "Boolean",
    }
}

/// The value reference of the independent variable `time` that FMI 3.0
/// requires in every modelDescription (section 2.4.7.4); no model table may
/// use it (checked when the description is generated).
pub const TIME_VR: u32 = 0;

/// The FMI 3.0 face of the shared runtime.
pub static FACE: Face = Face {
    version: "3.0",
    magic: u64::from_le_bytes(*b"ehaFMU3i"),
    table: TABLE,
    state_name,
    type_name,
    time_vr: Some(TIME_VR),
    free_instance: "fmi3FreeInstance",
    setup_experiment: "fmi3EnterInitializationMode",
    array_args: ("valueReferences", "values"),
    count_arg: "nValueReferences",
    fmu_state_arg: "FMUState",
    id_name: "instantiationToken",
    discard_note,
};

#[inline]
unsafe fn with_instance(
    c: fmi3Instance,
    func: &'static str,
    f: impl FnOnce(&mut Instance) -> fmi3Status,
) -> fmi3Status {
    with_face_instance(&FACE, c, func, f)
}

fn c_bool(b: bool) -> fmi3Boolean {
    b as fmi3Boolean
}

// ----- inquire, logging, life cycle -----------------------------------------

#[cfg_attr(feature = "fmi3", no_mangle)]
pub extern "C" fn fmi3GetVersion() -> *const fmi3Char {
    c"3.0".as_ptr()
}

#[cfg_attr(feature = "fmi3", no_mangle)]
pub unsafe extern "C" fn fmi3SetDebugLogging(
    instance: fmi3Instance,
    loggingOn: fmi3Boolean,
    nCategories: usize,
    categories: *const fmi3String,
) -> fmi3Status {
    const F: &str = "fmi3SetDebugLogging";
    with_instance(instance, F, |inst| {
        let names = match category_names(inst, F, categories, nCategories) {
            Ok(v) => v,
            Err(s) => return s,
        };
        inst.set_debug_logging(F, loggingOn != fmi3False, &names)
    })
}

/// A logger for messages before an instance exists (may be silent).
unsafe fn early_logger(
    instance_name: fmi3String,
    environment: fmi3InstanceEnvironment,
    log_message: fmi3LogMessageCallback,
    logging_on: bool,
) -> Logger {
    let name = if instance_name.is_null() {
        CString::default()
    } else {
        CStr::from_ptr(instance_name).to_owned()
    };
    Logger::new(
        Sink::Fmi3 {
            environment,
            log_message,
        },
        name,
        logging_on,
    )
}

#[cfg_attr(feature = "fmi3", no_mangle)]
pub unsafe extern "C" fn fmi3InstantiateModelExchange(
    instanceName: fmi3String,
    _instantiationToken: fmi3String,
    _resourcePath: fmi3String,
    _visible: fmi3Boolean,
    _loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
) -> fmi3Instance {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        early_logger(instanceName, instanceEnvironment, logMessage, false).log(
            fmi3Error,
            "fmi3InstantiateModelExchange: this FMU implements Co-Simulation only (no <ModelExchange> element in modelDescription.xml)",
        )
    }));
    ptr::null_mut()
}

#[cfg_attr(feature = "fmi3", no_mangle)]
pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
    instanceName: fmi3String,
    _instantiationToken: fmi3String,
    _resourcePath: fmi3String,
    _visible: fmi3Boolean,
    _loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
    _clockUpdate: fmi3ClockUpdateCallback,
    _lockPreemption: fmi3LockPreemptionCallback,
    _unlockPreemption: fmi3UnlockPreemptionCallback,
) -> fmi3Instance {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        early_logger(instanceName, instanceEnvironment, logMessage, false).log(
            fmi3Error,
            "fmi3InstantiateScheduledExecution: this FMU implements Co-Simulation only (no <ScheduledExecution> element in modelDescription.xml)",
        )
    }));
    ptr::null_mut()
}

/// fmi3InstantiateCoSimulation for a given list of models, chosen by
/// instantiation token. Returns NULL (after logging why, when there is a
/// logMessage callback) for a NULL or empty instance name, a NULL or
/// unknown token, eventModeUsed (hasEventMode="false") or required
/// intermediate variables (providesIntermediateUpdate="false").
///
/// Choice: a NULL logMessage is accepted (FMI 3.0 makes the callback
/// optional); the instance then logs nothing.
///
/// # Safety
/// The pointer arguments must be NULL or valid as the standard requires.
pub unsafe fn instantiate_from(
    models: &[&'static ModelInfo],
    instance_name: fmi3String,
    token: fmi3String,
    resource_path: fmi3String,
    _visible: fmi3Boolean,
    logging_on: fmi3Boolean,
    event_mode_used: fmi3Boolean,
    _early_return_allowed: fmi3Boolean,
    _required: *const fmi3ValueReference,
    n_required: usize,
    environment: fmi3InstanceEnvironment,
    log_message: fmi3LogMessageCallback,
    _intermediate_update: fmi3IntermediateUpdateCallback,
) -> fmi3Instance {
    const F: &str = "fmi3InstantiateCoSimulation";
    let build = || {
        let log = early_logger(
            instance_name,
            environment,
            log_message,
            logging_on != fmi3False,
        );
        let fail = |log: &Logger, msg: String| {
            log.log(fmi3Error, &format!("{F}: {msg}"));
            None
        };
        if log.instance_name().is_empty() {
            return fail(&log, "instanceName must not be NULL or empty".into());
        }
        if event_mode_used != fmi3False {
            return fail(
                &log,
                "eventModeUsed = true, but this FMU has no Event Mode (hasEventMode=\"false\")"
                    .into(),
            );
        }
        if n_required != 0 {
            return fail(&log, format!("{n_required} requiredIntermediateVariables given, but this FMU provides no intermediate update (providesIntermediateUpdate=\"false\")"));
        }
        if token.is_null() {
            return fail(&log, "instantiationToken must not be NULL".into());
        }
        let info = match find_model(
            models,
            "instantiationToken",
            CStr::from_ptr(token).to_bytes(),
        ) {
            Ok(i) => i,
            Err(msg) => return fail(&log, msg),
        };
        // FMI 3.0 passes the resources folder as a native path, not a URI.
        let path = (!resource_path.is_null())
            .then(|| CStr::from_ptr(resource_path).to_string_lossy().into_owned());
        match create_instance(&FACE, F, info, log, path.clone(), path) {
            Ok(inst) => Some(inst),
            Err((log, msg)) => fail(&log, msg),
        }
    };
    exports::instantiate(F, build, || {
        early_logger(instance_name, environment, log_message, false)
    })
}

#[cfg_attr(feature = "fmi3", no_mangle)]
pub unsafe extern "C" fn fmi3FreeInstance(instance: fmi3Instance) {
    exports::free_instance(&FACE, instance)
}

#[cfg_attr(feature = "fmi3", no_mangle)]
pub unsafe extern "C" fn fmi3EnterInitializationMode(
    instance: fmi3Instance,
    toleranceDefined: fmi3Boolean,
    tolerance: fmi3Float64,
    startTime: fmi3Float64,
    stopTimeDefined: fmi3Boolean,
    stopTime: fmi3Float64,
) -> fmi3Status {
    const F: &str = "fmi3EnterInitializationMode";
    with_instance(instance, F, |inst| {
        // FMI 3.0 moved fmi2SetupExperiment's arguments here: the same
        // checks, then the same transition.
        let s = inst.setup_experiment(
            F,
            (toleranceDefined != fmi3False).then_some(tolerance),
            startTime,
            (stopTimeDefined != fmi3False).then_some(stopTime),
        );
        if s != fmi3OK {
            return s;
        }
        inst.enter_initialization_mode(F)
    })
}

#[cfg_attr(feature = "fmi3", no_mangle)]
pub unsafe extern "C" fn fmi3ExitInitializationMode(instance: fmi3Instance) -> fmi3Status {
    const F: &str = "fmi3ExitInitializationMode";
    with_instance(instance, F, |inst| inst.exit_initialization_mode(F))
}

#[cfg_attr(feature = "fmi3", no_mangle)]
pub unsafe extern "C" fn fmi3Terminate(instance: fmi3Instance) -> fmi3Status {
    const F: &str = "fmi3Terminate";
    with_instance(instance, F, |inst| inst.terminate(F))
}

#[cfg_attr(feature = "fmi3", no_mangle)]
pub unsafe extern "C" fn fmi3Reset(instance: fmi3Instance) -> fmi3Status {
    const F: &str = "fmi3Reset";
    with_instance(instance, F, |inst| inst.reset(F))
}

// ----- values ---------------------------------------------------------------

#[cfg_attr(feature = "fmi3", no_mangle)]
pub unsafe extern "C" fn fmi3GetFloat64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Float64,
    nValues: usize,
) -> fmi3Status {
    get_reals(
        &FACE,
        instance,
        "fmi3GetFloat64",
        valueReferences,
        nValueReferences,
        values,
        nValues,
    )
}

#[cfg_attr(feature = "fmi3", no_mangle)]
pub unsafe extern "C" fn fmi3GetInt32(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Int32,
    nValues: usize,
) -> fmi3Status {
    get_values(
        &FACE,
        instance,
        "fmi3GetInt32",
        valueReferences,
        nValueReferences,
        values,
        nValues,
        Instance::get_integer,
    )
}

#[cfg_attr(feature = "fmi3", no_mangle)]
pub unsafe extern "C" fn fmi3GetBoolean(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Boolean,
    nValues: usize,
) -> fmi3Status {
    get_values(
        &FACE,
        instance,
        "fmi3GetBoolean",
        valueReferences,
        nValueReferences,
        values,
        nValues,
        Instance::get_boolean::<fmi3Boolean>,
    )
}

#[cfg_attr(feature = "fmi3", no_mangle)]
pub unsafe extern "C" fn fmi3SetFloat64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Float64,
    nValues: usize,
) -> fmi3Status {
    set_reals(
        &FACE,
        instance,
        "fmi3SetFloat64",
        valueReferences,
        nValueReferences,
        values,
        nValues,
    )
}

#[cfg_attr(feature = "fmi3", no_mangle)]
pub unsafe extern "C" fn fmi3SetInt32(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Int32,
    nValues: usize,
) -> fmi3Status {
    set_values(
        &FACE,
        instance,
        "fmi3SetInt32",
        valueReferences,
        nValueReferences,
        values,
        nValues,
        Instance::set_integer,
    )
}

#[cfg_attr(feature = "fmi3", no_mangle)]
pub unsafe extern "C" fn fmi3SetBoolean(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Boolean,
    nValues: usize,
) -> fmi3Status {
    set_values(
        &FACE,
        instance,
        "fmi3SetBoolean",
        valueReferences,
        nValueReferences,
        values,
        nValues,
        Instance::set_boolean::<fmi3Boolean>,
    )
}

macro_rules! absent_getters {
    ($($name:ident: $t:ty = $ty:literal;)*) => {$(
        #[cfg_attr(feature = "fmi3", no_mangle)]
        pub unsafe extern "C" fn $name(
            instance: fmi3Instance,
            valueReferences: *const fmi3ValueReference,
            nValueReferences: usize,
            values: *mut $t,
            _nValues: usize,
        ) -> fmi3Status {
            exports::absent_values(&FACE, instance, stringify!($name), |t| t.get_values, valueReferences, nValueReferences, values.is_null().then_some("values"), $ty)
        }
    )*};
}

macro_rules! absent_setters {
    ($($name:ident: $t:ty = $ty:literal;)*) => {$(
        #[cfg_attr(feature = "fmi3", no_mangle)]
        pub unsafe extern "C" fn $name(
            instance: fmi3Instance,
            valueReferences: *const fmi3ValueReference,
            nValueReferences: usize,
            values: *const $t,
            _nValues: usize,
        ) -> fmi3Status {
            exports::absent_values(&FACE, instance, stringify!($name), |t| t.set_values, valueReferences, nValueReferences, values.is_null().then_some("values"), $ty)
        }
    )*};
}

absent_getters! {
    fmi3GetFloat32: fmi3Float32 = "Float32";
    fmi3GetInt8: fmi3Int8 = "Int8";
    fmi3GetUInt8: fmi3UInt8 = "UInt8";
    fmi3GetInt16: fmi3Int16 = "Int16";
    fmi3GetUInt16: fmi3UInt16 = "UInt16";
    fmi3GetUInt32: fmi3UInt32 = "UInt32";
    fmi3GetInt64: fmi3Int64 = "Int64";
    fmi3GetUInt64: fmi3UInt64 = "UInt64";
    fmi3GetString: fmi3String = "String";
}

absent_setters! {
    fmi3SetFloat32: fmi3Float32 = "Float32";
    fmi3SetInt8: fmi3Int8 = "Int8";
    fmi3SetUInt8: fmi3UInt8 = "UInt8";
    fmi3SetInt16: fmi3Int16 = "Int16";
    fmi3SetUInt16: fmi3UInt16 = "UInt16";
    fmi3SetUInt32: fmi3UInt32 = "UInt32";
    fmi3SetInt64: fmi3Int64 = "Int64";
    fmi3SetUInt64: fmi3UInt64 = "UInt64";
    fmi3SetString: fmi3String = "String";
}

/// The NULL array of fmi3GetBinary / fmi3SetBinary, by name.
fn binary_null(sizes: bool, values: bool) -> Option<&'static str> {
    if sizes {
        Some("valueSizes")
    } else {
        values.then_some("values")
    }
}

#[cfg_attr(feature = "fmi3", no_mangle)]
pub unsafe extern "C" fn fmi3GetBinary(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    valueSizes: *mut usize,
    values: *mut fmi3Binary,
    _nValues: usize,
) -> fmi3Status {
    exports::absent_values(
        &FACE,
        instance,
        "fmi3GetBinary",
        |t| t.get_values,
        valueReferences,
        nValueReferences,
        binary_null(valueSizes.is_null(), values.is_null()),
        "Binary",
    )
}

#[cfg_attr(feature = "fmi3", no_mangle)]
pub unsafe extern "C" fn fmi3SetBinary(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    valueSizes: *const usize,
    values: *const fmi3Binary,
    _nValues: usize,
) -> fmi3Status {
    exports::absent_values(
        &FACE,
        instance,
        "fmi3SetBinary",
        |t| t.set_values,
        valueReferences,
        nValueReferences,
        binary_null(valueSizes.is_null(), values.is_null()),
        "Binary",
    )
}

#[cfg_attr(feature = "fmi3", no_mangle)]
pub unsafe extern "C" fn fmi3GetClock(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Clock,
) -> fmi3Status {
    exports::absent_values(
        &FACE,
        instance,
        "fmi3GetClock",
        |t| t.get_values,
        valueReferences,
        nValueReferences,
        values.is_null().then_some("values"),
        "Clock",
    )
}

#[cfg_attr(feature = "fmi3", no_mangle)]
pub unsafe extern "C" fn fmi3SetClock(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Clock,
) -> fmi3Status {
    exports::absent_values(
        &FACE,
        instance,
        "fmi3SetClock",
        |t| t.set_values,
        valueReferences,
        nValueReferences,
        values.is_null().then_some("values"),
        "Clock",
    )
}

// ----- variable dependencies -----------------------------------------------

/// The dependencies of `vr` on inputs (FMI 3.0 section 2.4.8): outputs
/// change only in fmi3DoStep, so they have none (the modelDescription says
/// dependencies=""). Only outputs are unknowns of this model structure.
fn dependency_count(inst: &Instance, func: &str, vr: u32) -> Result<usize, fmi3Status> {
    match inst.index.get(vr) {
        Some(v) if v.causality == Causality::Output => Ok(0),
        Some(v) => Err(inst.error(
            func,
            &format!(
                "variable \"{}\" (vr={vr}) is not an unknown of the model structure (only outputs are)",
                v.name
            ),
        )),
        None => Err(inst.error(func, &format!("unknown value reference {vr}"))),
    }
}

#[cfg_attr(feature = "fmi3", no_mangle)]
pub unsafe extern "C" fn fmi3GetNumberOfVariableDependencies(
    instance: fmi3Instance,
    valueReference: fmi3ValueReference,
    nDependencies: *mut usize,
) -> fmi3Status {
    const F: &str = "fmi3GetNumberOfVariableDependencies";
    with_instance(instance, F, |inst| {
        if let Err(s) = inst.check(F, sm::GET_DEPENDENCIES) {
            return s;
        }
        let Some(out) = opt_mut(nDependencies) else {
            return inst.error(F, "nDependencies must not be NULL");
        };
        match dependency_count(inst, F, valueReference) {
            Ok(n) => {
                *out = n;
                fmi3OK
            }
            Err(s) => s,
        }
    })
}

#[cfg_attr(feature = "fmi3", no_mangle)]
pub unsafe extern "C" fn fmi3GetVariableDependencies(
    instance: fmi3Instance,
    dependent: fmi3ValueReference,
    _elementIndicesOfDependent: *mut usize,
    _independents: *mut fmi3ValueReference,
    _elementIndicesOfIndependents: *mut usize,
    _dependencyKinds: *mut fmi3DependencyKind,
    nDependencies: usize,
) -> fmi3Status {
    const F: &str = "fmi3GetVariableDependencies";
    with_instance(instance, F, |inst| {
        if let Err(s) = inst.check(F, sm::GET_DEPENDENCIES) {
            return s;
        }
        match dependency_count(inst, F, dependent) {
            Ok(n) if n == nDependencies => fmi3OK,
            Ok(n) => inst.error(
                F,
                &format!("nDependencies = {nDependencies}, but vr={dependent} has {n} (see fmi3GetNumberOfVariableDependencies)"),
            ),
            Err(s) => s,
        }
    })
}

// ----- FMU state --------------------------------------------------------------

#[cfg_attr(feature = "fmi3", no_mangle)]
pub unsafe extern "C" fn fmi3GetFMUState(
    instance: fmi3Instance,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    exports::get_fmu_state(&FACE, instance, "fmi3GetFMUState", FMUState)
}

#[cfg_attr(feature = "fmi3", no_mangle)]
pub unsafe extern "C" fn fmi3SetFMUState(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
) -> fmi3Status {
    exports::set_fmu_state(&FACE, instance, "fmi3SetFMUState", FMUState)
}

#[cfg_attr(feature = "fmi3", no_mangle)]
pub unsafe extern "C" fn fmi3FreeFMUState(
    instance: fmi3Instance,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    exports::free_fmu_state(&FACE, instance, "fmi3FreeFMUState", FMUState)
}

#[cfg_attr(feature = "fmi3", no_mangle)]
pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
    size: *mut usize,
) -> fmi3Status {
    exports::serialized_fmu_state_size(
        &FACE,
        instance,
        "fmi3SerializedFMUStateSize",
        FMUState,
        size,
    )
}

#[cfg_attr(feature = "fmi3", no_mangle)]
pub unsafe extern "C" fn fmi3SerializeFMUState(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
    serializedState: *mut fmi3Byte,
    size: usize,
) -> fmi3Status {
    exports::serialize_fmu_state(
        &FACE,
        instance,
        "fmi3SerializeFMUState",
        FMUState,
        serializedState,
        size,
    )
}

#[cfg_attr(feature = "fmi3", no_mangle)]
pub unsafe extern "C" fn fmi3DeserializeFMUState(
    instance: fmi3Instance,
    serializedState: *const fmi3Byte,
    size: usize,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    exports::deserialize_fmu_state(
        &FACE,
        instance,
        "fmi3DeserializeFMUState",
        serializedState,
        size,
        FMUState,
    )
}

// ----- stepping -----------------------------------------------------------------

/// fmi3DoStep refused for its output arguments, naming the NULL ones.
#[cold]
fn null_flags(inst: &Instance, null: [bool; 4]) -> fmi3Status {
    const ARGS: [&str; 4] = [
        "eventHandlingNeeded",
        "terminateSimulation",
        "earlyReturn",
        "lastSuccessfulTime",
    ];
    let named: Vec<&str> = (0..4).filter(|&i| null[i]).map(|i| ARGS[i]).collect();
    let msg = if named.is_empty() {
        format!("{} must be aligned pointers", ARGS.join(", "))
    } else {
        format!("{} must not be NULL", named.join(", "))
    };
    inst.error("fmi3DoStep", &msg)
}

/// fmi3DoStep: the runtime's step, then the output flags. The flag pointers
/// are checked before the step, so a refused call changes nothing.
/// eventHandlingNeeded and earlyReturn are always false (no Event Mode, no
/// early return); terminateSimulation is true after a discarded step;
/// lastSuccessfulTime is the end of the step, or its start if discarded.
#[cfg_attr(feature = "fmi3", no_mangle)]
pub unsafe extern "C" fn fmi3DoStep(
    instance: fmi3Instance,
    currentCommunicationPoint: fmi3Float64,
    communicationStepSize: fmi3Float64,
    _noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
    eventHandlingNeeded: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
    earlyReturn: *mut fmi3Boolean,
    lastSuccessfulTime: *mut fmi3Float64,
) -> fmi3Status {
    const F: &str = "fmi3DoStep";
    with_instance(instance, F, |inst| {
        if let Err(s) = inst.check(F, inst.face.table.do_step) {
            return s;
        }
        let (Some(event), Some(terminate), Some(early), Some(last)) = (
            opt_mut(eventHandlingNeeded),
            opt_mut(terminateSimulation),
            opt_mut(earlyReturn),
            opt_mut(lastSuccessfulTime),
        ) else {
            return null_flags(
                inst,
                [
                    eventHandlingNeeded.is_null(),
                    terminateSimulation.is_null(),
                    earlyReturn.is_null(),
                    lastSuccessfulTime.is_null(),
                ],
            );
        };
        let s = inst.do_step(F, currentCommunicationPoint, communicationStepSize);
        *event = fmi3False;
        *early = fmi3False;
        *terminate = c_bool(inst.fields.terminated);
        *last = inst.fields.last_successful_time;
        s
    })
}

// ----- not provided ---------------------------------------------------------------

const CS_ONLY: &str =
    "this FMU implements Co-Simulation only; Model Exchange functions are not available";
const NO_CLOCKS: &str =
    "this FMU has no clocks (the controller's sample period is its DefaultExperiment stepSize)";
const NO_EVENT_MODE: &str = "this FMU has no Event Mode (hasEventMode=\"false\")";

crate::not_provided! {
    #[cfg_attr(feature = "fmi3", no_mangle)] FACE;
    fmi3EnterEventMode() => LIVE, NO_EVENT_MODE;
    fmi3EnterStepMode() => LIVE, "Step Mode is entered by fmi3ExitInitializationMode: this FMU has no Event Mode to leave (hasEventMode=\"false\")";
    fmi3EvaluateDiscreteStates() => LIVE, NO_EVENT_MODE;
    fmi3UpdateDiscreteStates(a: *mut fmi3Boolean, b: *mut fmi3Boolean, c: *mut fmi3Boolean, d: *mut fmi3Boolean, e: *mut fmi3Boolean, f: *mut fmi3Float64) => LIVE, NO_EVENT_MODE;
    fmi3EnterConfigurationMode() => LIVE, "this FMU has no structural parameters";
    fmi3ExitConfigurationMode() => LIVE, "this FMU has no structural parameters";
    fmi3GetIntervalDecimal(vr: *const fmi3ValueReference, n: usize, i: *mut fmi3Float64, q: *mut fmi3IntervalQualifier) => LIVE, NO_CLOCKS;
    fmi3GetIntervalFraction(vr: *const fmi3ValueReference, n: usize, c: *mut fmi3UInt64, r: *mut fmi3UInt64, q: *mut fmi3IntervalQualifier) => LIVE, NO_CLOCKS;
    fmi3GetShiftDecimal(vr: *const fmi3ValueReference, n: usize, s: *mut fmi3Float64) => LIVE, NO_CLOCKS;
    fmi3GetShiftFraction(vr: *const fmi3ValueReference, n: usize, c: *mut fmi3UInt64, r: *mut fmi3UInt64) => LIVE, NO_CLOCKS;
    fmi3SetIntervalDecimal(vr: *const fmi3ValueReference, n: usize, i: *const fmi3Float64) => LIVE, NO_CLOCKS;
    fmi3SetIntervalFraction(vr: *const fmi3ValueReference, n: usize, c: *const fmi3UInt64, r: *const fmi3UInt64) => LIVE, NO_CLOCKS;
    fmi3SetShiftDecimal(vr: *const fmi3ValueReference, n: usize, s: *const fmi3Float64) => LIVE, NO_CLOCKS;
    fmi3SetShiftFraction(vr: *const fmi3ValueReference, n: usize, c: *const fmi3UInt64, r: *const fmi3UInt64) => LIVE, NO_CLOCKS;
    fmi3ActivateModelPartition(clock: fmi3ValueReference, t: fmi3Float64) => LIVE, "this FMU implements Co-Simulation only; Scheduled Execution is not available";
    fmi3GetDirectionalDerivative(u: *const fmi3ValueReference, nu: usize, k: *const fmi3ValueReference, nk: usize, s: *const fmi3Float64, ns: usize, d: *mut fmi3Float64, nd: usize) => sm::GET_DERIVATIVES, "directional derivatives are not provided (providesDirectionalDerivatives=\"false\")";
    fmi3GetAdjointDerivative(u: *const fmi3ValueReference, nu: usize, k: *const fmi3ValueReference, nk: usize, s: *const fmi3Float64, ns: usize, d: *mut fmi3Float64, nd: usize) => sm::GET_DERIVATIVES, "adjoint derivatives are not provided (providesAdjointDerivatives=\"false\")";
    fmi3GetOutputDerivatives(vr: *const fmi3ValueReference, n: usize, o: *const fmi3Int32, v: *mut fmi3Float64, nv: usize) => sm::GET_OUTPUT_DERIVATIVES, "output derivatives are not provided (maxOutputDerivativeOrder=\"0\")";
    fmi3EnterContinuousTimeMode() => LIVE, CS_ONLY;
    fmi3CompletedIntegratorStep(n: fmi3Boolean, e: *mut fmi3Boolean, t: *mut fmi3Boolean) => LIVE, CS_ONLY;
    fmi3SetTime(t: fmi3Float64) => LIVE, CS_ONLY;
    fmi3SetContinuousStates(x: *const fmi3Float64, n: usize) => LIVE, CS_ONLY;
    fmi3GetContinuousStateDerivatives(x: *mut fmi3Float64, n: usize) => LIVE, CS_ONLY;
    fmi3GetEventIndicators(x: *mut fmi3Float64, n: usize) => LIVE, CS_ONLY;
    fmi3GetContinuousStates(x: *mut fmi3Float64, n: usize) => LIVE, CS_ONLY;
    fmi3GetNominalsOfContinuousStates(x: *mut fmi3Float64, n: usize) => LIVE, CS_ONLY;
    fmi3GetNumberOfEventIndicators(n: *mut usize) => LIVE, CS_ONLY;
    fmi3GetNumberOfContinuousStates(n: *mut usize) => LIVE, CS_ONLY;
}
