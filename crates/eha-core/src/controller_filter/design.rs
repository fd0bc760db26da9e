//! What the configuration builds that several algorithms share: the
//! controller's models, the sliding surface, Misawa's DSMC and the EKF's
//! parameters, each validated by name (a parameter that is wrong gets a
//! `ConfigError` naming it, nothing is silently ignored).

use crate::prelude::*;

use super::config::ControllerConfig;
use crate::control::misawa::{Misawa, MisawaDesign};
use crate::models::linear::{LinearEha, LinearEuler};
use crate::models::nonlinear::{Friction, NonlinearEha, NonlinearEuler};
use crate::params::ConfigError;
use crate::surface;
use nalgebra::Matrix3;

pub(super) fn check(
    name: &'static str,
    ok: bool,
    reason: impl Into<String>,
) -> Result<(), ConfigError> {
    if ok {
        Ok(())
    } else {
        Err(ConfigError::new(name, reason))
    }
}

pub(super) fn nonlinear_model(cfg: &ControllerConfig) -> Result<NonlinearEha, ConfigError> {
    check(
        "tanh_lambda",
        cfg.tanh_lambda > 0.0,
        format!("{} must be > 0", cfg.tanh_lambda),
    )?;
    NonlinearEha::from_params(
        cfg.param_set,
        cfg.coeffs,
        Friction::Tanh {
            lambda: cfg.tanh_lambda,
        },
    )
}

/// The seed's Euler map of the linear model inside the controller (2.1).
pub(super) fn linear_model(cfg: &ControllerConfig) -> LinearEuler {
    let [omega_n2, two_zeta_omega_n, gain] = cfg.lin;
    LinearEuler::new(
        LinearEha {
            omega_n2,
            two_zeta_omega_n,
            gain,
        },
        cfg.ts,
    )
}

pub(super) fn surface_c(cfg: &ControllerConfig) -> Result<[f64; 3], ConfigError> {
    match cfg.surface {
        0 => Ok(cfg.c),
        1 => {
            for (i, n) in ["q_pos", "q_vel", "q_acc"].into_iter().enumerate() {
                check(n, cfg.q[i] > 0.0, format!("{} must be > 0", cfg.q[i]))?;
            }
            let d = surface::design(cfg.ts, &Matrix3::from_diagonal(&cfg.q.into()))
                .map_err(|e| ConfigError::new("surface", format!("LQ design failed: {e:?}")))?;
            Ok(d.c)
        }
        s => Err(ConfigError::new("surface", format!("{s} is not 0 or 1"))),
    }
}

pub(super) fn misawa_design(cfg: &ControllerConfig) -> Result<MisawaDesign, ConfigError> {
    check(
        "beta",
        cfg.beta >= 1.0,
        format!("{} must be >= 1 (E(3))", cfg.beta),
    )?;
    check(
        "mu",
        cfg.mu > 0.0 && cfg.mu < 1.0,
        format!("{} must be in (0, 1) (E(27))", cfg.mu),
    )?;
    check(
        "phi_sigma",
        cfg.phi_sigma >= 0.0,
        format!("{} must be >= 0", cfg.phi_sigma),
    )?;
    check(
        "phi_eps",
        cfg.phi_eps > 0.0,
        format!("{} must be > 0", cfg.phi_eps),
    )?;
    check(
        "dsmc_kc",
        cfg.dsmc_kc >= cfg.phi_sigma + 2.0 * cfg.phi_eps,
        format!(
            "Kc = {} must be >= Sigma + 2 eps = {} (E(26))",
            cfg.dsmc_kc,
            cfg.phi_sigma + 2.0 * cfg.phi_eps
        ),
    )?;
    Ok(MisawaDesign {
        c: surface_c(cfg)?,
        beta: cfg.beta,
        mu: cfg.mu,
        kc: cfg.dsmc_kc,
        sigma: cfg.phi_sigma,
        eps: cfg.phi_eps,
    })
}

pub(super) fn misawa(
    cfg: &ControllerConfig,
    model: NonlinearEuler,
) -> Result<Misawa<NonlinearEuler>, ConfigError> {
    Misawa::new(model, misawa_design(cfg)?)
        .ok_or_else(|| ConfigError::new("c_acc", "C b^ = 0: no control law exists"))
}

pub(super) fn ekf_params(cfg: &ControllerConfig) -> Result<(), ConfigError> {
    check(
        "ekf_p0",
        cfg.ekf_p0 > 0.0,
        format!("{} must be > 0", cfg.ekf_p0),
    )?;
    for (i, n) in ["ekf_q_pos", "ekf_q_vel", "ekf_q_acc"]
        .into_iter()
        .enumerate()
    {
        check(
            n,
            cfg.ekf_q[i] >= 0.0,
            format!("{} must be >= 0", cfg.ekf_q[i]),
        )?;
    }
    check(
        "ekf_r_pos",
        cfg.ekf_r[0] > 0.0,
        format!("{} must be > 0", cfg.ekf_r[0]),
    )?;
    check(
        "ekf_r_vel",
        cfg.ekf_r[1] > 0.0,
        format!("{} must be > 0", cfg.ekf_r[1]),
    )
}

/// Misawa's law retuned to `cfg`'s design (the full-state DSMC and the
/// SSMCF pipelines share it); on error nothing changes.
pub(super) fn retune_misawa(
    law: &mut Misawa<NonlinearEuler>,
    cfg: &ControllerConfig,
) -> Result<(), ConfigError> {
    let d = misawa_design(cfg)?;
    check(
        "c_acc",
        law.set_design(d),
        "C b^ = 0: no control law exists",
    )
}
