//! Control laws (SPEC 4). Each law is a pure function of the estimate (or
//! measurement) and the reference; sliding-mode laws return the switching
//! function S_k alongside u_k.

pub mod friction;
pub mod misawa;
pub mod pid;
pub mod smc;
pub mod spc;

/// u_k and the switching function S_k (0 for laws without one).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControlOutput {
    pub u: f64,
    pub s: f64,
}
