//! Integrated controller-filters: one sample of the controller is
//! `ControllerFilter::step`. Algorithms (SPEC 5.1), each one file
//! implementing `pipeline::Pipeline`:
//! 1 SMCF and 3 SMC + Kalman filter (smcf.rs), 2 SSMCF and 4 DSMC + EKF
//! (ssmcf.rs), 5 PID and 6 SPC (baseline.rs), 7 DSMC on the measured full
//! state, B's simulations (full_state.rs). This file is what every
//! algorithm shares around its pipeline.

use crate::prelude::*;

pub mod baseline;
pub mod config;
pub mod delay;
pub mod design;
pub mod full_state;
pub mod pipeline;
pub mod smcf;
pub mod ssmcf;
pub mod supervision;

use crate::control::friction::ReversalCompensation;
use crate::control::pid::Pid;
use crate::control::spc::Spc;
use crate::control::ControlOutput;
use crate::estimators::disturbance::InputDisturbance;
use crate::estimators::ekf::Ekf;
use crate::estimators::svsf::Svsf;
use crate::estimators::vsf::Vsf;
use crate::estimators::Correction;
use crate::models::linear::LinearEuler;
use crate::models::noise::Prng;
use crate::models::nonlinear::NonlinearEuler;
use crate::models::{DiscreteModel, State};
use crate::params::ConfigError;
use crate::reference::{extrapolate_ahead, Reference, ReferenceKind};
use config::ControllerConfig;
use delay::{BankModel, DelayBank, InputHistory, MAX_DELAY};
use design::{check, linear_model, nonlinear_model};
use full_state::FullStateDsmc;
use nalgebra::Vector2;
use pipeline::{Pipeline, SampleInputs, Shared};
use serde::{Deserialize, Serialize};
use smcf::Smcf;
use ssmcf::Ssmcf;
use supervision::{Actuator, Screen, Supervisor};

/// The algorithms, each a `Pipeline`: the one list an algorithm is added
/// to (besides its file and its number in `build_pipeline`). Defines the
/// enum the controller-filter keeps its pipeline in (inline, no Box: the
/// per-step path allocates nothing) and its dispatch (a match, so each
/// pipeline's step is inlined as before).
macro_rules! algorithms {
    ($($(#[$doc:meta])* $variant:ident($ty:ty),)*) => {
        #[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
        enum Algorithm {
            $($(#[$doc])* $variant($ty),)*
        }

        impl Algorithm {
            #[inline]
            fn sample(&mut self, inputs: &SampleInputs, shared: &mut Shared) -> pipeline::Sampled {
                match self {
                    $(Algorithm::$variant(p) => Pipeline::sample(p, inputs, shared),)*
                }
            }

            fn retune(
                &mut self,
                cfg: &ControllerConfig,
                warnings: &mut Vec<String>,
            ) -> Result<(), ConfigError> {
                match self {
                    $(Algorithm::$variant(p) => Pipeline::retune(p, cfg, warnings),)*
                }
            }

            fn anti_windup(&mut self, e: f64, excess: f64) {
                match self {
                    $(Algorithm::$variant(p) => Pipeline::anti_windup(p, e, excess),)*
                }
            }

            /// `from`'s dynamic state, if it is the algorithm `algorithm`
            /// built (`self`'s).
            fn adopt(&mut self, from: &Algorithm, algorithm: i32) -> Result<(), String> {
                match (self, from) {
                    $((Algorithm::$variant(a), Algorithm::$variant(b)) => Pipeline::adopt(a, b),)*
                    #[allow(unreachable_patterns)]
                    _ => Err(format!("the controller is not the one algorithm = {algorithm} builds")),
                }
            }
        }
    };
}

algorithms! {
    Smcf(Smcf<Vsf>),
    Ssmcf(Ssmcf<Svsf<NonlinearEuler>>),
    SmcKf(Smcf<Ekf<LinearEuler, 1>>),
    DsmcEkf(Ssmcf<Ekf<NonlinearEuler, 2>>),
    Pid(Pid),
    Spc(Spc),
    /// B's simulations: Misawa's DSMC on the measured full state.
    DsmcFullState(FullStateDsmc),
}

/// The pipeline of `cfg.algorithm`, its parameters validated.
fn build_pipeline(
    cfg: &ControllerConfig,
    linear: LinearEuler,
    model: NonlinearEuler,
    xhat0: State,
    warnings: &mut Vec<String>,
) -> Result<Algorithm, ConfigError> {
    Ok(match cfg.algorithm {
        1 => Algorithm::Smcf(smcf::with_vsf(cfg, linear, xhat0, warnings)?),
        2 => Algorithm::Ssmcf(ssmcf::with_svsf(cfg, model, xhat0)?),
        3 => Algorithm::SmcKf(smcf::with_kalman_filter(cfg, linear, xhat0, warnings)?),
        4 => Algorithm::DsmcEkf(ssmcf::with_ekf(cfg, model, xhat0)?),
        5 => Algorithm::Pid(baseline::pid(cfg)?),
        6 => Algorithm::Spc(baseline::spc(cfg)?),
        7 => Algorithm::DsmcFullState(full_state::build(cfg, model)?),
        a => return Err(ConfigError::new("algorithm", format!("{a} is not 1..7"))),
    })
}

/// The input delay d the pipeline compensates (delay.rs). The bank is kept
/// inline (no Box: the per-step path allocates nothing, and the pipelines
/// are larger still).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[allow(clippy::large_enum_variant)]
enum Delay {
    /// Set by the user (`input_delay` >= 0), or 0 for the baselines
    /// without a model (PID, SPC), which have nothing to predict with.
    Fixed(usize),
    /// `input_delay` = -1: estimated online.
    Estimated(DelayBank),
}

impl Delay {
    #[inline]
    fn current(&self) -> usize {
        match self {
            Delay::Fixed(d) => *d,
            Delay::Estimated(b) => b.current(),
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum VelocitySource {
    /// (z1_k - z1_{k-1}) / Ts + Ts x3^_{k-1|k-1}: the backward difference,
    /// carried from k-1 to k by the model's velocity row.
    None,
    Measured,
    /// Velocity of the filter model run open loop with the same u (E Fig. 1).
    ModelReference,
}

/// What the controller reads at one sample (SPEC 5.1 inputs).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ControllerInputs {
    pub z_pos: f64,
    pub z_vel: f64,
    /// Acceleration feedback, read only by algorithm 7 (full state).
    pub z_acc: f64,
    /// x_{d,k} for an external reference.
    pub xd: State,
    /// The input applied with `InputMode::External`.
    pub u_ext: f64,
}

/// Where u_k comes from. The estimator always runs on the applied u.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum InputMode {
    ControlLaw,
    /// Uniform in +-amplitude, a new value every `hold` samples (C, D's
    /// random input), from its own seeded generator.
    Random {
        amplitude: f64,
        hold: u64,
        rng: Prng,
        value: f64,
    },
    External,
}

/// What one sample produced (SPEC 5.1 outputs).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ControllerOutputs {
    pub u: f64,
    pub xhat: State,
    pub xd: State,
    pub s: f64,
    pub k: State,
    /// The fault status of the sample (supervision.rs `bits`; 0 healthy).
    pub fault: i32,
}

#[derive(Clone, Debug, PartialEq)]
pub enum StepFault {
    /// u or the estimate stopped being finite; the previous outputs are kept.
    Diverged(String),
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ControllerFilter {
    pipeline: Algorithm,
    reference: Option<Reference>,
    velocity_source: VelocitySource,
    model: NonlinearEuler,
    /// The linear pipelines' model (algorithms 1, 3), for their prediction
    /// over the input delay.
    linear: LinearEuler,
    model_ref: State,
    input: InputMode,
    /// Robustness additions beyond the seed (both off when their gain is 0).
    dob: InputDisturbance,
    friction: ReversalCompensation,
    /// Algorithm 7: the last measured state, for its model residual.
    x_meas_prev: Option<State>,
    ts: f64,
    xhat0: State,
    k: u64,
    /// The inputs the controller's model and filter run on, newest first:
    /// the law's commands (before the disturbance and friction
    /// compensation). With no delay the filter predicts from the newest.
    history: InputHistory,
    /// The disturbance estimates the same inputs carried (d^, newest first).
    dob_history: InputHistory,
    delay: Delay,
    /// A change of the estimated delay not yet reported (old, new).
    delay_change: Option<(usize, usize)>,
    /// The first step of the last sample's prediction over the delay,
    /// F(x^_{k|k}, u_{k-d}), with that d: the next sample's prior when d
    /// stays (delay.rs). Not part of the state (rebuilt after a restore).
    #[serde(skip)]
    next_prior: Option<(usize, State)>,
    /// The master's last communication step executed more than one sample
    /// (the FMU adapter tells; never in the native loop), see `delay_in_use`.
    long_steps: bool,
    /// The last position measurement used (NaN when the last sample's was
    /// not), for the backward-difference velocity.
    z_pos_prev: f64,
    /// Measurement screening, fault status and actuator limits (supervision.rs).
    screen: Screen,
    supervisor: Supervisor,
    actuator: Actuator,
    out: ControllerOutputs,
    warnings: Vec<String>,
}

/// The input delay the pipeline compensates (delay.rs): the user's, or the
/// online estimate (which starts at d = 1, delay.rs `START`).
fn input_delay(cfg: &ControllerConfig) -> Result<Delay, ConfigError> {
    check(
        "input_delay",
        (-1..=MAX_DELAY as i32).contains(&cfg.input_delay),
        format!(
            "{} is not -1 (estimate online) or 0..{MAX_DELAY} samples",
            cfg.input_delay
        ),
    )?;
    let model_based = !matches!(cfg.algorithm, 5 | 6);
    if !model_based {
        check(
            "input_delay",
            cfg.input_delay <= 0,
            format!(
                "{}: PID and SPC (algorithm {}) have no model to predict over a delay; leave input_delay at -1 or 0",
                cfg.input_delay, cfg.algorithm
            ),
        )?;
        return Ok(Delay::Fixed(0));
    }
    if cfg.input_delay >= 0 {
        return Ok(Delay::Fixed(cfg.input_delay as usize));
    }
    // Algorithm 7 has no filter whose innovations could tell the delays
    // apart, and its law on the raw measured state is hurt most by a
    // compensation the loop does not need (measured at its defaults under
    // Gauss-Seidel: 5.5e-4 m with d = 1 against 1.1e-5 m with d = 0 on the
    // reduced plant; under Jacobi d = 0 costs 6.2e-5 against 2.3e-5 m):
    // its default is d = 0, the seed's loop.
    if cfg.algorithm == 7 {
        return Ok(Delay::Fixed(0));
    }
    // The bank's model is the linear part of the pipeline's own model; it
    // reads the channels the pipeline's filter reads.
    let (model, channels) = match cfg.algorithm {
        1 | 3 => {
            let [a2, a3, b] = cfg.lin;
            (BankModel::new(cfg.ts, a2, a3, b), 1)
        }
        a => {
            let m = nonlinear_model(cfg)?;
            let velocity = a == 7 || cfg.velocity_source == 1;
            (
                BankModel::new(cfg.ts, m.a2, m.a3, m.b),
                if velocity { 2 } else { 1 },
            )
        }
    };
    Ok(Delay::Estimated(DelayBank::new(model, channels)))
}

/// The robustness additions' parameters (dob_gain, friction_comp): -1
/// (their start value) is the algorithm's own default (config.rs), any
/// other value is used as given.
fn robust_params(cfg: &ControllerConfig) -> Result<(), ConfigError> {
    check(
        "dob_gain",
        cfg.dob_gain == -1.0 || (0.0..=1.0).contains(&cfg.dob_gain),
        format!(
            "{} must be in [0, 1] (0: off) or -1 (the algorithm's default)",
            cfg.dob_gain
        ),
    )?;
    check(
        "friction_comp",
        cfg.friction_comp == -1.0 || cfg.friction_comp >= 0.0,
        format!(
            "{} must be >= 0 (0: off) or -1 (the algorithm's default)",
            cfg.friction_comp
        ),
    )?;
    check(
        "friction_comp_samples",
        (1..=1000).contains(&cfg.friction_comp_samples),
        format!("{} is not in 1..1000", cfg.friction_comp_samples),
    )
}

fn reference(cfg: &ControllerConfig) -> Result<Option<Reference>, ConfigError> {
    let (a, p) = (cfg.ref_amplitude, cfg.ref_period);
    let kind = match cfg.reference {
        0 => return Ok(None),
        1 => {
            check(
                "ref_period",
                p >= 4.0 * cfg.ts,
                format!("{p} s must be at least 4 Ts"),
            )?;
            ReferenceKind::Periodic {
                amplitude: a,
                period: p,
            }
        }
        2 => {
            check(
                "ref_period",
                p >= 2.0 * cfg.ts,
                format!("{p} s must be at least 2 Ts (Nyquist)"),
            )?;
            ReferenceKind::Sine {
                amplitude: a,
                period: p,
            }
        }
        3 => {
            check(
                "ref_period",
                p >= 2.0 * cfg.ts,
                format!("{p} s must be at least 2 Ts"),
            )?;
            ReferenceKind::QuasiStep {
                amplitude: a,
                rise: p,
            }
        }
        4 => ReferenceKind::Constant { value: a },
        r => return Err(ConfigError::new("reference", format!("{r} is not 0..4"))),
    };
    Ok(Some(Reference::new(kind, cfg.ts)))
}

/// The actuator and fault-handling parameters (supervision.rs).
fn supervision_params(cfg: &ControllerConfig) -> Result<(), ConfigError> {
    check(
        "u_max",
        cfg.u_max > 0.0 && cfg.u_max < 1e12,
        format!("{} rad/s must be > 0", cfg.u_max),
    )?;
    check(
        "u_slew",
        cfg.u_slew >= 0.0 && cfg.u_slew < 1e15,
        format!("{} rad/s2 must be >= 0 (0: no limit)", cfg.u_slew),
    )?;
    check(
        "screen_gate",
        cfg.screen_gate == 0.0 || cfg.screen_gate == -1.0 || (3.0..=1e6).contains(&cfg.screen_gate),
        format!(
            "{} must be 0 (off), -1 (the algorithm's default) or in [3, 1e6]: below 3 RMS a gate rejects healthy samples",
            cfg.screen_gate
        ),
    )?;
    check(
        "coast_max",
        cfg.coast_max >= cfg.ts && cfg.coast_max <= 1e6,
        format!("{} s must be at least Ts", cfg.coast_max),
    )
}

/// The measurement channels each algorithm reads: the position, and the
/// velocity for the filters on two channels and the full-state DSMC.
fn channels(algorithm: i32) -> usize {
    match algorithm {
        2 | 4 | 7 => 2,
        _ => 1,
    }
}

impl ControllerFilter {
    /// Validate every parameter the chosen algorithm uses and build it.
    pub fn new(cfg: &ControllerConfig) -> Result<ControllerFilter, ConfigError> {
        check(
            "Ts",
            cfg.ts > 0.0 && cfg.ts <= 1.0,
            format!("{} s must be in (0, 1]", cfg.ts),
        )?;
        let ts = cfg.ts;
        let xhat0 = State::from(cfg.xhat0);
        let mut warnings = Vec::new();
        let linear = linear_model(cfg);
        let model = NonlinearEuler {
            model: nonlinear_model(cfg)?,
            ts,
        };
        let velocity_source = match cfg.velocity_source {
            0 => VelocitySource::None,
            1 => VelocitySource::Measured,
            2 => VelocitySource::ModelReference,
            v => {
                return Err(ConfigError::new(
                    "velocity_source",
                    format!("{v} is not 0, 1 or 2"),
                ))
            }
        };
        let pipeline = build_pipeline(cfg, linear, model, xhat0, &mut warnings)?;
        if cfg.velocity_source == 2 && model.model.a3 < 0.0 && matches!(cfg.algorithm, 2 | 4) {
            warnings.push("velocity_source = 2: the model reference runs the internal model open loop, which is unstable for a3 < 0 (SPEC 4); expect it to diverge".into());
        }
        if cfg.algorithm == 2 && cfg.gain_feedforward == 1 {
            warnings.push("gain_feedforward = 1 with the SVSF: K_k in place of K_{k+1} made the SSMCF loop diverge on the default scenario (measured with `eha run`); 0 is the measured default".into());
        }
        let input = match cfg.input_mode {
            0 => InputMode::ControlLaw,
            1 => {
                check(
                    "input_amplitude",
                    cfg.input_amplitude >= 0.0,
                    format!("{} must be >= 0", cfg.input_amplitude),
                )?;
                check(
                    "input_hold",
                    cfg.input_hold >= cfg.ts * (1.0 - 1e-9),
                    format!("{} s must be at least Ts", cfg.input_hold),
                )?;
                check("input_seed", cfg.input_seed >= 0, "must be >= 0")?;
                let hold = libm::round(cfg.input_hold / cfg.ts).max(1.0) as u64;
                InputMode::Random {
                    amplitude: cfg.input_amplitude,
                    hold,
                    rng: Prng::new(cfg.input_seed as u64),
                    value: 0.0,
                }
            }
            2 => InputMode::External,
            m => {
                return Err(ConfigError::new(
                    "input_mode",
                    format!("{m} is not 0, 1 or 2"),
                ))
            }
        };
        let reference = reference(cfg)?;
        robust_params(cfg)?;
        supervision_params(cfg)?;
        let delay = input_delay(cfg)?;
        let friction = ReversalCompensation::new(
            cfg.friction_comp_in_use(),
            cfg.friction_comp_samples as u32,
            model.model.b,
            ts,
        );
        let xd = reference.as_ref().map_or(State::zeros(), |r| r.current());
        let out = ControllerOutputs {
            u: 0.0,
            xhat: xhat0,
            xd,
            s: 0.0,
            k: State::zeros(),
            fault: 0,
        };
        let coast_max = libm::round(cfg.coast_max / ts).max(1.0) as u64;
        Ok(ControllerFilter {
            pipeline,
            reference,
            velocity_source,
            input,
            dob: InputDisturbance::new(cfg.dob_gain_in_use()),
            friction,
            x_meas_prev: None,
            model,
            linear,
            model_ref: xhat0,
            ts,
            xhat0,
            k: 0,
            history: InputHistory::default(),
            dob_history: InputHistory::default(),
            delay,
            delay_change: None,
            next_prior: None,
            long_steps: false,
            z_pos_prev: 0.0,
            screen: Screen::new(
                cfg.screen_gate_in_use(),
                channels(cfg.algorithm),
                velocity_source != VelocitySource::ModelReference,
            ),
            supervisor: Supervisor::new(coast_max),
            actuator: Actuator::new(cfg.u_max, cfg.u_slew, ts),
            out,
            warnings,
        })
    }

    /// Apply the tunable gains of `cfg` between steps (estimator and
    /// reference states are kept). On error nothing changes.
    pub fn retune(&mut self, cfg: &ControllerConfig) -> Result<(), ConfigError> {
        let mut warnings = Vec::new();
        robust_params(cfg)?;
        supervision_params(cfg)?;
        self.pipeline.retune(cfg, &mut warnings)?;
        self.dob.gain = cfg.dob_gain_in_use();
        (self.actuator.u_max, self.actuator.slew) = (cfg.u_max, cfg.u_slew);
        self.friction
            .retune(cfg.friction_comp_in_use(), cfg.friction_comp_samples as u32);
        self.warnings.extend(warnings);
        Ok(())
    }

    /// A controller-filter restored from serialized fields (an FMU state):
    /// built afresh from `cfg`, so every derived field (models, designs,
    /// gains, the chosen pipeline) is the one `cfg` gives, then adopting
    /// from `from` only the dynamic state, each field checked
    /// (crate::restore). `from` must be a pipeline of the algorithm `cfg`
    /// selects. Build warnings are not repeated (they were reported when
    /// the original was built).
    pub fn restored(cfg: &ControllerConfig, from: &ControllerFilter) -> Result<Self, String> {
        use crate::restore::finite;
        let mut c = ControllerFilter::new(cfg).map_err(|e| e.to_string())?;
        c.warnings.clear();
        c.pipeline.adopt(&from.pipeline, cfg.algorithm)?;
        // Sample counts stay below 2^53: exactly representable, and far
        // beyond any run (2.8e5 years of a 1 ms controller).
        const MAX_SAMPLES: u64 = 1 << 53;
        let (missing, rejected) = (from.supervisor.missing, from.supervisor.rejected);
        if from.k > MAX_SAMPLES || missing > from.k || rejected > from.k {
            return Err(format!(
                "sample count {} (missing measurements {missing}, rejected {rejected}) is out of range",
                from.k
            ));
        }
        c.k = from.k;
        c.screen.adopt(&from.screen)?;
        c.supervisor.adopt(&from.supervisor)?;
        c.actuator.adopt(&from.actuator)?;
        match (&mut c.reference, &from.reference) {
            (Some(a), Some(b)) => a.adopt(b)?,
            (None, None) => {}
            _ => return Err("the reference is not the one the parameters select".into()),
        }
        finite("model-reference state", from.model_ref.as_slice())?;
        c.model_ref = from.model_ref;
        match (&mut c.input, &from.input) {
            (InputMode::ControlLaw, InputMode::ControlLaw)
            | (InputMode::External, InputMode::External) => {}
            (
                InputMode::Random {
                    rng,
                    value,
                    amplitude,
                    ..
                },
                InputMode::Random {
                    rng: rng_from,
                    value: value_from,
                    ..
                },
            ) => {
                if !rng_from.is_valid() {
                    return Err("the random input's generator state is all zero".into());
                }
                if !(value_from.abs() <= *amplitude) {
                    return Err(format!(
                        "random input {value_from:?} is outside +-{amplitude:?}"
                    ));
                }
                *rng = rng_from.clone();
                *value = *value_from;
            }
            _ => return Err("the input mode is not the one the parameters select".into()),
        }
        c.dob.adopt(&from.dob)?;
        c.friction.adopt(&from.friction)?;
        if let Some(x) = &from.x_meas_prev {
            finite("previous measured state", x.as_slice())?;
        }
        c.x_meas_prev = from.x_meas_prev;
        c.history.adopt(&from.history)?;
        c.dob_history.adopt(&from.dob_history)?;
        match (&mut c.delay, &from.delay) {
            (Delay::Fixed(_), Delay::Fixed(_)) => {}
            (Delay::Estimated(a), Delay::Estimated(b)) => a.adopt(b)?,
            _ => return Err("the input delay is not the kind the parameters select".into()),
        }
        c.delay_change = None;
        c.long_steps = from.long_steps;
        if from.z_pos_prev.is_infinite() {
            return Err("the previous position measurement is infinite".into());
        }
        c.z_pos_prev = from.z_pos_prev;
        // The outputs the controller reads back (u_{k-1}, x^_{k-1}) must be
        // finite; S_k is an output only and may be +-inf, as a step with a
        // far-off reference or huge C legitimately produces.
        let o = &from.out;
        finite("output u", &[o.u])?;
        finite("output estimate", o.xhat.as_slice())?;
        finite("output reference", o.xd.as_slice())?;
        finite("output correction", o.k.as_slice())?;
        c.out = *o;
        Ok(c)
    }

    /// Warnings collected while building or retuning (drained).
    pub fn take_warnings(&mut self) -> Vec<String> {
        core::mem::take(&mut self.warnings)
    }

    pub fn outputs(&self) -> &ControllerOutputs {
        &self.out
    }

    pub fn samples(&self) -> u64 {
        self.k
    }

    /// Samples in which a channel the algorithm reads was missing
    /// (z_*_valid false or not finite).
    pub fn missing_measurements(&self) -> u64 {
        self.supervisor.missing
    }

    /// Samples in which a channel was rejected by the screening.
    pub fn rejected_measurements(&self) -> u64 {
        self.supervisor.rejected
    }

    /// A change of the fault status since the last call (old, new).
    pub fn take_fault_change(&mut self) -> Option<(i32, i32)> {
        self.supervisor.take_change()
    }

    /// The input delay d in use (samples; delay.rs).
    pub fn input_delay(&self) -> usize {
        self.delay_in_use()
    }

    /// How many samples the master's communication steps execute (the
    /// FMU adapter calls this before each doStep's samples).
    pub fn set_samples_per_step(&mut self, n: u64) {
        self.long_steps = n > 1;
    }

    /// The estimated delay, or with communication steps of N > 1 samples
    /// d = 0, the seed's loop (docs/delay.md): the measurement is held over
    /// the N samples and the plant applies one command for all of them,
    /// the last, at once (Gauss-Seidel) or a step later (Jacobi), which no
    /// integer delay describes. Measured on the default loop through the
    /// FMUs, Gauss-Seidel / Jacobi: h = 2 Ts: d = 0 8.8e-5 / 8.0e-4 m, d = 1
    /// 2.9e-3 / 3.1e-3, d = 2 1.7e-4 / 2.0e-4; h = 3 Ts: d = 0 1.2e-4 /
    /// 1.4e-3, d = 2 3.3e-3 / 3.4e-3, d = 3 3.9e-3 / 3.8e-3: over both, d = 0
    /// has the smallest worst case (and is what the previous release did).
    /// A delay the user set is used as set.
    #[inline]
    fn delay_in_use(&self) -> usize {
        match &self.delay {
            Delay::Estimated(_) if self.long_steps => 0,
            d => d.current(),
        }
    }

    /// A change of the estimated delay since the last call, as a message
    /// for the log (allocates only when there is one).
    pub fn take_delay_notice(&mut self) -> Option<String> {
        self.delay_change.take().map(|(old, new)| {
            format!(
                "input delay estimate changed from {old} to {new} samples at sample {} (the plant applies u_k at sample k + {new}: {})",
                self.k,
                match new {
                    0 => "a Gauss-Seidel master, controller first",
                    1 => "a Jacobi master",
                    _ => "a master or target that delays the command further",
                }
            )
        })
    }

    pub fn uses_external_reference(&self) -> bool {
        self.reference.is_none()
    }

    /// One controller sample with measurement (z_pos, z_vel) and, for an
    /// external reference, x_{d,k}.
    pub fn step(
        &mut self,
        z_pos: f64,
        z_vel: f64,
        xd_external: &State,
    ) -> Result<&ControllerOutputs, StepFault> {
        self.step_with(&ControllerInputs {
            z_pos,
            z_vel,
            xd: *xd_external,
            ..ControllerInputs::default()
        })
    }

    /// One controller sample with every input. A channel that is missing
    /// (NaN) or that the screening rejects is not used: the filtered
    /// pipelines run its rows on their prediction, the full-state DSMC
    /// takes its model's prediction from the last state it used, and PID
    /// and SPC, which have no model, hold their last command (integrator
    /// frozen) while the position is out (supervision.rs).
    pub fn step_with(
        &mut self,
        inputs: &ControllerInputs,
    ) -> Result<&ControllerOutputs, StepFault> {
        let (z_pos, z_vel, xd_external) = (inputs.z_pos, inputs.z_vel, &inputs.xd);
        let first = self.k == 0;
        let ts = self.ts;
        // The delay d in use at this sample; the plant applied u_{k-1-d}
        // over the last sample (delay.rs).
        let d = self.delay_in_use();
        let u_applied = self.history.get(d);
        // x_{d,k} (reported, and what PID and SPC track) and the reference
        // d samples ahead, which the model-based laws act on.
        let (xd, (xd_law, xd_law_next)) = match &self.reference {
            Some(r) => (r.current(), r.ahead(d)),
            None => (*xd_external, extrapolate_ahead(xd_external, ts, d)),
        };
        if !first && self.velocity_source == VelocitySource::ModelReference {
            self.model_ref = self.model.step(&self.model_ref, u_applied);
        }
        let vel = match self.velocity_source {
            VelocitySource::Measured => z_vel,
            VelocitySource::ModelReference => self.model_ref[1],
            VelocitySource::None if first => self.xhat0[1],
            // NaN when either position was not used: no difference then.
            VelocitySource::None => (z_pos - self.z_pos_prev) / ts + ts * self.out.xhat[2],
        };
        let sampled = self.pipeline.sample(
            &SampleInputs {
                first,
                z: Vector2::new(z_pos, vel),
                z_acc: inputs.z_acc,
                u_applied,
                history: &self.history,
                d,
                xd,
                xd_law,
                xd_law_next,
                linear: &self.linear,
                model: &self.model,
                last: &self.out,
            },
            &mut Shared {
                screen: &mut self.screen,
                next_prior: &mut self.next_prior,
                x_meas_prev: &mut self.x_meas_prev,
            },
        );
        let (control, correction, xhat, k) =
            (sampled.control, sampled.correction, sampled.xhat, sampled.k);
        let safe = self.supervisor.observe(&self.screen);
        // Robustness additions (estimators/disturbance.rs,
        // control/friction.rs): what one unit of input does to S, and the
        // filter's correction seen through C.
        let surface = sampled.surface;
        let u_law = control.u;
        let control = match (&mut self.input, surface) {
            (InputMode::ControlLaw, Some((c_k, ts_cb))) => {
                self.dob.coast(self.screen.unaccepted() > 0);
                let dh = self.dob.update(c_k, ts_cb, self.dob_history.get(d));
                let ff = self.friction.update(xd_law_next[1]);
                ControlOutput {
                    u: u_law - dh + ff,
                    s: control.s,
                }
            }
            _ => control,
        };
        let control = match &mut self.input {
            InputMode::ControlLaw => control,
            InputMode::External => ControlOutput {
                u: inputs.u_ext,
                s: control.s,
            },
            InputMode::Random {
                amplitude,
                hold,
                rng,
                value,
            } => {
                if *hold == 0 || self.k.is_multiple_of(*hold) {
                    *value = *amplitude * (2.0 * rng.uniform() - 1.0);
                }
                ControlOutput {
                    u: *value,
                    s: control.s,
                }
            }
        };
        // Beyond 1e12 (rad/s, m, ...) nothing is physical: report, not hide.
        let sane = |v: f64| v.is_finite() && v.abs() < 1e12;
        if !sane(control.u) || !xhat.iter().all(|v| sane(*v)) {
            return Err(StepFault::Diverged(format!(
                "sample {}: u = {}, xhat = [{}, {}, {}]",
                self.k, control.u, xhat[0], xhat[1], xhat[2]
            )));
        }
        // The actuator's limits (and the safe state's ramp to zero).
        let (u, limits) = self.actuator.limit(control.u, safe);
        if u != control.u {
            // Anti-windup: PID integrates only what does not push further
            // into the limit; the model-based pipelines see the command sent
            // (below), so their disturbance estimate measures the plant,
            // not the saturation.
            if correction == Correction::Applied {
                self.pipeline.anti_windup(xd[0] - z_pos, control.u - u);
            }
        }
        let fault = self.supervisor.conclude(&self.screen, limits);
        self.out = ControllerOutputs {
            u,
            xhat,
            xd,
            s: control.s,
            k,
            fault,
        };
        // The delay estimate learns from this sample's measurements as used
        // and the inputs before u_k (delay.rs).
        let used = self.screen.used();
        // (A position-only pipeline's bank reads the position alone.)
        let vel_used = if self.screen.channels() == 2 {
            used[1]
        } else {
            vel
        };
        if let Delay::Estimated(bank) = &mut self.delay {
            if let Some(change) = bank.update([used[0], vel_used], &self.history) {
                self.delay_change = Some(change);
            }
        }
        // The filter and model run on the law's command (the compensation
        // cancels what the model does not contain); without a law, on u.
        // A limited command enters as the law's command that would have
        // given it: the compensation added to what was sent.
        self.history.push(match self.input {
            InputMode::ControlLaw if u == control.u => u_law,
            InputMode::ControlLaw => u + (u_law - control.u),
            _ => u,
        });
        self.dob_history.push(self.dob.value());
        self.z_pos_prev = used[0];
        if let Some(r) = &mut self.reference {
            r.advance();
        }
        self.k += 1;
        Ok(&self.out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::{ParamTable, ParamValue};
    use crate::surface;
    use nalgebra::Matrix3;

    #[test]
    fn defaults_build_and_names_are_unique() {
        ControllerFilter::new(&ControllerConfig::default()).unwrap();
        let specs = ControllerConfig::specs();
        for (i, a) in specs.iter().enumerate() {
            assert!(
                specs[i + 1..].iter().all(|b| b.name != a.name),
                "{}",
                a.name
            );
        }
    }

    fn refused(edit: impl Fn(&mut ControllerConfig)) -> &'static str {
        let mut c = ControllerConfig::default();
        edit(&mut c);
        ControllerFilter::new(&c).unwrap_err().param
    }

    #[test]
    fn bad_parameters_are_refused_by_name() {
        assert_eq!(refused(|c| c.ts = 0.0), "Ts");
        assert_eq!(refused(|c| c.beta = 0.9), "beta");
        assert_eq!(refused(|c| c.mu = 1.0), "mu");
        assert_eq!(refused(|c| c.svsf_psi[1] = 0.0), "svsf_psi_vel");
        assert_eq!(refused(|c| c.svsf_gamma[0] = 1.0), "svsf_gamma_pos");
        assert_eq!(
            refused(|c| {
                c.surface = 0;
                c.c = [1.0, 1.0, 0.0]
            }),
            "c_acc"
        );
        assert_eq!(refused(|c| c.dsmc_kc = 1.0), "dsmc_kc");
        assert_eq!(refused(|c| c.algorithm = 9), "algorithm");
        assert_eq!(refused(|c| c.reference = 9), "reference");
        assert_eq!(
            refused(|c| {
                c.algorithm = 1;
                c.smc_psi_c = 0.0
            }),
            "smc_psi_c"
        );
        assert_eq!(
            refused(|c| {
                c.algorithm = 1;
                c.surface = 0;
                c.c = [1.0, 1.0, 0.0]
            }),
            "c_acc"
        );
        assert_eq!(
            refused(|c| {
                c.algorithm = 1;
                c.smc_kc = 30.0
            }),
            "smc_kc"
        );
        assert_eq!(
            refused(|c| {
                c.algorithm = 5;
                c.pid[3] = 0.0
            }),
            "pid_filter_hz"
        );
        let mut c = ControllerConfig::default();
        assert!(c
            .set_by_name("beta", ParamValue::Real(f64::INFINITY))
            .is_err());
    }

    #[test]
    fn the_default_surface_slides_stably_and_the_dsmc_layer_contracts() {
        // B(20)-(35): the sliding dynamics Phi11 - Phi12 F of the default LQ
        // surface lie inside the unit circle.
        let c = ControllerConfig::default();
        let d = surface::design(c.ts, &Matrix3::from_diagonal(&c.q.into())).unwrap();
        for (re, im) in d.sliding_eigenvalues {
            assert!((re * re + im * im).sqrt() < 1.0, "{re} + {im}i");
        }
        // E(26): Kc >= Sigma + 2 eps. With beta = 1 the inside-layer factor
        // of S_{k+1} = S_k - r Ts Kc sat(S_k / phi), phi = Ts (Sigma + eps),
        // for a plant whose input gain is r times the model's, is
        // 1 - r Kc / (Sigma + eps): it contracts for 0 < r < 2 (Sigma + eps) / Kc.
        // That covers the reduced box (b x 0.8 .. 1.2) and the physical
        // box's low side (x 0.36); above r = 1.97 (the physical box reaches
        // x 2.7) S chatters inside +-r Ts Kc instead, which the measured
        // corner runs (tests/robust_goal.rs) keep below the goal.
        assert!(c.dsmc_kc >= c.phi_sigma + 2.0 * c.phi_eps);
        let r_max = 2.0 * (c.phi_sigma + c.phi_eps) / c.dsmc_kc;
        assert!(r_max > 1.2, "{r_max}");
        for r in [0.36, 0.8, 1.0, 1.2] {
            let factor = 1.0 - r * c.dsmc_kc / (c.phi_sigma + c.phi_eps);
            assert!(factor.abs() < 1.0, "gain x {r}: factor {factor}");
        }
    }

    #[test]
    fn the_default_disturbance_estimate_contracts_over_the_physical_box() {
        // estimators/disturbance.rs: on a plant whose input gain is r times
        // the model's, the estimate's error contracts by 1 - g r per
        // sample. The physical box's extreme corner has r = 2.7 (SPEC 5.2
        // box, b = A beta_e Dp / (V0 M)): every algorithm's default g keeps
        // |1 - g r| < 1 from r = 0.36 to 2.7.
        for algorithm in 1..=7 {
            let g = ControllerConfig {
                algorithm,
                ..ControllerConfig::default()
            }
            .dob_gain_in_use();
            for r in [0.36, 1.0, 2.7] {
                assert!(
                    (1.0 - g * r).abs() < 1.0 || g == 0.0,
                    "algorithm {algorithm}: g {g}, r {r}"
                );
            }
        }
    }

    #[test]
    fn the_seed_smc_pair_is_kept_with_a_warning() {
        let c = ControllerConfig {
            algorithm: 1,
            smc_kc: 10.0,
            smc_psi_c: 5.0,
            ..ControllerConfig::default()
        };
        let mut f = ControllerFilter::new(&c).unwrap();
        assert!(f.take_warnings()[0].contains("stability edge"));
    }

    #[test]
    fn every_algorithm_steps_without_allocating_panicking_or_nan() {
        for a in 1..=7 {
            let c = ControllerConfig {
                algorithm: a,
                ..ControllerConfig::default()
            };
            let mut f = ControllerFilter::new(&c).unwrap();
            for k in 0..100 {
                let z = 1e-5 * k as f64;
                let out = f.step(z, 1e-3, &State::zeros()).unwrap();
                assert!(out.u.is_finite());
            }
            // NaN measurement: predict only, counted.
            f.step(f64::NAN, f64::NAN, &State::zeros()).unwrap();
            assert_eq!(f.missing_measurements(), 1, "algorithm {a}");
        }
    }
}
