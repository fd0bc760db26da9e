//! The FMI 2.0 and FMI 3.0 C APIs as tables of function pointers, taken
//! from the rlib's exports or from a dlopen'ed library.

use std::os::raw::{c_char, c_void};

use eha_fmu::fmi::fmi2::types::*;
use eha_fmu::fmi::fmi3::types::*;

/// Each face's exports as the rlib has them: the generic ones from fmi_cs,
/// the instantiation over our models from the crate root (export_models!).
mod exports2 {
    pub use eha_fmu::fmi::fmi2::exports::*;
    pub use eha_fmu::fmi2Instantiate;
}
mod exports3 {
    pub use eha_fmu::fmi::fmi3::exports::*;
    pub use eha_fmu::fmi3InstantiateCoSimulation;
}

macro_rules! api {
    ($(#[$doc:meta])* $api:ident, $exports:path, $symbols:ident {
        $( $field:ident = fn($($arg:ty),*) $(-> $ret:ty)? ;)*
    }) => {
        $(#[$doc])*
        #[derive(Clone, Copy)]
        pub struct $api {
            $( pub $field: unsafe extern "C" fn($($arg),*) $(-> $ret)?, )*
        }

        impl $api {
            /// The functions of the rlib this test is linked with.
            pub fn rlib() -> $api {
                use $exports as exports;
                $api { $( $field: exports::$field, )* }
            }

            /// The functions of a library opened with dlopen.
            ///
            /// # Safety
            /// `handle` must come from dlopen and stay open while the table is used.
            pub unsafe fn from_handle(handle: *mut c_void) -> Result<$api, String> {
                Ok($api { $( $field: {
                    let p = libc::dlsym(handle, concat!(stringify!($field), "\0").as_ptr() as *const c_char);
                    if p.is_null() {
                        return Err(format!("symbol {} not found", stringify!($field)));
                    }
                    std::mem::transmute::<*mut c_void, unsafe extern "C" fn($($arg),*) $(-> $ret)?>(p)
                }, )* })
            }
        }

        /// The exported symbol names, in the order of the standard's headers.
        pub const $symbols: &[&str] = &[$(stringify!($field)),*];
    };
}

api! {
    /// Every FMI 2.0 common and Co-Simulation function.
    Api2, self::exports2, SYMBOLS2 {
    fmi2GetTypesPlatform = fn() -> *const fmi2Char;
    fmi2GetVersion = fn() -> *const fmi2Char;
    fmi2SetDebugLogging = fn(fmi2Component, fmi2Boolean, usize, *const fmi2String) -> fmi2Status;
    fmi2Instantiate = fn(fmi2String, fmi2Type, fmi2String, fmi2String, *const fmi2CallbackFunctions, fmi2Boolean, fmi2Boolean) -> fmi2Component;
    fmi2FreeInstance = fn(fmi2Component);
    fmi2SetupExperiment = fn(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean, fmi2Real) -> fmi2Status;
    fmi2EnterInitializationMode = fn(fmi2Component) -> fmi2Status;
    fmi2ExitInitializationMode = fn(fmi2Component) -> fmi2Status;
    fmi2Terminate = fn(fmi2Component) -> fmi2Status;
    fmi2Reset = fn(fmi2Component) -> fmi2Status;
    fmi2GetReal = fn(fmi2Component, *const fmi2ValueReference, usize, *mut fmi2Real) -> fmi2Status;
    fmi2GetInteger = fn(fmi2Component, *const fmi2ValueReference, usize, *mut fmi2Integer) -> fmi2Status;
    fmi2GetBoolean = fn(fmi2Component, *const fmi2ValueReference, usize, *mut fmi2Boolean) -> fmi2Status;
    fmi2GetString = fn(fmi2Component, *const fmi2ValueReference, usize, *mut fmi2String) -> fmi2Status;
    fmi2SetReal = fn(fmi2Component, *const fmi2ValueReference, usize, *const fmi2Real) -> fmi2Status;
    fmi2SetInteger = fn(fmi2Component, *const fmi2ValueReference, usize, *const fmi2Integer) -> fmi2Status;
    fmi2SetBoolean = fn(fmi2Component, *const fmi2ValueReference, usize, *const fmi2Boolean) -> fmi2Status;
    fmi2SetString = fn(fmi2Component, *const fmi2ValueReference, usize, *const fmi2String) -> fmi2Status;
    fmi2GetFMUstate = fn(fmi2Component, *mut fmi2FMUstate) -> fmi2Status;
    fmi2SetFMUstate = fn(fmi2Component, fmi2FMUstate) -> fmi2Status;
    fmi2FreeFMUstate = fn(fmi2Component, *mut fmi2FMUstate) -> fmi2Status;
    fmi2SerializedFMUstateSize = fn(fmi2Component, fmi2FMUstate, *mut usize) -> fmi2Status;
    fmi2SerializeFMUstate = fn(fmi2Component, fmi2FMUstate, *mut fmi2Byte, usize) -> fmi2Status;
    fmi2DeSerializeFMUstate = fn(fmi2Component, *const fmi2Byte, usize, *mut fmi2FMUstate) -> fmi2Status;
    fmi2GetDirectionalDerivative = fn(fmi2Component, *const fmi2ValueReference, usize, *const fmi2ValueReference, usize, *const fmi2Real, *mut fmi2Real) -> fmi2Status;
    fmi2SetRealInputDerivatives = fn(fmi2Component, *const fmi2ValueReference, usize, *const fmi2Integer, *const fmi2Real) -> fmi2Status;
    fmi2GetRealOutputDerivatives = fn(fmi2Component, *const fmi2ValueReference, usize, *const fmi2Integer, *mut fmi2Real) -> fmi2Status;
    fmi2DoStep = fn(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean) -> fmi2Status;
    fmi2CancelStep = fn(fmi2Component) -> fmi2Status;
    fmi2GetStatus = fn(fmi2Component, fmi2StatusKind, *mut fmi2Status) -> fmi2Status;
    fmi2GetRealStatus = fn(fmi2Component, fmi2StatusKind, *mut fmi2Real) -> fmi2Status;
    fmi2GetIntegerStatus = fn(fmi2Component, fmi2StatusKind, *mut fmi2Integer) -> fmi2Status;
    fmi2GetBooleanStatus = fn(fmi2Component, fmi2StatusKind, *mut fmi2Boolean) -> fmi2Status;
    fmi2GetStringStatus = fn(fmi2Component, fmi2StatusKind, *mut fmi2String) -> fmi2Status;
}}

type I3 = fmi3Instance;
type Vr = *const fmi3ValueReference;
type S3 = fmi3Status;

api! {
    /// Every FMI 3.0 function (fmi3FunctionTypes.h).
    Api3, self::exports3, SYMBOLS3 {
    fmi3GetVersion = fn() -> *const fmi3Char;
    fmi3SetDebugLogging = fn(I3, fmi3Boolean, usize, *const fmi3String) -> S3;
    fmi3InstantiateModelExchange = fn(fmi3String, fmi3String, fmi3String, fmi3Boolean, fmi3Boolean, fmi3InstanceEnvironment, fmi3LogMessageCallback) -> I3;
    fmi3InstantiateCoSimulation = fn(fmi3String, fmi3String, fmi3String, fmi3Boolean, fmi3Boolean, fmi3Boolean, fmi3Boolean, Vr, usize, fmi3InstanceEnvironment, fmi3LogMessageCallback, fmi3IntermediateUpdateCallback) -> I3;
    fmi3InstantiateScheduledExecution = fn(fmi3String, fmi3String, fmi3String, fmi3Boolean, fmi3Boolean, fmi3InstanceEnvironment, fmi3LogMessageCallback, fmi3ClockUpdateCallback, fmi3LockPreemptionCallback, fmi3UnlockPreemptionCallback) -> I3;
    fmi3FreeInstance = fn(I3);
    fmi3EnterInitializationMode = fn(I3, fmi3Boolean, fmi3Float64, fmi3Float64, fmi3Boolean, fmi3Float64) -> S3;
    fmi3ExitInitializationMode = fn(I3) -> S3;
    fmi3EnterEventMode = fn(I3) -> S3;
    fmi3Terminate = fn(I3) -> S3;
    fmi3Reset = fn(I3) -> S3;
    fmi3GetFloat32 = fn(I3, Vr, usize, *mut fmi3Float32, usize) -> S3;
    fmi3GetFloat64 = fn(I3, Vr, usize, *mut fmi3Float64, usize) -> S3;
    fmi3GetInt8 = fn(I3, Vr, usize, *mut fmi3Int8, usize) -> S3;
    fmi3GetUInt8 = fn(I3, Vr, usize, *mut fmi3UInt8, usize) -> S3;
    fmi3GetInt16 = fn(I3, Vr, usize, *mut fmi3Int16, usize) -> S3;
    fmi3GetUInt16 = fn(I3, Vr, usize, *mut fmi3UInt16, usize) -> S3;
    fmi3GetInt32 = fn(I3, Vr, usize, *mut fmi3Int32, usize) -> S3;
    fmi3GetUInt32 = fn(I3, Vr, usize, *mut fmi3UInt32, usize) -> S3;
    fmi3GetInt64 = fn(I3, Vr, usize, *mut fmi3Int64, usize) -> S3;
    fmi3GetUInt64 = fn(I3, Vr, usize, *mut fmi3UInt64, usize) -> S3;
    fmi3GetBoolean = fn(I3, Vr, usize, *mut fmi3Boolean, usize) -> S3;
    fmi3GetString = fn(I3, Vr, usize, *mut fmi3String, usize) -> S3;
    fmi3GetBinary = fn(I3, Vr, usize, *mut usize, *mut fmi3Binary, usize) -> S3;
    fmi3GetClock = fn(I3, Vr, usize, *mut fmi3Clock) -> S3;
    fmi3SetFloat32 = fn(I3, Vr, usize, *const fmi3Float32, usize) -> S3;
    fmi3SetFloat64 = fn(I3, Vr, usize, *const fmi3Float64, usize) -> S3;
    fmi3SetInt8 = fn(I3, Vr, usize, *const fmi3Int8, usize) -> S3;
    fmi3SetUInt8 = fn(I3, Vr, usize, *const fmi3UInt8, usize) -> S3;
    fmi3SetInt16 = fn(I3, Vr, usize, *const fmi3Int16, usize) -> S3;
    fmi3SetUInt16 = fn(I3, Vr, usize, *const fmi3UInt16, usize) -> S3;
    fmi3SetInt32 = fn(I3, Vr, usize, *const fmi3Int32, usize) -> S3;
    fmi3SetUInt32 = fn(I3, Vr, usize, *const fmi3UInt32, usize) -> S3;
    fmi3SetInt64 = fn(I3, Vr, usize, *const fmi3Int64, usize) -> S3;
    fmi3SetUInt64 = fn(I3, Vr, usize, *const fmi3UInt64, usize) -> S3;
    fmi3SetBoolean = fn(I3, Vr, usize, *const fmi3Boolean, usize) -> S3;
    fmi3SetString = fn(I3, Vr, usize, *const fmi3String, usize) -> S3;
    fmi3SetBinary = fn(I3, Vr, usize, *const usize, *const fmi3Binary, usize) -> S3;
    fmi3SetClock = fn(I3, Vr, usize, *const fmi3Clock) -> S3;
    fmi3GetNumberOfVariableDependencies = fn(I3, fmi3ValueReference, *mut usize) -> S3;
    fmi3GetVariableDependencies = fn(I3, fmi3ValueReference, *mut usize, *mut fmi3ValueReference, *mut usize, *mut fmi3DependencyKind, usize) -> S3;
    fmi3GetFMUState = fn(I3, *mut fmi3FMUState) -> S3;
    fmi3SetFMUState = fn(I3, fmi3FMUState) -> S3;
    fmi3FreeFMUState = fn(I3, *mut fmi3FMUState) -> S3;
    fmi3SerializedFMUStateSize = fn(I3, fmi3FMUState, *mut usize) -> S3;
    fmi3SerializeFMUState = fn(I3, fmi3FMUState, *mut fmi3Byte, usize) -> S3;
    fmi3DeserializeFMUState = fn(I3, *const fmi3Byte, usize, *mut fmi3FMUState) -> S3;
    fmi3GetDirectionalDerivative = fn(I3, Vr, usize, Vr, usize, *const fmi3Float64, usize, *mut fmi3Float64, usize) -> S3;
    fmi3GetAdjointDerivative = fn(I3, Vr, usize, Vr, usize, *const fmi3Float64, usize, *mut fmi3Float64, usize) -> S3;
    fmi3EnterConfigurationMode = fn(I3) -> S3;
    fmi3ExitConfigurationMode = fn(I3) -> S3;
    fmi3GetIntervalDecimal = fn(I3, Vr, usize, *mut fmi3Float64, *mut fmi3IntervalQualifier) -> S3;
    fmi3GetIntervalFraction = fn(I3, Vr, usize, *mut fmi3UInt64, *mut fmi3UInt64, *mut fmi3IntervalQualifier) -> S3;
    fmi3GetShiftDecimal = fn(I3, Vr, usize, *mut fmi3Float64) -> S3;
    fmi3GetShiftFraction = fn(I3, Vr, usize, *mut fmi3UInt64, *mut fmi3UInt64) -> S3;
    fmi3SetIntervalDecimal = fn(I3, Vr, usize, *const fmi3Float64) -> S3;
    fmi3SetIntervalFraction = fn(I3, Vr, usize, *const fmi3UInt64, *const fmi3UInt64) -> S3;
    fmi3SetShiftDecimal = fn(I3, Vr, usize, *const fmi3Float64) -> S3;
    fmi3SetShiftFraction = fn(I3, Vr, usize, *const fmi3UInt64, *const fmi3UInt64) -> S3;
    fmi3EvaluateDiscreteStates = fn(I3) -> S3;
    fmi3UpdateDiscreteStates = fn(I3, *mut fmi3Boolean, *mut fmi3Boolean, *mut fmi3Boolean, *mut fmi3Boolean, *mut fmi3Boolean, *mut fmi3Float64) -> S3;
    fmi3EnterContinuousTimeMode = fn(I3) -> S3;
    fmi3CompletedIntegratorStep = fn(I3, fmi3Boolean, *mut fmi3Boolean, *mut fmi3Boolean) -> S3;
    fmi3SetTime = fn(I3, fmi3Float64) -> S3;
    fmi3SetContinuousStates = fn(I3, *const fmi3Float64, usize) -> S3;
    fmi3GetContinuousStateDerivatives = fn(I3, *mut fmi3Float64, usize) -> S3;
    fmi3GetEventIndicators = fn(I3, *mut fmi3Float64, usize) -> S3;
    fmi3GetContinuousStates = fn(I3, *mut fmi3Float64, usize) -> S3;
    fmi3GetNominalsOfContinuousStates = fn(I3, *mut fmi3Float64, usize) -> S3;
    fmi3GetNumberOfEventIndicators = fn(I3, *mut usize) -> S3;
    fmi3GetNumberOfContinuousStates = fn(I3, *mut usize) -> S3;
    fmi3EnterStepMode = fn(I3) -> S3;
    fmi3GetOutputDerivatives = fn(I3, Vr, usize, *const fmi3Int32, *mut fmi3Float64, usize) -> S3;
    fmi3DoStep = fn(I3, fmi3Float64, fmi3Float64, fmi3Boolean, *mut fmi3Boolean, *mut fmi3Boolean, *mut fmi3Boolean, *mut fmi3Float64) -> S3;
    fmi3ActivateModelPartition = fn(I3, fmi3ValueReference, fmi3Float64) -> S3;
}}
