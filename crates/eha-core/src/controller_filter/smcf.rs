//! Sliding Mode Controller and Filter, A section 4.3. The six steps, per
//! sample k:
//!   1. a priori x^_{k|k-1} = Phi^ x^_{k-1|k-1} + G^ u_{k-1}             A(40)-(41)
//!   2. filter gain K_k from e_{z,k|k-1}                                  A(31)
//!   3. switching function on the posterior, S_k = C (x_{d,k} - x^_{k|k})  A(34)
//!   4. u_k by A(37) with u_eq = (C G)^-1 C (x_{d,k+1} - Phi^ x^_{k|k})     A(38)
//!   5. a posteriori x^_{k|k} = x^_{k|k-1} + K_k                           A(42)
//!   6. repeat.
//!
//! A(34), A(37) and A(38) print x^_{k|k-1} - K_k: a sign typo for the
//! posterior x^_{k|k-1} + K_k (compare A(27), A(42)); the posterior is used.
//! The same pipeline with a Kalman filter in place of the VSF is the
//! "SMC + KF" baseline.

use super::delay::{predict_ahead, InputHistory};
use super::supervision::Screen;
use crate::control::smc::LinearSmc;
use crate::control::ControlOutput;
use crate::estimators::{Correction, Estimator};
use crate::models::{DiscreteModel, State};
use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Smcf<E> {
    pub estimator: E,
    pub smc: LinearSmc,
}

impl<E: Estimator> Smcf<E> {
    /// Steps 1, 2 and 5 with the input the plant applied over the last
    /// sample (u_{k-1}, or u_{k-1-d} with an input delay d: delay.rs); the
    /// measurement screened against the prediction in between
    /// (supervision.rs: a channel not used leaves its rows on the prediction).
    pub fn filter(
        &mut self,
        first: bool,
        u_applied: f64,
        z: &Vector2<f64>,
        screen: &mut Screen,
    ) -> Correction {
        if !first {
            self.estimator.predict(u_applied); // step 1
        }
        let z = screen.check(z, Some(&self.estimator.prior()));
        self.estimator.correct(&z) // steps 2 and 5
    }

    /// Steps 3 and 4 on `x` (the posterior x^_{k|k}, or x^_{k+d|k} with a delay).
    pub fn control(&self, x: &State, xd: &State, xd_next: &State) -> ControlOutput {
        self.smc.control(x, xd, xd_next)
    }

    /// One sample with an input delay d (delay.rs): steps 1, 2, 5 on the
    /// input the plant applied, u_{k-1-d}, then steps 3, 4 on x^_{k+d|k}
    /// predicted through `model` with the inputs in flight, against the
    /// reference d samples ahead. Returns the law's output, the
    /// correction, the posterior and the gain.
    #[allow(clippy::too_many_arguments)]
    pub fn sample<M: DiscreteModel>(
        &mut self,
        first: bool,
        z: &Vector2<f64>,
        model: &M,
        history: &InputHistory,
        d: usize,
        xd: &State,
        xd_next: &State,
        screen: &mut Screen,
    ) -> (ControlOutput, Correction, State, State) {
        let c = self.filter(first, history.get(d), z, screen);
        let x = self.estimator.posterior();
        let out = self.control(&predict_ahead(model, &x, history, d), xd, xd_next);
        (out, c, x, self.estimator.gain())
    }
}
