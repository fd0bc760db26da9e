//! A generic FMI 2.0 Co-Simulation layer. Models implement `model::Model`
//! and describe themselves with a `model::ModelInfo`; this module exports
//! the C API (`exports`), keeps per-instance state (`instance`), saves and
//! restores FMU states (`state`) and writes modelDescription.xml
//! (`model_description`). Nothing here knows what a model computes.
//!
//! The crate root provides `crate::exported_models()`, the models this
//! binary serves; fmi2Instantiate picks one by GUID.

pub mod exports;
pub mod guid;
pub mod instance;
pub mod logging;
pub mod model;
pub mod model_description;
pub mod resource;
pub mod state;
pub mod state_machine;
pub mod types;
pub mod units;
pub mod variables;

#[cfg(test)]
pub(crate) mod test_support;

// What a model adapter needs.
pub use model::{Causality, Model, ModelInfo, StepError, VarType, Variability, Variable};
pub use model_description::{guid, model_description_xml};
