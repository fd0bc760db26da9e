//! Bring your own actuator: identify the reduced EHA model (SPEC 2.2) from
//! a logged experiment and design the controller-filter from it.
//!
//! * [`log`]: the log format and everything that would bias a fit (NaN,
//!   gaps, non-uniform time, saturation), refused with row and column;
//! * [`excitation`]: the committed experiment (multisine under a
//!   stabilising loop) and its native run;
//! * [`svf`]: the state-variable filter the regression runs on;
//! * [`fit`]: equation-error least squares with the friction sign terms,
//!   confidence intervals, conditioning, held-out fit quality;
//! * [`design`]: surface by the DARE, DSMC gains and the checks the seed
//!   requires (E(26), the boundary-layer factor), filter bounds;
//! * [`output`]: the parameter files both FMUs read.

pub mod design;
pub mod excitation;
pub mod fit;
pub mod log;
pub mod output;
pub mod svf;
