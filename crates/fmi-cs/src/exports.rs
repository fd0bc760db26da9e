//! The export bodies both faces share. FMI 2.0 and 3.0 differ in names,
//! C types and a few arguments, not in what freeing an instance, saving and
//! restoring an FMU state, instantiating under the panic guard or refusing
//! a function the FMU does not provide mean: each face's export is one call
//! of these with its own `Face` and the function's name (`abi` holds the
//! pointer and panic policy they apply).
#![allow(clippy::missing_safety_doc)]

use std::os::raw::c_void;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::ptr;

use crate::abi::{opt_mut, panic_message, slice_in, slice_out, with_instance};
use crate::face::Face;
use crate::instance::{FmuStatePtr, Instance};
use crate::logging::Logger;
use crate::state_machine::{States, Table};
use crate::status::Status;

// ----- life cycle ---------------------------------------------------------------

/// An instantiation under the panic guard: `build` checks the arguments and
/// creates the instance (None after logging why); a panic is logged as
/// Fatal through the logger `fatal_log` makes, and gives NULL.
pub unsafe fn instantiate(
    func: &str,
    build: impl FnOnce() -> Option<Instance>,
    fatal_log: impl FnOnce() -> Logger,
) -> *mut c_void {
    match catch_unwind(AssertUnwindSafe(build)) {
        Ok(Some(inst)) => Box::into_raw(Box::new(inst)) as *mut c_void,
        Ok(None) => ptr::null_mut(),
        Err(payload) => {
            let msg = panic_message(payload.as_ref());
            let _ = catch_unwind(AssertUnwindSafe(|| {
                fatal_log().log(
                    Status::Fatal,
                    &format!("{func}: internal error (Rust panic: {msg})"),
                );
                drop(payload);
            }));
            ptr::null_mut()
        }
    }
}

/// fmi2FreeInstance, fmi3FreeInstance: NULL or a foreign pointer is ignored.
pub unsafe fn free_instance(face: &Face, c: *mut c_void) {
    let Some(p) = crate::abi::instance_ptr(face, c) else {
        return;
    };
    let _ = catch_unwind(AssertUnwindSafe(|| {
        (*p).log
            .event(|| format!("{}: instance freed", face.free_instance));
        (*p).invalidate();
        drop(Box::from_raw(p));
    }));
}

// ----- FMU state ------------------------------------------------------------------

/// fmi2GetFMUstate, fmi3GetFMUState.
pub unsafe fn get_fmu_state(
    face: &Face,
    c: *mut c_void,
    func: &'static str,
    state: *mut FmuStatePtr,
) -> Status {
    with_instance(face, c, func, |inst| {
        inst.get_fmu_state(func, opt_mut(state))
    })
}

/// fmi2SetFMUstate, fmi3SetFMUState.
pub unsafe fn set_fmu_state(
    face: &Face,
    c: *mut c_void,
    func: &'static str,
    state: FmuStatePtr,
) -> Status {
    with_instance(face, c, func, |inst| inst.set_fmu_state(func, state))
}

/// fmi2FreeFMUstate, fmi3FreeFMUState.
pub unsafe fn free_fmu_state(
    face: &Face,
    c: *mut c_void,
    func: &'static str,
    state: *mut FmuStatePtr,
) -> Status {
    with_instance(face, c, func, |inst| {
        inst.free_fmu_state(func, opt_mut(state))
    })
}

/// fmi2SerializedFMUstateSize, fmi3SerializedFMUStateSize.
pub unsafe fn serialized_fmu_state_size(
    face: &Face,
    c: *mut c_void,
    func: &'static str,
    state: FmuStatePtr,
    size: *mut usize,
) -> Status {
    with_instance(face, c, func, |inst| {
        inst.serialized_fmu_state_size(func, state, opt_mut(size))
    })
}

/// fmi2SerializeFMUstate, fmi3SerializeFMUState.
pub unsafe fn serialize_fmu_state(
    face: &Face,
    c: *mut c_void,
    func: &'static str,
    state: FmuStatePtr,
    serialized: *mut u8,
    size: usize,
) -> Status {
    with_instance(face, c, func, |inst| {
        let buf = if serialized.is_null() {
            None
        } else {
            match slice_out(inst, func, "serializedState", serialized, size) {
                Ok(b) => Some(b),
                Err(s) => return s,
            }
        };
        inst.serialize_fmu_state(func, state, buf)
    })
}

/// fmi2DeSerializeFMUstate, fmi3DeserializeFMUState.
pub unsafe fn deserialize_fmu_state(
    face: &Face,
    c: *mut c_void,
    func: &'static str,
    serialized: *const u8,
    size: usize,
    state: *mut FmuStatePtr,
) -> Status {
    with_instance(face, c, func, |inst| {
        let bytes = if serialized.is_null() {
            None
        } else {
            match slice_in(inst, func, "serializedState", serialized, size) {
                Ok(b) => Some(b),
                Err(s) => return s,
            }
        };
        inst.deserialize_fmu_state(func, bytes, opt_mut(state))
    })
}

// ----- values of a type the FMU has none of ---------------------------------------

/// Get or Set of a type this FMU has no variables of (String; in FMI 3.0
/// also Float32, the other integer types, Binary, Clock): the state and the
/// reference array are checked like the others, then every reference is
/// unknown or of another type (Error naming it). `null_arg` names the value
/// array when the importer passed NULL for it.
#[allow(clippy::too_many_arguments)]
pub unsafe fn absent_values(
    face: &Face,
    c: *mut c_void,
    func: &'static str,
    allowed: fn(&Table) -> States,
    vr: *const u32,
    nvr: usize,
    null_arg: Option<&'static str>,
    ty: &'static str,
) -> Status {
    with_instance(face, c, func, |inst| {
        let states = allowed(&inst.face.table);
        if let Err(s) = inst.check(func, states) {
            return s;
        }
        if nvr == 0 {
            return Status::OK;
        }
        let vrs = match slice_in(inst, func, inst.face.array_args.0, vr, nvr) {
            Ok(v) => v,
            Err(s) => return s,
        };
        if let Some(arg) = null_arg {
            return inst.error(
                func,
                &format!("{arg} must not be NULL ({} = {nvr})", inst.face.count_arg),
            );
        }
        inst.no_variables_of(func, states, vrs, ty)
    })
}

// ----- functions the FMU exports but does not provide ------------------------------

/// Exports that log why the FMU does not provide them and return Error:
/// importers such as fmpy resolve every symbol at load time, and FMI 3.0
/// requires every function to exist. Each line: the name and the arguments
/// after the instance, the states in which the call is legal (outside them
/// it is refused as an illegal call first), and the reason.
#[macro_export]
#[doc(hidden)]
macro_rules! not_provided {
    (#[$export:meta] $face:expr; $($name:ident ( $($arg:ident : $t:ty),* ) => $allowed:expr, $why:expr;)*) => {$(
        #[$export]
        pub unsafe extern "C" fn $name(instance: *mut ::std::os::raw::c_void, $($arg: $t),*) -> $crate::status::Status {
            $(let _ = $arg;)*
            $crate::abi::with_instance(&$face, instance, stringify!($name), |inst| {
                inst.unsupported(stringify!($name), $allowed, $why)
            })
        }
    )*};
}
