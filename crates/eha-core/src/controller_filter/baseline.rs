//! The seed's baselines without a model-based filter: PID (algorithm 5)
//! and SPC (algorithm 6), on the measured position. Their only model is
//! the constant-velocity prediction of the last position used, which the
//! screening checks a measurement against; without a measurement they hold
//! their last command (PID's integrator frozen).

use crate::prelude::*;

use super::config::ControllerConfig;
use super::design::check;
use super::pipeline::{Pipeline, SampleInputs, Sampled, Shared};
use super::supervision::Screen;
use super::ControllerOutputs;
use crate::control::pid::Pid;
use crate::control::spc::Spc;
use crate::control::ControlOutput;
use crate::estimators::Correction;
use crate::models::nonlinear::NonlinearEuler;
use crate::models::{DiscreteModel, State};
use crate::params::ConfigError;
use nalgebra::Vector2;

impl Pipeline for Pid {
    fn sample(&mut self, i: &SampleInputs, shared: &mut Shared) -> Sampled {
        baseline_step(i, shared, |pos| self.control(i.xd[0] - pos))
    }

    fn retune(
        &mut self,
        cfg: &ControllerConfig,
        _warnings: &mut Vec<String>,
    ) -> Result<(), ConfigError> {
        pid(cfg)?;
        Pid::retune(self, cfg.pid_gains());
        Ok(())
    }

    fn adopt(&mut self, from: &Self) -> Result<(), String> {
        Pid::adopt(self, from)
    }

    fn anti_windup(&mut self, e: f64, excess: f64) {
        Pid::anti_windup(self, e, excess);
    }
}

impl Pipeline for Spc {
    fn sample(&mut self, i: &SampleInputs, shared: &mut Shared) -> Sampled {
        baseline_step(i, shared, |pos| self.control(i.xd[0] - pos))
    }

    fn retune(
        &mut self,
        cfg: &ControllerConfig,
        _warnings: &mut Vec<String>,
    ) -> Result<(), ConfigError> {
        *self = spc(cfg)?;
        Ok(())
    }

    /// SPC has no dynamic state.
    fn adopt(&mut self, _from: &Self) -> Result<(), String> {
        Ok(())
    }
}

pub(super) fn pid(cfg: &ControllerConfig) -> Result<Pid, ConfigError> {
    let g = cfg.pid_gains();
    check(
        "pid_filter_hz",
        g.filter_hz > 0.0 && g.filter_hz < 0.5 / cfg.ts,
        format!("{} Hz must be in (0, Nyquist)", g.filter_hz),
    )?;
    Ok(Pid::new(g, cfg.ts))
}

pub(super) fn spc(cfg: &ControllerConfig) -> Result<Spc, ConfigError> {
    check(
        "spc_threshold",
        cfg.spc[2] >= 0.0,
        format!("{} must be >= 0", cfg.spc[2]),
    )?;
    Ok(cfg.spc_law())
}

/// PID's or SPC's sample: `law` on the tracking error of the position
/// used, or the last command held.
fn baseline_step(i: &SampleInputs, shared: &mut Shared, law: impl FnOnce(f64) -> f64) -> Sampled {
    let pos = baseline_position(
        shared.x_meas_prev,
        i.model,
        i.u_applied,
        &i.z,
        shared.screen,
    );
    baseline_sample(pos, i.z[1], i.last, law)
}

/// PID's and SPC's position at this sample: the measurement, if the
/// screen lets it through against x + Ts v of the last state used (the
/// model's position row; acceleration unknown, 0), else None, and the
/// prediction carried on in `prev`.
fn baseline_position(
    prev: &mut Option<State>,
    model: &NonlinearEuler,
    u_applied: f64,
    z: &Vector2<f64>,
    screen: &mut Screen,
) -> Option<f64> {
    let prior = prev
        .map(|x| model.step(&x, u_applied))
        .filter(|p| p.iter().all(|v| v.is_finite()));
    let pos = screen.check(z, prior.as_ref())[0];
    if pos.is_finite() {
        let vel = if z[1].is_finite() {
            z[1]
        } else {
            prior.map_or(0.0, |p| p[1])
        };
        *prev = Some(State::new(pos, vel, 0.0));
        Some(pos)
    } else {
        *prev = prior;
        None
    }
}

/// PID's or SPC's sample: its law on the position used, or without one the
/// last command held. No model, so no disturbance estimate.
fn baseline_sample(
    pos: Option<f64>,
    vel: f64,
    last: &ControllerOutputs,
    law: impl FnOnce(f64) -> f64,
) -> Sampled {
    let (control, correction, xhat, k) = match pos {
        Some(pos) => (
            ControlOutput {
                u: law(pos),
                s: 0.0,
            },
            Correction::Applied,
            State::new(pos, vel, 0.0),
            State::zeros(),
        ),
        None => hold(last),
    };
    Sampled {
        control,
        correction,
        xhat,
        k,
        surface: None,
    }
}

/// A sample without a measurement to act on: the last command held.
pub(super) fn hold(last: &ControllerOutputs) -> (ControlOutput, Correction, State, State) {
    (
        ControlOutput { u: last.u, s: 0.0 },
        Correction::MissingMeasurement,
        last.xhat,
        State::zeros(),
    )
}
