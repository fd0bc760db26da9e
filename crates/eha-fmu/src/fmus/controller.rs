//! EhaController.fmu: the integrated controller-filter (SPEC 5.1).
//!
//! One sample per Ts: doStep(t, h) executes every sample instant
//! start + n Ts in [t, t + h) with the inputs held as set before the call;
//! the outputs are those of the last executed sample (SPEC 5). Which
//! instants a step contains is decided by `sample_grid` (robust to masters
//! that add up their time).

use super::value_references;
use super::{
    bool_of, check_params, check_step_work, decode, encode, int_of, load, real_of, vr_of, Signal,
};
use crate::controller_filter::config::ControllerConfig;
use crate::controller_filter::supervision;
use crate::controller_filter::{ControllerFilter, ControllerInputs, StepFault};
use crate::fmi::{Causality, Model, StepError, VarType, Variability};
use crate::models::State;
use crate::params::{ParamTable, ParamValue};
use crate::sample_grid;
use serde::{Deserialize, Serialize};

const SIGNALS: &[Signal] = &[
    Signal {
        name: "z_pos",
        vr: 1,
        ty: VarType::Real,
        causality: Causality::Input,
        variability: Variability::Continuous,
        unit: "m",
        description: "Measured position",
    },
    Signal {
        name: "z_vel",
        vr: 2,
        ty: VarType::Real,
        causality: Causality::Input,
        variability: Variability::Continuous,
        unit: "m/s",
        description: "Measured velocity (used when velocity_source = 1)",
    },
    Signal {
        name: "xd_pos",
        vr: 3,
        ty: VarType::Real,
        causality: Causality::Input,
        variability: Variability::Continuous,
        unit: "m",
        description: "External reference position (reference = 0)",
    },
    Signal {
        name: "xd_vel",
        vr: 4,
        ty: VarType::Real,
        causality: Causality::Input,
        variability: Variability::Continuous,
        unit: "m/s",
        description: "External reference velocity (reference = 0)",
    },
    Signal {
        name: "xd_acc",
        vr: 5,
        ty: VarType::Real,
        causality: Causality::Input,
        variability: Variability::Continuous,
        unit: "m/s2",
        description: "External reference acceleration (reference = 0)",
    },
    Signal {
        name: "z_acc",
        vr: 6,
        ty: VarType::Real,
        causality: Causality::Input,
        variability: Variability::Continuous,
        unit: "m/s2",
        description: "Acceleration feedback (used by algorithm 7, full-state DSMC)",
    },
    Signal {
        name: "u_ext",
        vr: 7,
        ty: VarType::Real,
        causality: Causality::Input,
        variability: Variability::Continuous,
        unit: "rad/s",
        description: "Externally applied input (used when input_mode = 2)",
    },
    Signal {
        name: "z_pos_valid",
        vr: 8,
        ty: VarType::Boolean,
        causality: Causality::Input,
        variability: Variability::Discrete,
        unit: "",
        description: "z_pos is a measurement: false (a sensor dropout) makes the controller ignore z_pos, whatever its value (NaN included), and run on its prediction",
    },
    Signal {
        name: "z_vel_valid",
        vr: 9,
        ty: VarType::Boolean,
        causality: Causality::Input,
        variability: Variability::Discrete,
        unit: "",
        description: "z_vel is a measurement (as z_pos_valid)",
    },
    Signal {
        name: "u",
        vr: 10,
        ty: VarType::Real,
        causality: Causality::Output,
        variability: Variability::Discrete,
        unit: "rad/s",
        description: "Pump-speed command u_k",
    },
    Signal {
        name: "xhat_pos",
        vr: 11,
        ty: VarType::Real,
        causality: Causality::Output,
        variability: Variability::Discrete,
        unit: "m",
        description: "Estimated position x^_{k|k}",
    },
    Signal {
        name: "xhat_vel",
        vr: 12,
        ty: VarType::Real,
        causality: Causality::Output,
        variability: Variability::Discrete,
        unit: "m/s",
        description: "Estimated velocity x^_{k|k}",
    },
    Signal {
        name: "xhat_acc",
        vr: 13,
        ty: VarType::Real,
        causality: Causality::Output,
        variability: Variability::Discrete,
        unit: "m/s2",
        description: "Estimated acceleration x^_{k|k}",
    },
    Signal {
        name: "ref_pos",
        vr: 14,
        ty: VarType::Real,
        causality: Causality::Output,
        variability: Variability::Discrete,
        unit: "m",
        description: "Reference position in use x_{d,k}",
    },
    Signal {
        name: "ref_vel",
        vr: 15,
        ty: VarType::Real,
        causality: Causality::Output,
        variability: Variability::Discrete,
        unit: "m/s",
        description: "Reference velocity in use",
    },
    Signal {
        name: "ref_acc",
        vr: 16,
        ty: VarType::Real,
        causality: Causality::Output,
        variability: Variability::Discrete,
        unit: "m/s2",
        description: "Reference acceleration in use",
    },
    Signal {
        name: "s",
        vr: 17,
        ty: VarType::Real,
        causality: Causality::Output,
        variability: Variability::Discrete,
        unit: "",
        description: "Switching function S_k = C (x_d - x^)",
    },
    Signal {
        name: "k_pos",
        vr: 18,
        ty: VarType::Real,
        causality: Causality::Output,
        variability: Variability::Discrete,
        unit: "m",
        description: "Filter correction K_k, position",
    },
    Signal {
        name: "k_vel",
        vr: 19,
        ty: VarType::Real,
        causality: Causality::Output,
        variability: Variability::Discrete,
        unit: "m/s",
        description: "Filter correction K_k, velocity",
    },
    Signal {
        name: "k_acc",
        vr: 20,
        ty: VarType::Real,
        causality: Causality::Output,
        variability: Variability::Discrete,
        unit: "m/s2",
        description: "Filter correction K_k, acceleration",
    },
    Signal {
        name: "input_delay_est",
        vr: 21,
        ty: VarType::Real,
        causality: Causality::Output,
        variability: Variability::Discrete,
        unit: "",
        description: "Input delay in use, samples between u_k and the plant applying it (input_delay = -1: estimated online; 0 Gauss-Seidel, 1 Jacobi master)",
    },
    Signal {
        name: "fault",
        vr: 22,
        ty: VarType::Integer,
        causality: Causality::Output,
        variability: Variability::Discrete,
        unit: "",
        description: "Fault status of the last sample, a bit mask (0: healthy): 1 position missing, 2 velocity missing, 4 position rejected, 8 velocity rejected, 16 coasting on the prediction, 32 frozen sensor, 64 safe state (pump speed ramped to zero), 128 saturated at u_max, 256 slew-rate limited; changes are logged in category logFaults",
    },
    Signal {
        name: "fault_rejected",
        vr: 23,
        ty: VarType::Integer,
        causality: Causality::Output,
        variability: Variability::Discrete,
        unit: "",
        description: "Samples so far in which a measurement the algorithm reads was rejected by the screening",
    },
    Signal {
        name: "fault_missing",
        vr: 24,
        ty: VarType::Integer,
        causality: Causality::Output,
        variability: Variability::Discrete,
        unit: "",
        description: "Samples so far in which a measurement the algorithm reads was missing (z_*_valid false)",
    },
];

fmu_model! {
    model: EhaController,
    config: ControllerConfig,
    references: value_references::CONTROLLER,
    identifier: "EhaController",
    description: "Sliding-mode controller-filters for an electrohydraulic actuator: SMCF, SSMCF and baselines (EKF, PID, SPC)",
}

// Positions in `io`.
const Z_POS: usize = LAYOUT.slot_of("z_pos");
const Z_VEL: usize = LAYOUT.slot_of("z_vel");
const XD: [usize; 3] = [
    LAYOUT.slot_of("xd_pos"),
    LAYOUT.slot_of("xd_vel"),
    LAYOUT.slot_of("xd_acc"),
];
const Z_ACC: usize = LAYOUT.slot_of("z_acc");
const U_EXT: usize = LAYOUT.slot_of("u_ext");
const U: usize = LAYOUT.slot_of("u");
const XHAT: [usize; 3] = [
    LAYOUT.slot_of("xhat_pos"),
    LAYOUT.slot_of("xhat_vel"),
    LAYOUT.slot_of("xhat_acc"),
];
const REF: [usize; 3] = [
    LAYOUT.slot_of("ref_pos"),
    LAYOUT.slot_of("ref_vel"),
    LAYOUT.slot_of("ref_acc"),
];
const S: usize = LAYOUT.slot_of("s");
const K: [usize; 3] = [
    LAYOUT.slot_of("k_pos"),
    LAYOUT.slot_of("k_vel"),
    LAYOUT.slot_of("k_acc"),
];
const DELAY_EST: usize = LAYOUT.slot_of("input_delay_est");
/// The measurements, which may be anything while marked invalid, in the
/// order of their valid flags.
const MEASURED: [usize; 2] = [Z_POS, Z_VEL];
// The scalar rows.
const VALID: [u32; 2] = [vr_of(SIGNALS, "z_pos_valid"), vr_of(SIGNALS, "z_vel_valid")];
const FAULT: u32 = vr_of(SIGNALS, "fault");
const FAULT_REJECTED: u32 = vr_of(SIGNALS, "fault_rejected");
const FAULT_MISSING: u32 = vr_of(SIGNALS, "fault_missing");

/// The counters as Integer outputs (saturating at i32::MAX).
fn count(n: u64) -> i32 {
    i32::try_from(n).unwrap_or(i32::MAX)
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct EhaController {
    cfg: ControllerConfig,
    /// The inputs as set and the outputs of the last executed sample
    /// (`Model::signals`: the layer's per-step Get and Set use it directly).
    /// The outputs are a copy of the core's, refreshed by `refresh_outputs`
    /// after every change of the core or of the initial estimate.
    io: [f64; N_SIGNALS],
    /// z_pos_valid, z_vel_valid as set.
    valid: [bool; 2],
    core: Option<ControllerFilter>,
    start_time: f64,
}

impl Default for EhaController {
    fn default() -> EhaController {
        let mut m = EhaController {
            cfg: ControllerConfig::default(),
            io: [0.0; N_SIGNALS],
            valid: [true; 2],
            core: None,
            start_time: 0.0,
        };
        m.refresh_outputs();
        m
    }
}

impl EhaController {
    /// The outputs from the core's last sample; before
    /// ExitInitializationMode, u = 0 and the initial estimate.
    fn refresh_outputs(&mut self) {
        let io = &mut self.io;
        match &self.core {
            Some(core) => {
                // Written by the core's step just before: value by value (`load`).
                let o = core.outputs();
                io[U] = load(&o.u);
                for (slots, v) in [(XHAT, &o.xhat), (REF, &o.xd), (K, &o.k)] {
                    io[slots[0]] = load(&v.x);
                    io[slots[1]] = load(&v.y);
                    io[slots[2]] = load(&v.z);
                }
                io[S] = load(&o.s);
                io[DELAY_EST] = core.input_delay() as f64;
            }
            None => {
                io[U] = 0.0;
                for i in 0..3 {
                    (io[XHAT[i]], io[REF[i]], io[K[i]]) = (self.cfg.xhat0[i], 0.0, 0.0);
                }
                io[S] = 0.0;
                io[DELAY_EST] = self.cfg.input_delay.max(0) as f64;
            }
        }
    }

    fn set_param(&mut self, vr: u32, value: ParamValue) -> Result<(), String> {
        let i = param(vr).ok_or_else(|| format!("value reference {vr} is not a parameter"))?;
        let before = self.cfg.clone();
        self.cfg.set(i, value).map_err(|e| e.to_string())?;
        // A tunable parameter set between steps takes effect at the next sample.
        if let Some(core) = &mut self.core {
            if let Err(e) = core.retune(&self.cfg) {
                self.cfg = before;
                return Err(e.to_string());
            }
        }
        // Before initialization the initial estimate is an output.
        self.refresh_outputs();
        Ok(())
    }
}

#[cold]
fn not_initialized() -> StepError {
    StepError::Error("not initialized".into())
}

#[cold]
fn invalid_measurement(i: usize, v: f64) -> StepError {
    let name = LAYOUT.name(i);
    StepError::Error(format!(
        "input '{name}' = {v}: a measurement must be finite while {name}_valid is true (set {name}_valid = false for a missing measurement)"
    ))
}

#[cold]
fn diverged(msg: &str) -> StepError {
    StepError::Discard(format!("controller diverged: {msg}"))
}

impl Model for EhaController {
    fn get_real(&self, vr: u32) -> f64 {
        match LAYOUT.slot(vr) {
            Some(i) => self.io[i],
            None => param(vr).map_or(f64::NAN, |i| real_of(self.cfg.get(i))),
        }
    }

    fn get_integer(&self, vr: u32) -> i32 {
        let core = self.core.as_ref();
        match vr {
            FAULT => core.map_or(0, |c| c.outputs().fault),
            FAULT_REJECTED => core.map_or(0, |c| count(c.rejected_measurements())),
            FAULT_MISSING => core.map_or(0, |c| count(c.missing_measurements())),
            _ => param(vr).map_or(0, |i| int_of(self.cfg.get(i))),
        }
    }

    fn get_boolean(&self, vr: u32) -> bool {
        match VALID.iter().position(|&v| v == vr) {
            Some(i) => self.valid[i],
            None => param(vr).is_some_and(|i| bool_of(self.cfg.get(i))),
        }
    }

    fn set_real(&mut self, vr: u32, value: f64) -> Result<(), String> {
        let Some(i) = LAYOUT.input(vr) else {
            return self.set_param(vr, ParamValue::Real(value));
        };
        // A measurement may be anything while its valid flag is false;
        // whether it is (the flag may be set after it), doStep checks.
        if !MEASURED.contains(&i) && !value.is_finite() {
            return Err(format!(
                "input '{}' = {value}: inputs must be finite",
                LAYOUT.name(i)
            ));
        }
        self.io[i] = value;
        Ok(())
    }

    fn set_integer(&mut self, vr: u32, value: i32) -> Result<(), String> {
        self.set_param(vr, ParamValue::Integer(value))
    }

    fn set_boolean(&mut self, vr: u32, value: bool) -> Result<(), String> {
        if let Some(i) = VALID.iter().position(|&v| v == vr) {
            self.valid[i] = value;
            return Ok(());
        }
        self.set_param(vr, ParamValue::Boolean(value))
    }

    fn exit_initialization(&mut self, start_time: f64) -> Result<(), String> {
        let core = ControllerFilter::new(&self.cfg).map_err(|e| e.to_string())?;
        self.core = Some(core);
        self.start_time = start_time;
        self.refresh_outputs();
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<(), StepError> {
        let Some(core) = &mut self.core else {
            return Err(not_initialized());
        };
        let (ts, start) = (self.cfg.ts, self.start_time);
        let end = t + h;
        // Sample n lies at start + n Ts; every sample before t + h is due
        // (those in [t, t + h), and none earlier is ever left pending).
        // Membership by the nearest grid instant with a tolerance that
        // scales with |t| and Ts (sample_grid: masters that accumulate
        // t += h drift by ~1e-12 s at t = 8 s), so n Ts ~ t + h stays out
        // of this step and n Ts ~ t stays in it. (A plain comparison for
        // the larger magnitude: t and h are finite here.)
        let scale = if end.abs() > start.abs() {
            end.abs()
        } else {
            start.abs()
        };
        let done = core.samples();
        let due = sample_grid::count_before_near(end - start, ts, scale, done);
        if due <= done {
            // No sample in this step: the outputs hold.
            return Ok(());
        }
        check_step_work("samples", (due - done) as f64, ts, h).map_err(StepError::Error)?;
        // Set by the master just before: value by value (`load`). A
        // measurement marked invalid is not one (NaN: the core's "missing").
        let io = &self.io;
        let measured = |m: usize| {
            let (i, v) = (MEASURED[m], load(&io[MEASURED[m]]));
            match (self.valid[m], v.is_finite()) {
                (true, true) => Ok(v),
                (false, _) => Ok(f64::NAN),
                (true, false) => Err(invalid_measurement(i, v)),
            }
        };
        let inputs = ControllerInputs {
            z_pos: measured(0)?,
            z_vel: measured(1)?,
            z_acc: load(&io[Z_ACC]),
            xd: State::new(load(&io[XD[0]]), load(&io[XD[1]]), load(&io[XD[2]])),
            u_ext: load(&io[U_EXT]),
        };
        core.set_samples_per_step(due - done);
        let mut result = Ok(());
        for _ in done..due {
            if let Err(StepFault::Diverged(msg)) = core.step_with(&inputs) {
                result = Err(diverged(&msg));
                break;
            }
        }
        self.refresh_outputs();
        result
    }

    fn signals(&self) -> &[f64] {
        &self.io
    }

    fn signals_mut(&mut self) -> &mut [f64] {
        &mut self.io
    }

    fn clone_box(&self) -> Box<dyn Model> {
        Box::new(self.clone())
    }

    fn serialize(&self, out: &mut Vec<u8>) -> Result<(), String> {
        encode(self, out)
    }

    fn deserialize(&mut self, bytes: &[u8]) -> Result<(), String> {
        let mut m: EhaController = decode(bytes)?;
        // The checksum guards against accidents only: every field is
        // checked as if it came from anywhere. Parameters as Set* stores
        // them; an initialized controller rebuilt from them, adopting only
        // its checked dynamic state (ControllerFilter::restored).
        check_params(&m.cfg)?;
        if let Some(core) = m.core.take() {
            m.core = Some(
                ControllerFilter::restored(&m.cfg, &core)
                    .map_err(|e| format!("the serialized model state is not valid: {e}"))?,
            );
        }
        let measurement_may_be_missing = |i: usize| {
            MEASURED
                .iter()
                .position(|&s| s == i)
                .is_some_and(|k| !m.valid[k])
        };
        if let Some((i, name)) = LAYOUT
            .inputs()
            .find(|&(i, _)| !m.io[i].is_finite() && !measurement_may_be_missing(i))
        {
            return Err(format!(
                "the serialized model state is not valid: input '{name}' = {:?} is not finite",
                m.io[i]
            ));
        }
        // The outputs are the core's, whatever the bytes said.
        m.refresh_outputs();
        if !m.start_time.is_finite() {
            return Err(format!(
                "the serialized model state is not valid: start time {:?} is not finite",
                m.start_time
            ));
        }
        *self = m;
        Ok(())
    }

    /// The core's build and retune warnings (e.g. the seed's SMC pair on
    /// the stability edge); the layer logs them with fmi2Warning.
    fn take_warnings(&mut self) -> Vec<String> {
        self.core
            .as_mut()
            .map_or_else(Vec::new, ControllerFilter::take_warnings)
    }

    /// A change of the online input-delay estimate (logEvents).
    fn take_notice(&mut self) -> Option<String> {
        self.core
            .as_mut()
            .and_then(ControllerFilter::take_delay_notice)
    }

    /// A change of the fault status (logFaults), formatted only when wanted.
    fn take_fault_notice(&mut self, wanted: bool) -> Option<String> {
        let core = self.core.as_mut()?;
        let (old, new) = core.take_fault_change()?;
        wanted.then(|| {
            format!(
                "fault status {old} -> {new} at sample {} ({}); {} rejected and {} missing samples so far",
                core.samples(),
                supervision::describe(new),
                core.rejected_measurements(),
                core.missing_measurements()
            )
        })
    }
}
