//! EhaPlant.fmu: the simulated electrohydraulic actuator (SPEC 5.1).
//! doStep(t, h) integrates [t, t + h) with u held; sensors are sampled and
//! process noise enters at the sample instants start + n Ts (models::plant),
//! decided from the communication points by `sample_grid`.

use super::value_references;
use super::{
    bool_of, check_params, check_step_work, decode, encode, int_of, real_of, vr_of, Signal,
};
use crate::fmi::{Causality, Model, StepError, VarType, Variability};
use crate::models::plant::{Integration, Plant};
use crate::models::plant_config::PlantConfig;
use crate::params::{ParamTable, ParamValue};
use serde::{Deserialize, Serialize};

const SIGNALS: &[Signal] = &[
    Signal {
        name: "u",
        vr: 1,
        ty: VarType::Real,
        causality: Causality::Input,
        variability: Variability::Continuous,
        unit: "rad/s",
        description: "Pump-speed command",
    },
    Signal {
        name: "x_pos",
        vr: 10,
        ty: VarType::Real,
        causality: Causality::Output,
        variability: Variability::Continuous,
        unit: "m",
        description: "True position",
    },
    Signal {
        name: "x_vel",
        vr: 11,
        ty: VarType::Real,
        causality: Causality::Output,
        variability: Variability::Continuous,
        unit: "m/s",
        description: "True velocity",
    },
    Signal {
        name: "x_acc",
        vr: 12,
        ty: VarType::Real,
        causality: Causality::Output,
        variability: Variability::Continuous,
        unit: "m/s2",
        description: "True acceleration",
    },
    Signal {
        name: "z_pos",
        vr: 13,
        ty: VarType::Real,
        causality: Causality::Output,
        variability: Variability::Discrete,
        unit: "m",
        description: "Measured position (noise, encoder quantisation), held between samples",
    },
    Signal {
        name: "z_vel",
        vr: 14,
        ty: VarType::Real,
        causality: Causality::Output,
        variability: Variability::Discrete,
        unit: "m/s",
        description: "Measured velocity (noise), held between samples",
    },
    Signal {
        name: "z_pos_valid",
        vr: 15,
        ty: VarType::Boolean,
        causality: Causality::Output,
        variability: Variability::Discrete,
        unit: "",
        description: "z_pos is a measurement (false during an injected dropout, when z_pos is NaN); connect to the controller's z_pos_valid",
    },
    Signal {
        name: "z_vel_valid",
        vr: 16,
        ty: VarType::Boolean,
        causality: Causality::Output,
        variability: Variability::Discrete,
        unit: "",
        description: "z_vel is a measurement (as z_pos_valid)",
    },
    Signal {
        name: "f_ext",
        vr: 2,
        ty: VarType::Real,
        causality: Causality::Input,
        variability: Variability::Continuous,
        unit: "N",
        description: "External force on the load, positive in +x, held over the step (physical model only: a non-zero f_ext on model 1 or 2 is refused at doStep); the test load load_* is added to it",
    },
    Signal {
        name: "dp",
        vr: 17,
        ty: VarType::Real,
        causality: Causality::Output,
        variability: Variability::Continuous,
        unit: "Pa",
        description: "Chamber pressure difference dP (physical model's state; 0 for models 1 and 2, which have no pressure state)",
    },
    Signal {
        name: "f_hyd",
        vr: 18,
        ty: VarType::Real,
        causality: Causality::Output,
        variability: Variability::Continuous,
        unit: "N",
        description: "Hydraulic force A dP on the load (0 for models 1 and 2, as dp)",
    },
];

fmu_model! {
    model: EhaPlant,
    config: PlantConfig,
    references: value_references::PLANT,
    identifier: "EhaPlant",
    description: "Electrohydraulic actuator: linear, nonlinear reduced or physical model with noise, encoder quantisation, pump saturation, injectable sensor faults (dropout, freeze, spike, bias, noise burst) and a load port (external force in, pressure and hydraulic force out, stroke end stops)",
}

// Positions in `io`.
const U: usize = LAYOUT.slot_of("u");
const F_EXT: usize = LAYOUT.slot_of("f_ext");
const X: [usize; 3] = [
    LAYOUT.slot_of("x_pos"),
    LAYOUT.slot_of("x_vel"),
    LAYOUT.slot_of("x_acc"),
];
const Z: [usize; 2] = [LAYOUT.slot_of("z_pos"), LAYOUT.slot_of("z_vel")];
const DP: usize = LAYOUT.slot_of("dp");
const F_HYD: usize = LAYOUT.slot_of("f_hyd");
// The scalar rows.
const Z_VALID: [u32; 2] = [vr_of(SIGNALS, "z_pos_valid"), vr_of(SIGNALS, "z_vel_valid")];

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct EhaPlant {
    cfg: PlantConfig,
    /// u as set and the outputs at the plant's time (`Model::signals`: the
    /// layer's per-step Get and Set use it directly). The outputs are a
    /// copy of the plant's, refreshed by `refresh_outputs` after every
    /// change of the plant or of the initial state.
    io: [f64; N_SIGNALS],
    plant: Option<Plant>,
    start_time: f64,
}

impl Default for EhaPlant {
    fn default() -> EhaPlant {
        let mut m = EhaPlant {
            cfg: PlantConfig::default(),
            io: [0.0; N_SIGNALS],
            plant: None,
            start_time: 0.0,
        };
        m.refresh_outputs();
        m
    }
}

impl EhaPlant {
    /// True state and held measurement; before ExitInitializationMode the
    /// initial state, measured exactly.
    fn refresh_outputs(&mut self) {
        let (out, load) = match &self.plant {
            Some(p) => {
                let (x, z) = (p.true_state(), p.measurement());
                (
                    [x[0], x[1], x[2], z[0], z[1]],
                    [p.pressure(), p.hydraulic_force()],
                )
            }
            None => {
                // The initial pressure the physical model starts from,
                // dP = (M a0 + F(v0)) / A (PhysicalEha::internal).
                let x0 = &self.cfg.x0;
                let load = match self.cfg.build() {
                    Ok(spec) if spec.kind == crate::models::plant::PlantKind::Physical => {
                        let s = spec.physical.internal(&nalgebra::Vector3::from(*x0));
                        [s[2], spec.physical.area * s[2]]
                    }
                    _ => [0.0, 0.0],
                };
                ([x0[0], x0[1], x0[2], x0[0], x0[1]], load)
            }
        };
        let io = &mut self.io;
        for (slot, v) in X.into_iter().chain(Z).zip(out) {
            io[slot] = v;
        }
        (io[DP], io[F_HYD]) = (load[0], load[1]);
    }

    fn set_param(&mut self, vr: u32, value: ParamValue) -> Result<(), String> {
        let i = param(vr).ok_or_else(|| format!("value reference {vr} is not a parameter"))?;
        let before = self.cfg.clone();
        self.cfg.set(i, value).map_err(|e| e.to_string())?;
        if let Some(p) = &mut self.plant {
            // The only tunable plant parameter is u_max.
            match self.cfg.build() {
                Ok(spec) => p.set_u_max(spec.u_max),
                Err(e) => {
                    self.cfg = before;
                    return Err(e.to_string());
                }
            }
        }
        // Before initialization the initial state is an output.
        self.refresh_outputs();
        Ok(())
    }
}

impl Model for EhaPlant {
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
        match Z_VALID.iter().position(|&v| v == vr) {
            Some(i) => self.plant.as_ref().is_none_or(|p| p.measurement_valid()[i]),
            None => param(vr).is_some_and(|i| bool_of(self.cfg.get(i))),
        }
    }

    fn set_real(&mut self, vr: u32, value: f64) -> Result<(), String> {
        if let Some(i) = LAYOUT.input(vr) {
            if !value.is_finite() {
                return Err(format!(
                    "input '{}' = {value}: inputs must be finite",
                    LAYOUT.name(i)
                ));
            }
            self.io[i] = value;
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

    fn exit_initialization(&mut self, start_time: f64) -> Result<(), String> {
        let spec = self.cfg.build().map_err(|e| e.to_string())?;
        self.plant = Some(Plant::starting_at(spec, start_time));
        self.start_time = start_time;
        self.refresh_outputs();
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<(), StepError> {
        let Some(p) = &mut self.plant else {
            return Err(StepError::Error("not initialized".into()));
        };
        let spec = p.spec();
        let dt = match spec.integration {
            Integration::Faithful => spec.ts / spec.substeps as f64,
            Integration::SeedEuler => spec.ts,
        };
        // The plant keeps its own clock; it disagrees with the layer's only
        // after a restored FMU state whose bytes were tampered with.
        let own = p.time() + self.start_time;
        let off = (own - t).abs();
        if off.is_nan() || off > 1e-6 * (t.abs() + h) {
            return Err(StepError::Error(format!(
                "the plant's own time {own:?} does not match the communication point {t:?}: the restored FMU state is not valid"
            )));
        }
        check_step_work("integration substeps", h / dt, dt, h).map_err(StepError::Error)?;
        // f_ext reaches the plant here (the layer may have written it into
        // `io` directly): a model without a force balance refuses it.
        p.set_external_force(self.io[F_EXT])
            .map_err(StepError::Error)?;
        // The step ends where the master says, t + h, not at the plant's
        // time + h: substep and sample instants are decided from the
        // communication point by sample_grid (Plant::advance_to), so a
        // master that accumulates t += h, or shortens its last step by
        // rounding, still reaches every sample exactly once.
        let scale = (t + h).abs().max(self.start_time.abs());
        let result = if p.advance_to(self.io[U], t + h - self.start_time, scale) {
            Ok(())
        } else {
            Err(StepError::Discard(format!(
                "plant state diverged (not finite, or |x| >= {:e}) after t = {}",
                crate::models::plant::DIVERGED,
                p.time()
            )))
        };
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
        let mut m: EhaPlant = decode(bytes)?;
        check_params(&m.cfg)?;
        // The checksum guards against accidents only: every field is
        // checked as if it came from anywhere. The parameters must build a
        // plant (fmi2ExitInitializationMode's check), the plant must be
        // the one they build, and its own fields must be reachable
        // (Plant::restored, which rebuilds the derived ones).
        let invalid = |what: String| format!("the serialized model state is not valid: {what}");
        let spec = m.cfg.build().map_err(|e| invalid(e.to_string()));
        if let Some(p) = m.plant.take() {
            if &spec? != p.spec() {
                return Err(invalid("the plant does not match its parameters".into()));
            }
            m.plant = Some(p.restored().map_err(invalid)?);
        }
        if let Some((i, name)) = LAYOUT.inputs().find(|&(i, _)| !m.io[i].is_finite()) {
            return Err(invalid(format!(
                "input {name} = {:?} is not finite",
                m.io[i]
            )));
        }
        // The outputs are the plant's, whatever the bytes said.
        m.refresh_outputs();
        if !m.start_time.is_finite() {
            return Err(invalid(format!(
                "start time {:?} is not finite",
                m.start_time
            )));
        }
        *self = m;
        Ok(())
    }
}
