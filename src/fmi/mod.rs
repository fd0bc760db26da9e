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
//! `abi` is the C boundary both share (pointer checks, panic guard, error
//! policy), `status` the status type both return.
//!
//! The crate root provides `crate::exported_models()`, the models this
//! binary serves; instantiation picks one by GUID.

pub mod abi;
pub mod access;
pub mod fmi2;
pub mod fmi3;
pub mod guid;
pub mod instance;
pub mod logging;
pub mod model;
pub mod resource;
pub mod state;
pub mod state_machine;
pub mod status;
pub mod units;
pub mod variables;
pub mod xml;

#[cfg(test)]
pub(crate) mod test_support;

// What a model adapter needs.
pub use guid::guid;
pub use model::{Causality, Model, ModelInfo, StepError, VarType, Variability, Variable};
