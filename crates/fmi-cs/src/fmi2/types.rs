//! The C ABI of FMI 2.0 (fmi2TypesPlatform.h, fmi2FunctionTypes.h), spelled
//! the way the standard spells it so the exports read like the headers.
//!
//! Types that the importer *passes in* (fmi2Type, fmi2StatusKind) are
//! transparent `c_int` wrappers rather than Rust enums: an out-of-range value
//! from C must be a checkable number, not undefined behaviour.
#![allow(non_camel_case_types, non_upper_case_globals, non_snake_case)]

use std::os::raw::{c_char, c_int, c_uint, c_void};

/// Opaque instance handle returned by fmi2Instantiate.
pub type fmi2Component = *mut c_void;
/// The importer's pointer, passed back to its callbacks unchanged.
pub type fmi2ComponentEnvironment = *mut c_void;
/// Opaque FMU state handle (fmi2GetFMUstate and friends).
pub type fmi2FMUstate = *mut c_void;
pub type fmi2ValueReference = c_uint;
pub type fmi2Real = f64;
pub type fmi2Integer = c_int;
/// A C int: 0 is false, anything else true (never a Rust `bool` in the ABI).
pub type fmi2Boolean = c_int;
pub type fmi2Char = c_char;
pub type fmi2String = *const fmi2Char;
pub type fmi2Byte = c_char;

pub const fmi2True: fmi2Boolean = 1;
pub const fmi2False: fmi2Boolean = 0;

/// fmi2Status (FMI 2.0 section 2.1.3): the runtime's `Status`, whose values
/// are the standard's.
pub use crate::status::Status as fmi2Status;

pub use crate::status::Status::Discard as fmi2Discard;
pub use crate::status::Status::Error as fmi2Error;
pub use crate::status::Status::Fatal as fmi2Fatal;
pub use crate::status::Status::Pending as fmi2Pending;
pub use crate::status::Status::Warning as fmi2Warning;
pub use crate::status::Status::OK as fmi2OK;

/// fmi2Type as received from the importer.
#[repr(transparent)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct fmi2Type(pub c_int);

pub const fmi2ModelExchange: fmi2Type = fmi2Type(0);
pub const fmi2CoSimulation: fmi2Type = fmi2Type(1);

/// fmi2StatusKind as received from the importer (FMI 2.0 section 4.2.3).
#[repr(transparent)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct fmi2StatusKind(pub c_int);

pub const fmi2DoStepStatus: fmi2StatusKind = fmi2StatusKind(0);
pub const fmi2PendingStatus: fmi2StatusKind = fmi2StatusKind(1);
pub const fmi2LastSuccessfulTime: fmi2StatusKind = fmi2StatusKind(2);
pub const fmi2Terminated: fmi2StatusKind = fmi2StatusKind(3);

impl fmi2StatusKind {
    pub fn name(self) -> &'static str {
        match self.0 {
            0 => "fmi2DoStepStatus",
            1 => "fmi2PendingStatus",
            2 => "fmi2LastSuccessfulTime",
            3 => "fmi2Terminated",
            _ => "an unknown fmi2StatusKind",
        }
    }
}

/// The logger is variadic in C: the message is a printf format. This layer
/// always passes a fully formatted message with '%' and '#' escaped and no
/// extra arguments (see `logging`).
pub type fmi2CallbackLogger = Option<
    unsafe extern "C" fn(
        componentEnvironment: fmi2ComponentEnvironment,
        instanceName: fmi2String,
        status: fmi2Status,
        category: fmi2String,
        message: fmi2String,
        ...
    ),
>;
pub type fmi2CallbackAllocateMemory =
    Option<unsafe extern "C" fn(nobj: usize, size: usize) -> *mut c_void>;
pub type fmi2CallbackFreeMemory = Option<unsafe extern "C" fn(obj: *mut c_void)>;
pub type fmi2StepFinished = Option<
    unsafe extern "C" fn(componentEnvironment: fmi2ComponentEnvironment, status: fmi2Status),
>;

/// fmi2CallbackFunctions. `Option<fn>` has the layout of a nullable C
/// function pointer, so a NULL member is `None`, not undefined behaviour.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct fmi2CallbackFunctions {
    pub logger: fmi2CallbackLogger,
    pub allocateMemory: fmi2CallbackAllocateMemory,
    pub freeMemory: fmi2CallbackFreeMemory,
    pub stepFinished: fmi2StepFinished,
    pub componentEnvironment: fmi2ComponentEnvironment,
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::mem::size_of;

    #[test]
    fn abi_sizes_match_the_c_headers() {
        assert_eq!(size_of::<fmi2Status>(), size_of::<c_int>());
        assert_eq!(size_of::<fmi2Type>(), size_of::<c_int>());
        assert_eq!(size_of::<fmi2StatusKind>(), size_of::<c_int>());
        assert_eq!(size_of::<fmi2Boolean>(), size_of::<c_int>());
        assert_eq!(size_of::<fmi2ValueReference>(), size_of::<c_uint>());
        assert_eq!(size_of::<fmi2CallbackLogger>(), size_of::<*const c_void>());
        assert_eq!(
            size_of::<fmi2CallbackFunctions>(),
            5 * size_of::<*const c_void>()
        );
    }
}
