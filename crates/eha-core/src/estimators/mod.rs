//! State estimators, all in the seed's predictor-corrector shape (SPEC 3):
//!   1. a priori  x^_{k|k-1} = F(x^_{k-1|k-1}, u_{k-1})
//!   2. gain      K_k from the innovation e_{z,k|k-1} = z_k - H x^_{k|k-1}
//!   3. posterior x^_{k|k} = x^_{k|k-1} + K_k
//!
//! Measurements are (position, velocity); an estimator built for m = 1
//! reads the position only.
//!
//! Non-finite measurements: one policy for every estimator — the sample is
//! treated as missing: the posterior is the prediction, the gain is zero and
//! the previous posterior output error is kept. `correct` reports it.

use crate::prelude::*;

pub mod disturbance;
pub mod ekf;
pub mod svsf;
pub mod vsf;

use crate::models::State;
use nalgebra::Vector2;

/// sat(v, psi)_i = clamp(v_i / psi_i, -1, 1): A(33), C(32).
pub fn sat(v: f64, psi: f64) -> f64 {
    (v / psi).clamp(-1.0, 1.0)
}

/// What the correction step did with z_k.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Correction {
    Applied,
    /// z_k was not finite: predict only.
    MissingMeasurement,
}

pub trait Estimator {
    /// Step 1, from the previous posterior and the previous input u_{k-1}.
    fn predict(&mut self, u_prev: f64);
    /// Step 1 when the caller already has F(x^_{k-1|k-1}, u_prev), computed
    /// from this estimator's own posterior and model (the delay
    /// compensation's first prediction step is the next sample's prior:
    /// controller_filter/delay.rs). The same result as `predict`, bit for
    /// bit; estimators whose prior is cheap ignore the hint.
    fn predict_given(&mut self, u_prev: f64, _prior: &State) {
        self.predict(u_prev);
    }
    /// Steps 2 and 3 with the measurement z_k = (position, velocity).
    fn correct(&mut self, z: &Vector2<f64>) -> Correction;
    fn prior(&self) -> State;
    fn posterior(&self) -> State;
    /// The correction K_k = x^_{k|k} - x^_{k|k-1} (for a Kalman filter the
    /// state increment, not the gain matrix).
    fn gain(&self) -> State;
    /// Restart from an initial estimate (posterior at k = 0).
    fn restart(&mut self, x0: State);
    /// Take the dynamic state (estimates, gains, memories) of `from`, a
    /// deserialized copy of this estimator's design, after checking it;
    /// the design stays this one's (crate::restore).
    fn adopt(&mut self, from: &Self) -> Result<(), String>
    where
        Self: Sized;
}

pub(crate) fn finite(z: &Vector2<f64>, m: usize) -> bool {
    z.iter().take(m).all(|v| v.is_finite())
}
