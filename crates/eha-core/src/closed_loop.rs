//! The closed loop of SPEC 5, one sample at a time: at t_k the plant's held
//! measurement z_k goes to the controller, which executes sample k and
//! outputs u_k; the plant integrates [t_k, t_k+1) with u_k held
//! (Gauss-Seidel) or with u_{k-1} held (Jacobi: both units step from the
//! values available at t_k, so the plant sees the command one sample late).
//!
//! The native runner (eha_fmu::simulation::closed_loop, which adds the
//! scenario, an external reference and the trace) and the Cortex-M runner
//! of the golden traces (crates/eha-mcu) both step this loop; an FMU
//! co-simulation in the same order matches it to the last bit.

use crate::prelude::*;

use crate::controller_filter::{ControllerFilter, ControllerInputs, ControllerOutputs, StepFault};
use crate::models::plant::Plant;
use crate::models::State;
use serde::{Deserialize, Serialize};

/// Master algorithm of the co-simulation (SPEC 5).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum MasterOrder {
    /// plant outputs -> controller doStep -> controller outputs -> plant
    /// doStep: the plant integrates [t_k, t_k+1) with u_k (the seed's loop).
    #[default]
    GaussSeidel,
    /// Both units step from the values available at t_k: the plant
    /// integrates [t_k, t_k+1) with u_{k-1}, a one-sample delay (u_{-1} is
    /// the controller's output before its first sample, 0).
    Jacobi,
}

impl MasterOrder {
    pub fn parse(name: &str) -> Result<MasterOrder, String> {
        match name {
            "gauss-seidel" => Ok(MasterOrder::GaussSeidel),
            "jacobi" => Ok(MasterOrder::Jacobi),
            other => Err(format!(
                "master '{other}' is not \"gauss-seidel\" or \"jacobi\""
            )),
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            MasterOrder::GaussSeidel => "gauss-seidel",
            MasterOrder::Jacobi => "jacobi",
        }
    }
}

/// The trace's columns: row k holds the plant outputs at t_k and the
/// controller outputs of sample k; `u_applied` is what the plant applied.
pub const COLUMNS: [&str; 20] = [
    "time",
    "u",
    "x_pos",
    "x_vel",
    "x_acc",
    "z_pos",
    "z_vel",
    "xhat_pos",
    "xhat_vel",
    "xhat_acc",
    "ref_pos",
    "ref_vel",
    "ref_acc",
    "s",
    "k_pos",
    "k_vel",
    "k_acc",
    "u_applied",
    "sample",
    "fault",
];

/// The wiring of SPEC 5: plant z_pos, z_vel -> controller z_pos, z_vel, and
/// the plant's acceleration x_acc -> z_acc (read only by the full-state DSMC).
pub fn inputs_of(plant: &Plant) -> ControllerInputs {
    let z = plant.measurement();
    ControllerInputs {
        z_pos: z[0],
        z_vel: z[1],
        z_acc: plant.true_state()[2],
        ..ControllerInputs::default()
    }
}

/// What one sample of the loop produced.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// The plant's true state and held measurement at t_k.
    pub x: State,
    pub z: [f64; 2],
    /// The controller's outputs of sample k.
    pub out: ControllerOutputs,
    /// The command the plant applied over [t_k, t_k+1).
    pub u_applied: f64,
}

impl Sample {
    /// Row k of the trace (COLUMNS).
    pub fn row(&self, k: usize, ts: f64) -> [f64; 20] {
        let (x, z, o) = (&self.x, &self.z, &self.out);
        [
            k as f64 * ts, // drift-free sample times
            o.u,
            x[0],
            x[1],
            x[2],
            z[0],
            z[1],
            o.xhat[0],
            o.xhat[1],
            o.xhat[2],
            o.xd[0],
            o.xd[1],
            o.xd[2],
            o.s,
            o.k[0],
            o.k[1],
            o.k[2],
            self.u_applied,
            k as f64,
            f64::from(o.fault),
        ]
    }
}

/// Why a sample could not be completed.
#[derive(Clone, Debug, PartialEq)]
pub enum LoopFault {
    Controller(StepFault),
    /// The plant's state is no longer finite.
    Plant,
}

impl core::fmt::Display for LoopFault {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            LoopFault::Controller(e) => write!(f, "{e:?}"),
            LoopFault::Plant => f.write_str("plant state is no longer finite"),
        }
    }
}

/// The two halves of a loop, built and validated.
#[derive(Clone, Debug, PartialEq)]
pub struct Loop {
    pub controller: ControllerFilter,
    pub plant: Plant,
    pub ts: f64,
    pub master: MasterOrder,
    /// Jacobi: the controller output of the previous sample, which the plant
    /// integrates next (initially the controller's output before its first
    /// sample, as an FMU reports it after initialisation).
    u_held: f64,
}

impl Loop {
    pub fn new(controller: ControllerFilter, plant: Plant, ts: f64, master: MasterOrder) -> Loop {
        let u_held = controller.outputs().u;
        Loop {
            controller,
            plant,
            ts,
            master,
            u_held,
        }
    }

    /// The controller's inputs at this sample (SPEC 5 wiring).
    #[inline]
    pub fn inputs(&self) -> ControllerInputs {
        inputs_of(&self.plant)
    }

    /// The command the plant integrates over the next sample, given the
    /// controller's new output u_k (SPEC 5 master orders).
    #[inline]
    fn plant_input(&mut self, u: f64) -> f64 {
        match self.master {
            MasterOrder::GaussSeidel => u,
            MasterOrder::Jacobi => core::mem::replace(&mut self.u_held, u),
        }
    }

    /// One closed-loop sample with the controller reading `inputs`.
    #[inline]
    pub fn sample(&mut self, inputs: &ControllerInputs) -> Result<Sample, LoopFault> {
        let x = self.plant.true_state();
        let z = self.plant.measurement();
        let out = *self
            .controller
            .step_with(inputs)
            .map_err(LoopFault::Controller)?;
        let u = self.plant_input(out.u);
        if !self.plant.advance(u, self.ts) {
            return Err(LoopFault::Plant);
        }
        Ok(Sample {
            x,
            z,
            out,
            u_applied: self.plant.applied_input(),
        })
    }
}
