//! Smooth Sliding Mode Controller and Filter, E section 2 and Fig. 1: the
//! revised SVSF (E(8)-(13), C(18)-(33)) feeds Misawa's discrete nonlinear SMC
//! (E(24)-(28)), both built on the same Euler model of the EHA. Per sample:
//!   1. a priori x^_{k|k-1} from the model, E(8)
//!   2. SVSF gain K_k and posterior x^_{k|k} = x^_{k|k-1} + K_k, E(10)-(11)
//!   3. S_k = C (x_{d,k} - x^_{k|k}), E(15); p^_k, E(25); phi_k, B(40); u_k, E(24)
//!
//! K_{k+1} in E(25) is not known at step k (SPEC 4). `Feedforward::Latest`
//! uses K_k, `Feedforward::None` uses zero; the default is chosen per
//! estimator by measurement (see the closing table in docs and the tests).
//! The same pipeline with an EKF is the "DSMC + EKF" pairing of B and D.

use super::delay::{predict_ahead_keeping, InputHistory};
use super::supervision::Screen;
use crate::control::misawa::Misawa;
use crate::control::ControlOutput;
use crate::estimators::{Correction, Estimator};
use crate::models::nonlinear::NonlinearEuler;
use crate::models::State;
use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Feedforward {
    None,
    Latest,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Ssmcf<E> {
    pub estimator: E,
    pub law: Misawa<NonlinearEuler>,
    pub feedforward: Feedforward,
}

impl<E: Estimator> Ssmcf<E> {
    /// Steps 1 and 2 with the input the plant applied over the last sample
    /// (u_{k-1}, or u_{k-1-d} with an input delay d: delay.rs); `prior`,
    /// when given, is F(x^_{k-1|k-1}, u_applied) already computed. The
    /// measurement is screened against the prediction before step 2
    /// (supervision.rs).
    pub fn filter(
        &mut self,
        first: bool,
        u_applied: f64,
        prior: Option<&State>,
        z: &Vector2<f64>,
        screen: &mut Screen,
    ) -> Correction {
        if !first {
            match prior {
                Some(p) => self.estimator.predict_given(u_applied, p),
                None => self.estimator.predict(u_applied),
            }
        }
        let z = screen.check(z, Some(&self.estimator.prior()));
        self.estimator.correct(&z)
    }

    /// One sample with an input delay d (delay.rs): steps 1, 2 on the
    /// input the plant applied, u_{k-1-d}, then step 3 on x^_{k+d|k}
    /// predicted through the law's model with the inputs in flight,
    /// against the reference d samples ahead. `kept` carries the first
    /// prediction step F(x^_{k|k}, u_{k-d}) to the next sample, whose prior
    /// it is when d stays (one model evaluation saved, bit for bit).
    /// Returns the law's output, the correction, the posterior and the gain.
    #[allow(clippy::too_many_arguments)]
    pub fn sample(
        &mut self,
        first: bool,
        z: &Vector2<f64>,
        history: &InputHistory,
        d: usize,
        kept: &mut Option<(usize, State)>,
        xd: &State,
        xd_next: &State,
        screen: &mut Screen,
    ) -> (ControlOutput, Correction, State, State) {
        let prior = kept.take().filter(|(dk, _)| *dk == d);
        let c = self.filter(
            first,
            history.get(d),
            prior.as_ref().map(|(_, x)| x),
            z,
            screen,
        );
        let x = self.estimator.posterior();
        let model = *self.law.model();
        let xp = predict_ahead_keeping(&model, &x, history, d, kept);
        let out = self.control(&xp, xd, xd_next);
        (out, c, x, self.estimator.gain())
    }

    /// Step 3 on `x` (the posterior x^_{k|k}, or x^_{k+d|k} with a delay).
    pub fn control(&mut self, x: &State, xd: &State, xd_next: &State) -> ControlOutput {
        let k_next = match self.feedforward {
            Feedforward::None => State::zeros(),
            Feedforward::Latest => self.estimator.gain(),
        };
        self.law.control(x, xd, xd_next, &k_next)
    }
}
