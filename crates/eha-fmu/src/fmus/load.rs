//! EhaLoad.fmu: a mechanical load for the plant's load port
//! (models::mechanical_load): the actuator's position and velocity in,
//! the force the load applies to the actuator out, connected to the
//! plant's f_ext. The generic FMI layer serves it as it serves the other
//! two: this adapter and its variable table are all it takes.

use super::value_references;
use super::{bool_of, check_params, check_step_work, decode, encode, int_of, real_of, Signal};
use crate::fmi::{Causality, Model, StepError, VarType, Variability};
use crate::models::mechanical_load::{LoadConfig, LoadState, MechanicalLoad};
use crate::params::{ParamTable, ParamValue};
use serde::{Deserialize, Serialize};

const SIGNALS: &[Signal] = &[
    Signal {
        name: "x_pos",
        vr: 1,
        ty: VarType::Real,
        causality: Causality::Input,
        variability: Variability::Continuous,
        unit: "m",
        description: "Actuator position (connect the plant's x_pos)",
    },
    Signal {
        name: "x_vel",
        vr: 2,
        ty: VarType::Real,
        causality: Causality::Input,
        variability: Variability::Continuous,
        unit: "m/s",
        description: "Actuator velocity (connect the plant's x_vel); the rod is taken to move at it over the step",
    },
    Signal {
        name: "f_ext",
        vr: 10,
        ty: VarType::Real,
        causality: Causality::Output,
        variability: Variability::Continuous,
        unit: "N",
        description: "Force of the load on the actuator, -(k_c (x - y) + c_c (v - y')), at the end of the step (connect to the plant's f_ext)",
    },
    Signal {
        name: "y_pos",
        vr: 11,
        ty: VarType::Real,
        causality: Causality::Output,
        variability: Variability::Continuous,
        unit: "m",
        description: "Load position y",
    },
    Signal {
        name: "y_vel",
        vr: 12,
        ty: VarType::Real,
        causality: Causality::Output,
        variability: Variability::Continuous,
        unit: "m/s",
        description: "Load velocity y'",
    },
];

fmu_model! {
    model: EhaLoad,
    config: LoadConfig,
    references: value_references::LOAD,
    identifier: "EhaLoad",
    description: "Mechanical load for the EHA's load port: a mass on a compliant coupling to the rod, with a ground spring and damper and an external force; position and velocity in, the force on the actuator out",
}

const X_POS: usize = LAYOUT.slot_of("x_pos");
const X_VEL: usize = LAYOUT.slot_of("x_vel");
const F_EXT: usize = LAYOUT.slot_of("f_ext");
const Y_POS: usize = LAYOUT.slot_of("y_pos");
const Y_VEL: usize = LAYOUT.slot_of("y_vel");

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct EhaLoad {
    cfg: LoadConfig,
    io: [f64; N_SIGNALS],
    load: Option<(MechanicalLoad, LoadState)>,
}

impl Default for EhaLoad {
    fn default() -> EhaLoad {
        let mut m = EhaLoad {
            cfg: LoadConfig::default(),
            io: [0.0; N_SIGNALS],
            load: None,
        };
        m.refresh_outputs();
        m
    }
}

impl EhaLoad {
    /// f_ext, y, y' of the state; before initialization the load at rest
    /// at y0 with the rod at its inputs.
    fn refresh_outputs(&mut self) {
        let (f, y, w) = match &self.load {
            Some((_, s)) => (self.io[F_EXT], s.y, s.w),
            None => {
                let s = LoadState {
                    y: self.cfg.y0,
                    w: 0.0,
                };
                let f = self
                    .cfg
                    .build()
                    .map_or(0.0, |l| l.reaction(&s, self.io[X_POS], self.io[X_VEL]));
                (f, s.y, s.w)
            }
        };
        (self.io[F_EXT], self.io[Y_POS], self.io[Y_VEL]) = (f, y, w);
    }

    fn set_param(&mut self, vr: u32, value: ParamValue) -> Result<(), String> {
        let i = param(vr).ok_or_else(|| format!("value reference {vr} is not a parameter"))?;
        let before = self.cfg.clone();
        self.cfg.set(i, value).map_err(|e| e.to_string())?;
        if let Some((l, _)) = &mut self.load {
            // The tunable parameter is the constant force F_0.
            match self.cfg.build() {
                Ok(new) => *l = new,
                Err(e) => {
                    self.cfg = before;
                    return Err(e.to_string());
                }
            }
        }
        self.refresh_outputs();
        Ok(())
    }
}

impl Model for EhaLoad {
    fn get_real(&self, vr: u32) -> f64 {
        match LAYOUT.slot(vr) {
            Some(i) => self.io[i],
            None => param(vr).map_or(f64::NAN, |i| real_of(self.cfg.get(i))),
        }
    }

    fn get_integer(&self, vr: u32) -> i32 {
        param(vr).map_or(0, |i| int_of(self.cfg.get(i)))
    }

    fn get_boolean(&self, vr: u32) -> bool {
        param(vr).is_some_and(|i| bool_of(self.cfg.get(i)))
    }

    fn set_real(&mut self, vr: u32, value: f64) -> Result<(), String> {
        if let Some(i) = LAYOUT.input(vr) {
            if !value.is_finite() {
                let name = LAYOUT.name(i);
                return Err(format!("input '{name}' = {value}: inputs must be finite"));
            }
            self.io[i] = value;
            if self.load.is_none() {
                self.refresh_outputs();
            }
            return Ok(());
        }
        self.set_param(vr, ParamValue::Real(value))
    }

    fn set_integer(&mut self, vr: u32, value: i32) -> Result<(), String> {
        self.set_param(vr, ParamValue::Integer(value))
    }

    fn set_boolean(&mut self, vr: u32, value: bool) -> Result<(), String> {
        self.set_param(vr, ParamValue::Boolean(value))
    }

    fn exit_initialization(&mut self, _start_time: f64) -> Result<(), String> {
        let l = self.cfg.build().map_err(|e| e.to_string())?;
        let s = LoadState {
            y: self.cfg.y0,
            w: 0.0,
        };
        self.io[F_EXT] = l.reaction(&s, self.io[X_POS], self.io[X_VEL]);
        self.load = Some((l, s));
        self.refresh_outputs();
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<(), StepError> {
        let Some((l, s)) = &mut self.load else {
            return Err(StepError::Error("not initialized".into()));
        };
        check_step_work("load substeps", l.substeps(h), h / l.substeps(h), h)
            .map_err(StepError::Error)?;
        let before = *s;
        let f = l.advance(s, t, h, self.io[X_POS], self.io[X_VEL]);
        if !(f.is_finite() && s.y.is_finite() && s.w.is_finite() && f.abs() < 1e12) {
            *s = before;
            return Err(StepError::Discard(format!(
                "load state diverged after t = {t} (f_ext = {f:e}): shorten the communication step or max_step"
            )));
        }
        self.io[F_EXT] = f;
        self.refresh_outputs();
        Ok(())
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
        let mut m: EhaLoad = decode(bytes)?;
        check_params(&m.cfg)?;
        let invalid = |what: String| format!("the serialized model state is not valid: {what}");
        let built = m.cfg.build().map_err(|e| invalid(e.to_string()));
        if let Some((l, s)) = &m.load {
            if &built? != l {
                return Err(invalid("the load does not match its parameters".into()));
            }
            if !(s.y.is_finite() && s.w.is_finite()) {
                return Err(invalid(format!("load state {s:?} is not finite")));
            }
        }
        if !m.io.iter().all(|v| v.is_finite()) {
            return Err(invalid(format!("signals {:?} are not finite", m.io)));
        }
        m.refresh_outputs();
        *self = m;
        Ok(())
    }
}
