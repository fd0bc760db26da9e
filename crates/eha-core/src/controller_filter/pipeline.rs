//! What the controller-filter asks of an algorithm: one sample of its
//! filter and law, retuning, and adopting a restored state. Each algorithm
//! is one file implementing `Pipeline` (smcf.rs: SMCF and SMC + KF;
//! ssmcf.rs: SSMCF and DSMC + EKF; full_state.rs: the full-state DSMC;
//! baseline.rs: PID and SPC), registered once in mod.rs's `algorithms!`.
//! Everything around the pipeline (reference, velocity source, input
//! delay, disturbance estimate, friction compensation, screening,
//! actuator limits, input mode) is the controller-filter's, the same for
//! every algorithm.

use crate::prelude::*;

use super::config::ControllerConfig;
use super::delay::InputHistory;
use super::supervision::Screen;
use super::ControllerOutputs;
use crate::control::ControlOutput;
use crate::estimators::Correction;
use crate::models::linear::LinearEuler;
use crate::models::nonlinear::NonlinearEuler;
use crate::models::State;
use crate::params::ConfigError;
use nalgebra::Vector2;

/// What one sample gives every pipeline; each reads what its algorithm uses.
pub struct SampleInputs<'a> {
    /// The first sample (k = 0): no prediction before it.
    pub first: bool,
    /// Position and velocity measurement (the velocity as
    /// `velocity_source` gives it), NaN where missing.
    pub z: Vector2<f64>,
    /// Acceleration feedback (the full-state DSMC's).
    pub z_acc: f64,
    /// The input the plant applied over the last sample, u_{k-1-d}.
    pub u_applied: f64,
    /// The law's commands so far, newest first, and the delay d in use.
    pub history: &'a InputHistory,
    pub d: usize,
    /// x_{d,k}, which PID and SPC track.
    pub xd: State,
    /// The reference d samples ahead and one after, which the
    /// model-based laws act on.
    pub xd_law: State,
    pub xd_law_next: State,
    /// The controller's linear and nonlinear models.
    pub linear: &'a LinearEuler,
    pub model: &'a NonlinearEuler,
    /// The previous sample's outputs (what a baseline holds without a
    /// measurement).
    pub last: &'a ControllerOutputs,
}

/// The controller-filter's state a pipeline may use and update.
pub struct Shared<'a> {
    /// The measurement screening (supervision.rs).
    pub screen: &'a mut Screen,
    /// The first step of the last sample's prediction over the delay with
    /// its d (delay.rs), for the nonlinear pipelines' next prior.
    pub next_prior: &'a mut Option<(usize, State)>,
    /// The last measured state used (the full-state DSMC's model residual,
    /// the baselines' screening prior).
    pub x_meas_prev: &'a mut Option<State>,
}

/// What one sample of a pipeline produced.
pub struct Sampled {
    pub control: ControlOutput,
    pub correction: Correction,
    /// The state estimate x^_{k|k} (or the state used).
    pub xhat: State,
    /// The filter's correction K_k.
    pub k: State,
    /// What the disturbance estimate (estimators/disturbance.rs) reads:
    /// the correction seen through the surface, C K_k, and what one unit
    /// of input does to S, C G (Ts C b^ for the nonlinear laws); None for
    /// a pipeline without a model (no estimate).
    pub surface: Option<(f64, f64)>,
}

pub trait Pipeline {
    /// One sample of the algorithm's steps (its file lists them).
    fn sample(&mut self, inputs: &SampleInputs, shared: &mut Shared) -> Sampled;

    /// Apply the tunable gains of `cfg`; on error nothing changes.
    fn retune(
        &mut self,
        cfg: &ControllerConfig,
        warnings: &mut Vec<String>,
    ) -> Result<(), ConfigError>;

    /// Take the dynamic state of `from` (an FMU state's), each field checked
    /// (crate::restore); the designs stay the ones the parameters built.
    fn adopt(&mut self, from: &Self) -> Result<(), String>;

    /// The command was limited by `excess` with tracking error `e`: a law
    /// that integrates stops pushing further into the limit.
    fn anti_windup(&mut self, _e: f64, _excess: f64) {}
}
