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
//! With the SVSF this is algorithm 2; the same pipeline with an EKF is the
//! "DSMC + EKF" pairing of B and D (algorithm 4).

use crate::prelude::*;

use super::config::ControllerConfig;
use super::delay::predict_ahead_keeping;
use super::design::{check, ekf_params, misawa, retune_misawa};
use super::pipeline::{Pipeline, SampleInputs, Sampled, Shared};
use super::supervision::Screen;
use crate::control::misawa::Misawa;
use crate::control::ControlOutput;
use crate::estimators::ekf::Ekf;
use crate::estimators::svsf::{Svsf, SvsfDesign};
use crate::estimators::{Correction, Estimator};
use crate::models::nonlinear::NonlinearEuler;
use crate::models::State;
use crate::params::ConfigError;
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

    /// Step 3 on `x` (the posterior x^_{k|k}, or x^_{k+d|k} with a delay).
    pub fn control(&mut self, x: &State, xd: &State, xd_next: &State) -> ControlOutput {
        let k_next = match self.feedforward {
            Feedforward::None => State::zeros(),
            Feedforward::Latest => self.estimator.gain(),
        };
        self.law.control(x, xd, xd_next, &k_next)
    }
}

impl<E: Estimator> Pipeline for Ssmcf<E> {
    /// One sample with an input delay d (delay.rs): steps 1, 2 on the
    /// input the plant applied, u_{k-1-d}, then step 3 on x^_{k+d|k}
    /// predicted through the law's model with the inputs in flight,
    /// against the reference d samples ahead. `next_prior` carries the
    /// first prediction step F(x^_{k|k}, u_{k-d}) to the next sample, whose
    /// prior it is when d stays (one model evaluation saved, bit for bit).
    fn sample(&mut self, i: &SampleInputs, shared: &mut Shared) -> Sampled {
        let prior = shared.next_prior.take().filter(|(dk, _)| *dk == i.d);
        let correction = self.filter(
            i.first,
            i.u_applied,
            prior.as_ref().map(|(_, x)| x),
            &i.z,
            shared.screen,
        );
        let xhat = self.estimator.posterior();
        let model = *self.law.model();
        let x_ahead = predict_ahead_keeping(&model, &xhat, i.history, i.d, shared.next_prior);
        let control = self.control(&x_ahead, &i.xd_law, &i.xd_law_next);
        let k = self.estimator.gain();
        let (c, ts_cb) = self.law.surface();
        Sampled {
            control,
            correction,
            xhat,
            k,
            surface: Some(((c * k)[0], ts_cb)),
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
        self.estimator.adopt(&from.estimator)?;
        self.law.adopt(&from.law)
    }
}

/// Algorithm 2, SSMCF: the revised SVSF.
pub(super) fn with_svsf(
    cfg: &ControllerConfig,
    model: NonlinearEuler,
    xhat0: State,
) -> Result<Ssmcf<Svsf<NonlinearEuler>>, ConfigError> {
    Ok(Ssmcf {
        estimator: Svsf::new(model, svsf_design(cfg)?, xhat0),
        law: misawa(cfg, model)?,
        feedforward: feedforward(cfg)?,
    })
}

/// Algorithm 4, DSMC + EKF: the extended Kalman filter on both channels.
pub(super) fn with_ekf(
    cfg: &ControllerConfig,
    model: NonlinearEuler,
    xhat0: State,
) -> Result<Ssmcf<Ekf<NonlinearEuler, 2>>, ConfigError> {
    ekf_params(cfg)?;
    Ok(Ssmcf {
        estimator: Ekf::new(model, cfg.ekf_p0, cfg.ekf_q, cfg.ekf_r, xhat0),
        law: misawa(cfg, model)?,
        feedforward: feedforward(cfg)?,
    })
}

pub(super) fn feedforward(cfg: &ControllerConfig) -> Result<Feedforward, ConfigError> {
    match cfg.gain_feedforward {
        0 => Ok(Feedforward::None),
        1 => Ok(Feedforward::Latest),
        f => Err(ConfigError::new(
            "gain_feedforward",
            format!("{f} is not 0 or 1"),
        )),
    }
}

fn svsf_design(cfg: &ControllerConfig) -> Result<SvsfDesign, ConfigError> {
    let gn = ["svsf_gamma_pos", "svsf_gamma_vel", "svsf_gamma_acc"];
    let pn = ["svsf_psi_pos", "svsf_psi_vel", "svsf_psi_acc"];
    for i in 0..3 {
        check(
            gn[i],
            (0.0..1.0).contains(&cfg.svsf_gamma[i]),
            format!("{} must be in [0, 1) (C(17))", cfg.svsf_gamma[i]),
        )?;
        check(
            pn[i],
            cfg.svsf_psi[i] > 0.0,
            format!("{} must be > 0", cfg.svsf_psi[i]),
        )?;
    }
    check(
        "svsf_acc_scale",
        (0.0..=1.0).contains(&cfg.svsf_acc_scale),
        format!("{} must be in [0, 1] (0: Ts)", cfg.svsf_acc_scale),
    )?;
    let unmeasured_scale = (cfg.svsf_acc_scale > 0.0).then_some(cfg.svsf_acc_scale);
    Ok(SvsfDesign {
        gamma: cfg.svsf_gamma,
        psi: cfg.svsf_psi,
        revised: cfg.svsf_revised,
        unmeasured_scale,
    })
}
