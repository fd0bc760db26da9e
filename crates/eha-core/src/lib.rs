//! The numerical core of the EHA sliding-mode controller-filters: what the
//! seed's equations compute, and nothing about FMI, files or threads.
//!
//! * [`models`]: the EHA plant (linear, reduced third-order, physical),
//!   its sensors, noise and faults, the test loads;
//! * [`estimators`]: VSF, SVSF, EKF and the disturbance estimate;
//! * [`control`]: the sliding-mode laws and the baselines (PID, SPC),
//!   friction compensation;
//! * [`surface`]: the sliding-surface design;
//! * [`controller_filter`]: SMCF, SSMCF and the other pipelines, with
//!   supervision (screening, coasting, safe state) and input-delay
//!   compensation;
//! * [`closed_loop`]: the loop of SPEC 5, one sample at a time, under
//!   either master order;
//! * [`reference`], [`sample_grid`]: reference trajectories and the sample
//!   clock; [`params`]: the parameter tables by name; [`restore`]: checks
//!   of restored state.
//!
//! `no_std` without its default `std` feature (crates/eha-mcu runs it on a
//! Cortex-M7). The step path allocates nothing; the errors of configuration
//! and restore are `String`s from `alloc`.

#![cfg_attr(not(any(feature = "std", test)), no_std)]
// `!(x > y)` is how this crate says "not greater, or NaN": every such test
// is a guard that must also refuse NaN, which `x <= y` would let through.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

extern crate alloc;

/// What the std prelude would give: the core's error messages are Strings.
pub(crate) mod prelude {
    pub use alloc::format;
    pub use alloc::string::{String, ToString};
    pub use alloc::vec::Vec;
}

pub mod closed_loop;
pub mod control;
pub mod controller_filter;
pub mod estimators;
pub mod models;
pub mod params;
pub mod reference;
pub mod restore;
pub mod sample_grid;
pub mod surface;
