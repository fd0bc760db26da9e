//! The FMUs of the EHA controller-filters: the only crate where the
//! numerical core (eha-core, which knows nothing of FMI) and the generic
//! FMI runtime (fmi-cs, which knows nothing of hydraulics) meet. [`fmus`]
//! holds the three thin adapters (controller, plant, load), each with the
//! one variable table its modelDescription.xml is generated from; this
//! crate's cdylib is the FMU binary.

// `!(x > y)` is how this crate says "not greater, or NaN": every such test
// is a guard that must also refuse NaN, which `x <= y` would let through.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

// The numerical core (crates/eha-core), under the paths the adapters and
// their users name it by.
pub use eha_core::{
    control, controller_filter, estimators, models, param_table, params, reference, restore,
    sample_grid, surface,
};

// The generic FMI layer (crates/fmi-cs).
pub use fmi_cs as fmi;

// The models this library exports, and the instantiation exports over them
// (fmi2Instantiate, fmi3InstantiateCoSimulation pick one by GUID).
fmi_cs::export_models!(fmus::controller::INFO, fmus::plant::INFO, fmus::load::INFO);

pub mod fmus;
