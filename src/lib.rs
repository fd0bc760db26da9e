//! The tools around the EHA controller-filter FMUs, clients of the crates
//! that are the product: the numerical core (eha-core: models, estimators,
//! control laws, surface, references, the controller-filters), the generic
//! FMI runtime (fmi-cs) and the adapters with the FMU binary (eha-fmu).
//! Here: [`simulation`], the native closed loop and its campaigns;
//! [`identify`], identification and design from a log; [`cosim`], the
//! FMU master over any FMU's C API; [`ssp`], the SSP packages.

// `!(x > y)` is how this crate says "not greater, or NaN": every such test
// is a guard that must also refuse NaN, which `x <= y` would let through.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

// The core and the FMI runtime under the paths the tools name them by.
pub use eha_core::{
    control, controller_filter, estimators, models, param_table, params, reference, restore,
    sample_grid, surface,
};
pub use fmi_cs as fmi;

// The FMU importer (the Rust master of `eha cosim` and the fmu campaign
// engine) loads FMU binaries with dlopen: a tool of the Unix hosts the
// command-line tools run on.
#[cfg(unix)]
pub mod cosim;
pub mod identify;
pub mod simulation;
pub mod ssp;
