//! Algorithm 7, B's simulations: Misawa's discrete nonlinear SMC
//! (E(24)-(28)) on the measured full state, without a filter. The model's
//! one-step prediction from the last state used is what a measured channel
//! is screened against and what replaces one that is not used; its
//! residual plays the part of the filter's correction K_k for the
//! disturbance estimate.

use crate::prelude::*;

use super::baseline::hold;
use super::config::ControllerConfig;
use super::delay::predict_ahead;
use super::design::{misawa, retune_misawa};
use super::pipeline::{Pipeline, SampleInputs, Sampled, Shared};
use crate::control::misawa::Misawa;
use crate::estimators::Correction;
use crate::models::nonlinear::NonlinearEuler;
use crate::models::{DiscreteModel, State};
use crate::params::ConfigError;
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FullStateDsmc {
    pub law: Misawa<NonlinearEuler>,
}

impl Pipeline for FullStateDsmc {
    fn sample(&mut self, i: &SampleInputs, shared: &mut Shared) -> Sampled {
        let (nl, law) = (i.model, &mut self.law);
        // The model's one-step prediction from the last state used.
        let prior = shared.x_meas_prev.map(|xp| nl.step(&xp, i.u_applied));
        let zs = shared.screen.check(&i.z, prior.as_ref());
        let (control, correction, xhat, k) = match prior {
            _ if zs[0].is_finite() && zs[1].is_finite() => {
                let x = State::new(zs[0], zs[1], i.z_acc);
                let xp = predict_ahead(nl, &x, i.history, i.d);
                let c = law.control(&xp, &i.xd_law, &i.xd_law_next, &State::zeros());
                (c, Correction::Applied, x, State::zeros())
            }
            Some(p) => {
                let pick = |v: f64, q: f64| if v.is_finite() { v } else { q };
                let x = State::new(pick(zs[0], p[0]), pick(zs[1], p[1]), p[2]);
                let xp = predict_ahead(nl, &x, i.history, i.d);
                let c = law.control(&xp, &i.xd_law, &i.xd_law_next, &State::zeros());
                (c, Correction::MissingMeasurement, x, State::zeros())
            }
            None => hold(i.last),
        };
        // No filter: the residual of the model's one-step prediction from
        // the last measured state plays the part of K (zero while a
        // channel is not measured: the estimate holds).
        let (c, ts_cb) = law.surface();
        let residual = match prior {
            Some(p) if correction == Correction::Applied => xhat - p,
            _ => State::zeros(),
        };
        // (none before the first measured state: nothing to hold)
        if correction == Correction::Applied || prior.is_some() {
            *shared.x_meas_prev = Some(xhat);
        }
        Sampled {
            control,
            correction,
            xhat,
            k,
            surface: Some(((c * residual)[0], ts_cb)),
        }
    }

    fn retune(
        &mut self,
        cfg: &ControllerConfig,
        _warnings: &mut Vec<String>,
    ) -> Result<(), ConfigError> {
        retune_misawa(&mut self.law, cfg)
    }

    fn adopt(&mut self, from: &Self) -> Result<(), String> {
        self.law.adopt(&from.law)
    }
}

/// Algorithm 7.
pub(super) fn build(
    cfg: &ControllerConfig,
    model: NonlinearEuler,
) -> Result<FullStateDsmc, ConfigError> {
    Ok(FullStateDsmc {
        law: misawa(cfg, model)?,
    })
}
