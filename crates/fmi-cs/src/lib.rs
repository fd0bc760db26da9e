//! The generic FMI Co-Simulation layer: one instance runtime shared by the
//! ABI faces of each FMI version. Models implement `model::Model` and
//! describe themselves with a `model::ModelInfo`; this module keeps
//! per-instance state (`instance`), saves and restores FMU states (`state`),
//! logs (`logging`), indexes value references (`variables`), derives the
//! GUID (`guid`) and the unit definitions (`units`); `access` packs the
//! variable table for the per-step Get/Set path. Nothing here knows what
//! a model computes.
//!
//! The faces turn the C ABI of one FMI version into calls of that runtime:
//! * [`fmi2`]: the FMI 2.0 exports, C types, state table and
//!   modelDescription.xml 2.0;
//! * [`fmi3`]: the same for FMI 3.0 Co-Simulation.
//!
//! `face` is what tells them apart inside the runtime, `abi` the C
//! boundary both share (pointer checks, panic guard, error policy),
//! `exports` the export bodies both share (freeing, FMU states, the
//! instantiation guard, the functions not provided), `status` the status
//! type both return. Dependencies run one way: the faces on `exports` and
//! `abi`, those on `instance`, that on `access` and `face`.
//!
//! This crate knows no model: the crate that builds the FMU library names
//! its models once, with [`export_models!`], which defines the two
//! instantiation exports (fmi2Instantiate, fmi3InstantiateCoSimulation)
//! over that list; instantiation picks one by GUID / instantiation token.
//! Every other export is here, under the features `fmi2` and `fmi3` (which
//! ABI face the library exports).

pub mod abi;
pub mod access;
pub mod exports;
pub mod face;
pub mod fmi2;
pub mod fmi3;
pub mod guid;
pub mod instance;
pub mod logging;
pub mod model;
pub mod resource;
#[doc(hidden)]
pub mod self_check;
pub mod state;
pub mod state_machine;
pub mod status;
pub mod units;
pub mod variables;
pub mod xml;

#[cfg(test)]
mod faces_tests;
#[cfg(test)]
pub(crate) mod test_support;

// What a model adapter needs.
pub use guid::guid;
pub use model::{Causality, Model, ModelInfo, StepError, VarType, Variability, Variable};

/// Name the models an FMU library serves (the crate building the cdylib,
/// once): defines `exported_models()` and the instantiation exports of
/// each face, fmi2Instantiate and fmi3InstantiateCoSimulation, which pick
/// a model of the list by GUID / instantiation token. They are exported
/// (`no_mangle`) under the invoking crate's features `fmi2` and `fmi3`,
/// which must forward to this crate's of the same names, as every other
/// export of the face is here.
#[macro_export]
macro_rules! export_models {
    ($($info:expr),+ $(,)?) => {
        /// The models this library exports; instantiation picks one by
        /// GUID (fmi_cs::export_models!).
        pub fn exported_models() -> &'static [&'static $crate::ModelInfo] {
            static MODELS: &[&$crate::ModelInfo] = &[$(&$info),+];
            MODELS
        }

        /// fmi2Instantiate over [`exported_models`] (fmi_cs::fmi2::exports::instantiate_from).
        ///
        /// # Safety
        /// The FMI 2.0 contract of fmi2Instantiate.
        #[allow(non_snake_case)]
        #[cfg_attr(feature = "fmi2", no_mangle)]
        pub unsafe extern "C" fn fmi2Instantiate(
            instanceName: $crate::fmi2::types::fmi2String,
            fmuType: $crate::fmi2::types::fmi2Type,
            fmuGUID: $crate::fmi2::types::fmi2String,
            fmuResourceLocation: $crate::fmi2::types::fmi2String,
            functions: *const $crate::fmi2::types::fmi2CallbackFunctions,
            visible: $crate::fmi2::types::fmi2Boolean,
            loggingOn: $crate::fmi2::types::fmi2Boolean,
        ) -> $crate::fmi2::types::fmi2Component {
            // The model list is only touched inside the panic guard.
            let models = ::std::panic::catch_unwind(exported_models).unwrap_or(&[]);
            $crate::fmi2::exports::instantiate_from(
                models,
                instanceName,
                fmuType,
                fmuGUID,
                fmuResourceLocation,
                functions,
                visible,
                loggingOn,
            )
        }

        /// fmi3InstantiateCoSimulation over [`exported_models`]
        /// (fmi_cs::fmi3::exports::instantiate_from).
        ///
        /// # Safety
        /// The FMI 3.0 contract of fmi3InstantiateCoSimulation.
        #[allow(non_snake_case, clippy::too_many_arguments)]
        #[cfg_attr(feature = "fmi3", no_mangle)]
        pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
            instanceName: $crate::fmi3::types::fmi3String,
            instantiationToken: $crate::fmi3::types::fmi3String,
            resourcePath: $crate::fmi3::types::fmi3String,
            visible: $crate::fmi3::types::fmi3Boolean,
            loggingOn: $crate::fmi3::types::fmi3Boolean,
            eventModeUsed: $crate::fmi3::types::fmi3Boolean,
            earlyReturnAllowed: $crate::fmi3::types::fmi3Boolean,
            requiredIntermediateVariables: *const $crate::fmi3::types::fmi3ValueReference,
            nRequiredIntermediateVariables: usize,
            instanceEnvironment: $crate::fmi3::types::fmi3InstanceEnvironment,
            logMessage: $crate::fmi3::types::fmi3LogMessageCallback,
            intermediateUpdate: $crate::fmi3::types::fmi3IntermediateUpdateCallback,
        ) -> $crate::fmi3::types::fmi3Instance {
            let models = ::std::panic::catch_unwind(exported_models).unwrap_or(&[]);
            $crate::fmi3::exports::instantiate_from(
                models,
                instanceName,
                instantiationToken,
                resourcePath,
                visible,
                loggingOn,
                eventModeUsed,
                earlyReturnAllowed,
                requiredIntermediateVariables,
                nRequiredIntermediateVariables,
                instanceEnvironment,
                logMessage,
                intermediateUpdate,
            )
        }
    };
}
