//! The C ABI of FMI 3.0 (fmi3PlatformTypes.h, fmi3FunctionTypes.h), spelled
//! the way the standard spells it so the exports read like the headers.
//!
//! `fmi3Boolean` is C's `bool` (one byte). It is received as a `u8`, not a
//! Rust `bool`: any byte other than 0 or 1 from an importer would be
//! undefined behaviour in a Rust `bool`, here it is just "true". Likewise
//! the enums the importer passes in are `c_int` wrappers.
#![allow(non_camel_case_types, non_upper_case_globals, non_snake_case)]

use std::os::raw::{c_char, c_int, c_void};

pub use crate::status::Status as fmi3Status;

pub type fmi3Instance = *mut c_void;
pub type fmi3InstanceEnvironment = *mut c_void;
pub type fmi3FMUState = *mut c_void;
pub type fmi3ValueReference = u32;
pub type fmi3Float32 = f32;
pub type fmi3Float64 = f64;
pub type fmi3Int8 = i8;
pub type fmi3UInt8 = u8;
pub type fmi3Int16 = i16;
pub type fmi3UInt16 = u16;
pub type fmi3Int32 = i32;
pub type fmi3UInt32 = u32;
pub type fmi3Int64 = i64;
pub type fmi3UInt64 = u64;
/// C99 `bool`, read as a byte: 0 is false, anything else true.
pub type fmi3Boolean = u8;
pub type fmi3Char = c_char;
pub type fmi3String = *const fmi3Char;
pub type fmi3Byte = u8;
pub type fmi3Binary = *const fmi3Byte;
/// C99 `bool` like fmi3Boolean.
pub type fmi3Clock = u8;

pub const fmi3True: fmi3Boolean = 1;
pub const fmi3False: fmi3Boolean = 0;

pub use crate::status::Status::Discard as fmi3Discard;
pub use crate::status::Status::Error as fmi3Error;
pub use crate::status::Status::Fatal as fmi3Fatal;
pub use crate::status::Status::Warning as fmi3Warning;
pub use crate::status::Status::OK as fmi3OK;

/// fmi3DependencyKind (written by fmi3GetVariableDependencies).
pub type fmi3DependencyKind = c_int;
pub const fmi3Independent: fmi3DependencyKind = 0;
pub const fmi3Constant: fmi3DependencyKind = 1;
pub const fmi3Fixed: fmi3DependencyKind = 2;
pub const fmi3Tunable: fmi3DependencyKind = 3;
pub const fmi3Discrete: fmi3DependencyKind = 4;
pub const fmi3Dependent: fmi3DependencyKind = 5;

/// fmi3IntervalQualifier (written by fmi3GetInterval*, never here).
pub type fmi3IntervalQualifier = c_int;

/// fmi3LogMessageCallback: not variadic in FMI 3.0, the message is plain text.
pub type fmi3LogMessageCallback = Option<
    unsafe extern "C" fn(
        instanceEnvironment: fmi3InstanceEnvironment,
        status: fmi3Status,
        category: fmi3String,
        message: fmi3String,
    ),
>;

pub type fmi3IntermediateUpdateCallback = Option<
    unsafe extern "C" fn(
        instanceEnvironment: fmi3InstanceEnvironment,
        intermediateUpdateTime: fmi3Float64,
        intermediateVariableSetRequested: fmi3Boolean,
        intermediateVariableGetAllowed: fmi3Boolean,
        intermediateStepFinished: fmi3Boolean,
        canReturnEarly: fmi3Boolean,
        earlyReturnRequested: *mut fmi3Boolean,
        earlyReturnTime: *mut fmi3Float64,
    ),
>;

pub type fmi3ClockUpdateCallback =
    Option<unsafe extern "C" fn(instanceEnvironment: fmi3InstanceEnvironment)>;
pub type fmi3LockPreemptionCallback = Option<unsafe extern "C" fn()>;
pub type fmi3UnlockPreemptionCallback = Option<unsafe extern "C" fn()>;

#[cfg(test)]
mod tests {
    use super::*;
    use std::mem::size_of;

    #[test]
    fn abi_sizes_match_the_c_headers() {
        assert_eq!(size_of::<fmi3Status>(), size_of::<c_int>());
        assert_eq!(size_of::<fmi3Boolean>(), 1);
        assert_eq!(size_of::<fmi3ValueReference>(), 4);
        assert_eq!(
            size_of::<fmi3LogMessageCallback>(),
            size_of::<*const c_void>()
        );
        assert_eq!(fmi3Status::Fatal as c_int, 4);
    }
}
