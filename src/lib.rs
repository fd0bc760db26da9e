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
//! * [`fmus`] holds the three thin adapters (controller, plant, load), each with the
//!   one variable table its modelDescription.xml is generated from.

// `!(x > y)` is how this crate says "not greater, or NaN": every such test
// is a guard that must also refuse NaN, which `x <= y` would let through.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

// The numerical core, its own crate (crates/eha-core), under the paths
// this crate has always given it.
pub use eha_core::{
    control, controller_filter, estimators, models, param_table, params, reference, restore,
    sample_grid, surface,
};

// The generic FMI layer, its own crate (crates/fmi-cs), under the path
// this crate has always given it.
pub use fmi_cs as fmi;

// The models this library exports, and the instantiation exports over them
// (fmi2Instantiate, fmi3InstantiateCoSimulation pick one by GUID).
fmi_cs::export_models!(fmus::controller::INFO, fmus::plant::INFO, fmus::load::INFO);

// The FMU importer (the Rust master of `eha cosim` and the fmu campaign
// engine) loads FMU binaries with dlopen: a tool of the Unix hosts the
// command-line tools run on. The Windows FMU binaries, built from this
// crate's cdylib, neither need nor carry it.
#[cfg(unix)]
pub mod cosim;
pub mod fmus;
pub mod identify;
pub mod simulation;
pub mod ssp;
