//! Sliding-mode controller-filters for an electrohydraulic actuator (EHA),
//! exported as FMI 2.0 Co-Simulation units.
//!
//! Layers, from the inside out:
//! * the numerical core — [`models`], [`estimators`], [`control`],
//!   [`surface`], [`controller_filter`], [`reference`], [`sample_grid`],
//!   [`simulation`] —
//!   knows nothing about FMI;
//! * [`fmi`] is a generic FMI Co-Simulation layer that knows nothing
//!   about hydraulics;
//! * [`fmus`] holds the two thin adapters (controller, plant), each with the
//!   one variable table its modelDescription.xml is generated from.

// `!(x > y)` is how this crate says "not greater, or NaN": every such test
// is a guard that must also refuse NaN, which `x <= y` would let through.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod fmi;

/// The models this library exports; fmi2Instantiate picks one by GUID.
pub fn exported_models() -> &'static [&'static fmi::ModelInfo] {
    static MODELS: [&fmi::ModelInfo; 2] = [&fmus::controller::INFO, &fmus::plant::INFO];
    &MODELS
}

pub mod control;
pub mod controller_filter;
pub mod estimators;
pub mod fmus;
pub mod identify;
pub mod models;
pub mod params;
pub mod reference;
pub mod restore;
pub mod sample_grid;
pub mod simulation;
pub mod ssp;
pub mod surface;
