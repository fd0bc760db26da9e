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
//! "SMC + KF" baseline (algorithm 3); with the VSF it is algorithm 1.

use crate::prelude::*;

use super::config::ControllerConfig;
use super::delay::predict_ahead;
use super::design::{check, ekf_params, linear_model, surface_c};
use super::pipeline::{Pipeline, SampleInputs, Sampled, Shared};
use super::supervision::Screen;
use crate::control::smc::LinearSmc;
use crate::control::ControlOutput;
use crate::estimators::ekf::Ekf;
use crate::estimators::vsf::{Vsf, VsfDesign};
use crate::estimators::{Correction, Estimator};
use crate::models::linear::LinearEuler;
use crate::models::State;
use crate::params::ConfigError;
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
}

impl<E: Estimator> Pipeline for Smcf<E> {
    /// One sample with an input delay d (delay.rs): steps 1, 2, 5 on the
    /// input the plant applied, u_{k-1-d}, then steps 3, 4 on x^_{k+d|k}
    /// predicted through the linear model with the inputs in flight,
    /// against the reference d samples ahead.
    fn sample(&mut self, i: &SampleInputs, shared: &mut Shared) -> Sampled {
        let correction = self.filter(i.first, i.u_applied, &i.z, shared.screen);
        let xhat = self.estimator.posterior();
        let x_ahead = predict_ahead(i.linear, &xhat, i.history, i.d);
        let control = self.control(&x_ahead, &i.xd_law, &i.xd_law_next);
        let k = self.estimator.gain();
        Sampled {
            control,
            correction,
            xhat,
            k,
            surface: Some(((self.smc.c * k)[0], self.smc.cg())),
        }
    }

    fn retune(
        &mut self,
        cfg: &ControllerConfig,
        warnings: &mut Vec<String>,
    ) -> Result<(), ConfigError> {
        self.smc = linear_smc(cfg, &linear_model(cfg), warnings)?;
        Ok(())
    }

    fn adopt(&mut self, from: &Self) -> Result<(), String> {
        self.estimator.adopt(&from.estimator)
    }
}

/// Algorithm 1, SMCF: the VSF (A(31)) on the linear model.
pub(super) fn with_vsf(
    cfg: &ControllerConfig,
    linear: LinearEuler,
    xhat0: State,
    warnings: &mut Vec<String>,
) -> Result<Smcf<Vsf>, ConfigError> {
    check(
        "vsf_y",
        cfg.vsf_y >= 1.0,
        format!("{} must be >= 1 (A(31))", cfg.vsf_y),
    )?;
    for (i, n) in ["vsf_w_pos", "vsf_w_vel", "vsf_w_acc"]
        .into_iter()
        .enumerate()
    {
        check(
            n,
            cfg.vsf_w[i] >= 0.0,
            format!("{} must be >= 0", cfg.vsf_w[i]),
        )?;
    }
    check(
        "vsf_v",
        cfg.vsf_v >= 0.0,
        format!("{} must be >= 0", cfg.vsf_v),
    )?;
    check(
        "vsf_psi",
        cfg.vsf_psi >= 0.0,
        format!("{} must be >= 0 (0: default)", cfg.vsf_psi),
    )?;
    let design = VsfDesign {
        y: cfg.vsf_y,
        w_max: cfg.vsf_w,
        v_max: cfg.vsf_v,
        psi: (cfg.vsf_psi > 0.0).then_some(cfg.vsf_psi),
        ..VsfDesign::SEED
    };
    let vsf = Vsf::new(linear, design, xhat0)
        .ok_or_else(|| ConfigError::new("lin_omega_n2", "Phi is singular: the VSF needs Phi^-1"))?;
    if vsf.boundary_layer() <= 0.0 {
        return Err(ConfigError::new(
            "vsf_psi",
            "the default boundary layer is 0 (all noise bounds 0): set vsf_psi > 0",
        ));
    }
    Ok(Smcf {
        estimator: vsf,
        smc: linear_smc(cfg, &linear, warnings)?,
    })
}

/// Algorithm 3, SMC + KF: the Kalman filter on the linear model, position only.
pub(super) fn with_kalman_filter(
    cfg: &ControllerConfig,
    linear: LinearEuler,
    xhat0: State,
    warnings: &mut Vec<String>,
) -> Result<Smcf<Ekf<LinearEuler, 1>>, ConfigError> {
    ekf_params(cfg)?;
    let kf = Ekf::new(linear, cfg.ekf_p0, cfg.ekf_q, [cfg.ekf_r[0]], xhat0);
    Ok(Smcf {
        estimator: kf,
        smc: linear_smc(cfg, &linear, warnings)?,
    })
}

fn linear_smc(
    cfg: &ControllerConfig,
    model: &LinearEuler,
    warnings: &mut Vec<String>,
) -> Result<LinearSmc, ConfigError> {
    check(
        "smc_psi_c",
        cfg.smc_psi_c > 0.0,
        format!("{} must be > 0", cfg.smc_psi_c),
    )?;
    check(
        "smc_kc",
        cfg.smc_kc >= 0.0,
        format!("{} must be >= 0", cfg.smc_kc),
    )?;
    let factor = LinearSmc::reaching_factor(cfg.smc_kc, cfg.smc_psi_c);
    // |factor| = 1 is the seed's own pair (Kc = 10, psi_c = 5): kept
    // reproducible with a warning; beyond it the layer is repelling.
    check(
        "smc_kc",
        factor.abs() <= 1.0,
        format!("1 - Kc/psi_c = {factor}: outside [-1, 1] the boundary layer repels S"),
    )?;
    if factor.abs() == 1.0 {
        warnings.push(format!("smc_kc/smc_psi_c: 1 - Kc/psi_c = {factor} is on the stability edge (the seed's pair); S does not converge inside the layer"));
    }
    LinearSmc::new(
        surface_c(cfg)?,
        cfg.smc_kc,
        cfg.smc_psi_c,
        model.phi,
        model.g,
    )
    .ok_or_else(|| {
        ConfigError::new(
            "c_acc",
            "C G = c_acc Ts gain = 0: no equivalent control exists",
        )
    })
}
