//! Every FMI 2.0 common and Co-Simulation function, with the standard's
//! names and signatures (fmi2FunctionTypes.h). Each one
//! * refuses a NULL or foreign component with fmi2Error (nothing to log to),
//! * turns C pointers into slices only after checking them (nvr == 0 is
//!   fmi2OK before any pointer check),
//! * runs inside `catch_unwind`: a panic becomes fmi2Fatal (NULL from
//!   fmi2Instantiate) with a logged message, and the instance goes to Fatal,
//! * moves the instance to the Error state when it returns fmi2Error.
//!
//! Functions this FMU does not provide (directional derivatives, input and
//! output derivatives) are exported too, because importers such as fmpy
//! resolve every symbol at load time; they log why and return fmi2Error.
//! What both faces share (freeing, FMU states, the instantiation guard,
//! the functions not provided) is one body in `crate::exports`.
//!
//! # Safety
//! Every export has the contract FMI 2.0 gives it: pointers are NULL or
//! valid for the documented length, and a component is only used by one
//! thread at a time. NULL pointers are checked; dangling ones cannot be.
#![allow(non_snake_case, clippy::missing_safety_doc)]

use std::ffi::{CStr, CString};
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
use crate::model::ModelInfo;
use crate::resource::path_from_file_uri;

fn discard_note(t: f64) -> String {
    format!("fmi2Terminated = true, fmi2LastSuccessfulTime = {t:?}")
}

/// The FMI 2.0 face of the shared runtime.
pub static FACE: Face = Face {
    version: "2.0",
    magic: u64::from_le_bytes(*b"ehaFMU2i"),
    table: TABLE,
    state_name,
    type_name: crate::variables::type_name,
    time_vr: None,
    free_instance: "fmi2FreeInstance",
    setup_experiment: "fmi2SetupExperiment",
    array_args: ("vr", "value"),
    count_arg: "nvr",
    fmu_state_arg: "FMUstate",
    id_name: "GUID",
    discard_note,
};

#[inline]
unsafe fn with_instance(
    c: fmi2Component,
    func: &'static str,
    f: impl FnOnce(&mut Instance) -> fmi2Status,
) -> fmi2Status {
    with_face_instance(&FACE, c, func, f)
}

// ----- inquire, logging, life cycle -----------------------------------------

#[cfg_attr(feature = "fmi2", no_mangle)]
pub extern "C" fn fmi2GetTypesPlatform() -> *const fmi2Char {
    c"default".as_ptr()
}

#[cfg_attr(feature = "fmi2", no_mangle)]
pub extern "C" fn fmi2GetVersion() -> *const fmi2Char {
    c"2.0".as_ptr()
}

#[cfg_attr(feature = "fmi2", no_mangle)]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    nCategories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    const F: &str = "fmi2SetDebugLogging";
    with_instance(c, F, |inst| {
        let names = match category_names(inst, F, categories, nCategories) {
            Ok(v) => v,
            Err(s) => return s,
        };
        inst.set_debug_logging(F, loggingOn != fmi2False, &names)
    })
}

/// fmi2Instantiate for a given list of models, chosen by GUID. Returns NULL
/// (after logging why, when there is a logger) for NULL callbacks or logger,
/// a NULL or empty instance name, an fmuType other than fmi2CoSimulation, or
/// a NULL or unknown GUID.
///
/// # Safety
/// The pointer arguments must be NULL or valid as fmi2Instantiate requires.
#[allow(clippy::too_many_arguments)]
pub unsafe fn instantiate_from(
    models: &[&'static ModelInfo],
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    fmu_guid: fmi2String,
    resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    if functions.is_null() || !functions.is_aligned() {
        return ptr::null_mut();
    }
    let callbacks = ptr::read(functions);
    if callbacks.logger.is_none() {
        return ptr::null_mut();
    }
    let name = if instance_name.is_null() {
        CString::default()
    } else {
        CStr::from_ptr(instance_name).to_owned()
    };
    let log = Logger::new(Sink::Fmi2(callbacks), name.clone(), logging_on != fmi2False);
    exports::instantiate(
        "fmi2Instantiate",
        || instantiate_checked(models, log, fmu_type, fmu_guid, resource_location),
        || Logger::new(Sink::Fmi2(callbacks), name, false),
    )
}

unsafe fn instantiate_checked(
    models: &[&'static ModelInfo],
    log: Logger,
    fmu_type: fmi2Type,
    fmu_guid: fmi2String,
    resource_location: fmi2String,
) -> Option<Instance> {
    const F: &str = "fmi2Instantiate";
    let fail = |msg: String| {
        log.log(fmi2Error, &format!("{F}: {msg}"));
        None
    };
    if log.instance_name().is_empty() {
        return fail("instanceName must not be NULL or empty".into());
    }
    if fmu_type != fmi2CoSimulation {
        let kind = if fmu_type == fmi2ModelExchange {
            " (fmi2ModelExchange)"
        } else {
            ""
        };
        return fail(format!(
            "this FMU implements Co-Simulation only (fmuType = fmi2CoSimulation = 1), not fmuType = {}{kind}",
            fmu_type.0
        ));
    }
    if fmu_guid.is_null() {
        return fail("fmuGUID must not be NULL".into());
    }
    let wanted = CStr::from_ptr(fmu_guid).to_bytes();
    let info = match find_model(models, "fmuGUID", wanted) {
        Ok(info) => info,
        Err(msg) => return fail(msg),
    };
    let (uri, path) = if resource_location.is_null() {
        (None, None)
    } else {
        let uri = CStr::from_ptr(resource_location)
            .to_string_lossy()
            .into_owned();
        let path = path_from_file_uri(&uri);
        if path.is_none() && !uri.is_empty() {
            log.log(
                fmi2Warning,
                &format!("{F}: fmuResourceLocation \"{uri}\" is not a local file URI; it is kept, but no resource path is available"),
            );
        }
        (Some(uri), path)
    };
    match create_instance(&FACE, F, info, log, uri, path) {
        Ok(inst) => Some(inst),
        Err((log, msg)) => {
            log.log(fmi2Error, &format!("{F}: {msg}"));
            None
        }
    }
}

#[cfg_attr(feature = "fmi2", no_mangle)]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    exports::free_instance(&FACE, c)
}

#[cfg_attr(feature = "fmi2", no_mangle)]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    toleranceDefined: fmi2Boolean,
    tolerance: fmi2Real,
    startTime: fmi2Real,
    stopTimeDefined: fmi2Boolean,
    stopTime: fmi2Real,
) -> fmi2Status {
    with_instance(c, "fmi2SetupExperiment", |inst| {
        inst.setup_experiment(
            "fmi2SetupExperiment",
            (toleranceDefined != fmi2False).then_some(tolerance),
            startTime,
            (stopTimeDefined != fmi2False).then_some(stopTime),
        )
    })
}

#[cfg_attr(feature = "fmi2", no_mangle)]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    with_instance(c, "fmi2EnterInitializationMode", |inst| {
        inst.enter_initialization_mode("fmi2EnterInitializationMode")
    })
}

#[cfg_attr(feature = "fmi2", no_mangle)]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    with_instance(c, "fmi2ExitInitializationMode", |inst| {
        inst.exit_initialization_mode("fmi2ExitInitializationMode")
    })
}

#[cfg_attr(feature = "fmi2", no_mangle)]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    with_instance(c, "fmi2Terminate", |inst| inst.terminate("fmi2Terminate"))
}

#[cfg_attr(feature = "fmi2", no_mangle)]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    with_instance(c, "fmi2Reset", |inst| inst.reset("fmi2Reset"))
}

// ----- values ---------------------------------------------------------------

#[cfg_attr(feature = "fmi2", no_mangle)]
pub unsafe extern "C" fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    get_reals(&FACE, c, "fmi2GetReal", vr, nvr, value, nvr)
}

#[cfg_attr(feature = "fmi2", no_mangle)]
pub unsafe extern "C" fn fmi2GetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    get_values(
        &FACE,
        c,
        "fmi2GetInteger",
        vr,
        nvr,
        value,
        nvr,
        Instance::get_integer,
    )
}

#[cfg_attr(feature = "fmi2", no_mangle)]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    get_values(
        &FACE,
        c,
        "fmi2GetBoolean",
        vr,
        nvr,
        value,
        nvr,
        Instance::get_boolean::<fmi2Boolean>,
    )
}

#[cfg_attr(feature = "fmi2", no_mangle)]
pub unsafe extern "C" fn fmi2GetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    exports::absent_values(
        &FACE,
        c,
        "fmi2GetString",
        |t| t.get_values,
        vr,
        nvr,
        value.is_null().then_some("value"),
        "String",
    )
}

#[cfg_attr(feature = "fmi2", no_mangle)]
pub unsafe extern "C" fn fmi2SetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    set_reals(&FACE, c, "fmi2SetReal", vr, nvr, value, nvr)
}

#[cfg_attr(feature = "fmi2", no_mangle)]
pub unsafe extern "C" fn fmi2SetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    set_values(
        &FACE,
        c,
        "fmi2SetInteger",
        vr,
        nvr,
        value,
        nvr,
        Instance::set_integer,
    )
}

#[cfg_attr(feature = "fmi2", no_mangle)]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    set_values(
        &FACE,
        c,
        "fmi2SetBoolean",
        vr,
        nvr,
        value,
        nvr,
        Instance::set_boolean::<fmi2Boolean>,
    )
}

#[cfg_attr(feature = "fmi2", no_mangle)]
pub unsafe extern "C" fn fmi2SetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    exports::absent_values(
        &FACE,
        c,
        "fmi2SetString",
        |t| t.set_values,
        vr,
        nvr,
        value.is_null().then_some("value"),
        "String",
    )
}

// ----- FMU state --------------------------------------------------------------

#[cfg_attr(feature = "fmi2", no_mangle)]
pub unsafe extern "C" fn fmi2GetFMUstate(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    exports::get_fmu_state(&FACE, c, "fmi2GetFMUstate", FMUstate)
}

#[cfg_attr(feature = "fmi2", no_mangle)]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status {
    exports::set_fmu_state(&FACE, c, "fmi2SetFMUstate", FMUstate)
}

#[cfg_attr(feature = "fmi2", no_mangle)]
pub unsafe extern "C" fn fmi2FreeFMUstate(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    exports::free_fmu_state(&FACE, c, "fmi2FreeFMUstate", FMUstate)
}

#[cfg_attr(feature = "fmi2", no_mangle)]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    exports::serialized_fmu_state_size(&FACE, c, "fmi2SerializedFMUstateSize", FMUstate, size)
}

#[cfg_attr(feature = "fmi2", no_mangle)]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    serializedState: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    exports::serialize_fmu_state(
        &FACE,
        c,
        "fmi2SerializeFMUstate",
        FMUstate,
        serializedState as *mut u8,
        size,
    )
}

#[cfg_attr(feature = "fmi2", no_mangle)]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    serializedState: *const fmi2Byte,
    size: usize,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    exports::deserialize_fmu_state(
        &FACE,
        c,
        "fmi2DeSerializeFMUstate",
        serializedState as *const u8,
        size,
        FMUstate,
    )
}

// ----- not provided -------------------------------------------------------------

crate::not_provided! {
    #[cfg_attr(feature = "fmi2", no_mangle)] FACE;
    fmi2GetDirectionalDerivative(vUnknown_ref: *const fmi2ValueReference, nUnknown: usize, vKnown_ref: *const fmi2ValueReference, nKnown: usize, dvKnown: *const fmi2Real, dvUnknown: *mut fmi2Real) => sm::GET_DIRECTIONAL_DERIVATIVE, "directional derivatives are not provided (providesDirectionalDerivative=\"false\")";
    fmi2SetRealInputDerivatives(vr: *const fmi2ValueReference, nvr: usize, order: *const fmi2Integer, value: *const fmi2Real) => sm::SET_REAL_INPUT_DERIVATIVES, "inputs are held constant over a step and cannot be interpolated (canInterpolateInputs=\"false\")";
    fmi2GetRealOutputDerivatives(vr: *const fmi2ValueReference, nvr: usize, order: *const fmi2Integer, value: *mut fmi2Real) => sm::GET_REAL_OUTPUT_DERIVATIVES, "output derivatives are not provided (maxOutputDerivativeOrder=\"0\")";
}

// ----- stepping and status ------------------------------------------------------

#[cfg_attr(feature = "fmi2", no_mangle)]
pub unsafe extern "C" fn fmi2DoStep(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    _noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
) -> fmi2Status {
    with_instance(c, "fmi2DoStep", |inst| {
        inst.do_step(
            "fmi2DoStep",
            currentCommunicationPoint,
            communicationStepSize,
        )
    })
}

#[cfg_attr(feature = "fmi2", no_mangle)]
pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    with_instance(c, "fmi2CancelStep", |inst| {
        inst.cancel_step("fmi2CancelStep")
    })
}

#[cfg_attr(feature = "fmi2", no_mangle)]
pub unsafe extern "C" fn fmi2GetStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Status,
) -> fmi2Status {
    with_instance(c, "fmi2GetStatus", |inst| {
        inst.get_status("fmi2GetStatus", s, opt_mut(value))
    })
}

#[cfg_attr(feature = "fmi2", no_mangle)]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    with_instance(c, "fmi2GetRealStatus", |inst| {
        inst.get_real_status("fmi2GetRealStatus", s, opt_mut(value))
    })
}

#[cfg_attr(feature = "fmi2", no_mangle)]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Integer,
) -> fmi2Status {
    with_instance(c, "fmi2GetIntegerStatus", |inst| {
        inst.get_integer_status("fmi2GetIntegerStatus", s, opt_mut(value))
    })
}

#[cfg_attr(feature = "fmi2", no_mangle)]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    with_instance(c, "fmi2GetBooleanStatus", |inst| {
        inst.get_boolean_status("fmi2GetBooleanStatus", s, opt_mut(value))
    })
}

#[cfg_attr(feature = "fmi2", no_mangle)]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2String,
) -> fmi2Status {
    with_instance(c, "fmi2GetStringStatus", |inst| {
        inst.get_string_status("fmi2GetStringStatus", s, opt_mut(value))
    })
}

#[cfg(test)]
#[path = "exports_tests.rs"]
mod tests;
