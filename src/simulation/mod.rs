//! Native closed loop (SPEC 5 master order with h = Ts), scenarios and metrics.

pub mod campaign;
pub mod closed_loop;
pub mod external_reference;
pub mod metrics;
pub mod scenario;
