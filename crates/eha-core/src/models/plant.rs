//! A simulated EHA as a user's rig would see it: one of the three models,
//! integrated faithfully or by the seed's Euler map, with bounded process
//! noise, a sampled and quantised position encoder, a velocity sensor and
//! pump-speed saturation.
//!
//! Timing (SPEC 5): the plant runs on a grid of `substeps` RK4 steps per
//! sample period Ts. At every sample instant t_k it adds process noise and
//! samples its sensors; the measurement is held until the next instant. Its
//! true state is available at any time. `advance(u, h)` integrates over
//! [t, t + h) with u held; any h > 0 works, and a run split into pieces that
//! fall on the substep grid is bit-identical to an unsplit one.

use crate::prelude::*;

use super::linear::LinearEha;
use super::load_profile::LoadProfile;
use super::noise::{quantise, NoiseKind, Prng};
use super::nonlinear::NonlinearEha;
use super::physical::PhysicalEha;
use super::sensor_faults::{FaultState, SensorFaults};
use super::State;
use crate::sample_grid;
use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

/// A state component beyond this (m, m/s, m/s^2 or Pa) is no actuator
/// motion but a diverged simulation: `advance` refuses it.
pub const DIVERGED: f64 = 1e9;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum PlantKind {
    Linear = 1,
    NonlinearReduced = 2,
    Physical = 3,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Integration {
    /// Exact ZOH (linear) or RK4 substeps (nonlinear, physical).
    Faithful = 1,
    /// The seed's forward-Euler map at Ts (reproduces the seed exactly).
    SeedEuler = 2,
}

/// Everything a plant needs, already validated.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlantSpec {
    pub kind: PlantKind,
    pub integration: Integration,
    pub ts: f64,
    pub substeps: u32,
    pub linear: LinearEha,
    pub nonlinear: NonlinearEha,
    pub physical: PhysicalEha,
    pub process_noise: NoiseKind,
    /// Per-sample process-noise bounds W_max on (x, v, a).
    pub w_max: [f64; 3],
    pub measurement_noise: NoiseKind,
    /// Sensor noise bounds (position m, velocity m/s).
    pub v_max: [f64; 2],
    /// Encoder resolution, m (0 = none).
    pub quantum: f64,
    /// Pump speed limit |u| <= u_max.
    pub u_max: f64,
    pub x0: [f64; 3],
    pub seed: u64,
    /// Injected sensor faults (sensor_faults.rs; none by default).
    pub faults: SensorFaults,
    /// Built-in test load added to the f_ext input (load_profile.rs; none
    /// by default; physical model only, PlantConfig::build refuses it on
    /// the others).
    pub load: LoadProfile,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Plant {
    spec: PlantSpec,
    /// Internal state: (x, v, a), or (x, v, dP) for the physical model.
    s: State,
    /// ZOH map for the linear faithful plant, over one substep.
    phi: Matrix3<f64>,
    g: Vector3<f64>,
    dt: f64,
    /// Completed substeps since the start, and time into the current one.
    substep: u64,
    offset: f64,
    z: [f64; 2],
    rng: Prng,
    u_applied: f64,
    /// Whether each channel of `z` is a measurement (false: a dropout).
    valid: [bool; 2],
    faults: FaultState,
    /// Simulation time of the start (fault windows are in simulation time).
    origin: f64,
    /// The external force input f_ext (N, the FMU's input; 0 natively).
    f_input: f64,
    /// The external force of the last substep: f_input + the test load
    /// (the force the true acceleration is computed with).
    f_applied: f64,
}

/// The linear model's exact ZOH map over dt (SPEC 2.1), the faithful
/// linear plant's step: nalgebra's matrix exponential, which nalgebra
/// builds only with std. Without std the map is NaN: PlantConfig::build
/// refuses the plant that would step by it, so only a spec that skipped
/// validation meets it, and its first step reports a non-finite state.
fn zoh_map(linear: &LinearEha, dt: f64) -> (Matrix3<f64>, Vector3<f64>) {
    #[cfg(feature = "std")]
    {
        linear.zoh(dt)
    }
    #[cfg(not(feature = "std"))]
    {
        let _ = (linear, dt);
        (
            Matrix3::from_element(f64::NAN),
            Vector3::from_element(f64::NAN),
        )
    }
}

impl Plant {
    pub fn new(spec: PlantSpec) -> Plant {
        Plant::build(spec, 0.0)
    }

    fn build(spec: PlantSpec, origin: f64) -> Plant {
        let dt = match spec.integration {
            Integration::Faithful => spec.ts / spec.substeps as f64,
            Integration::SeedEuler => spec.ts,
        };
        let (phi, g) = zoh_map(&spec.linear, dt);
        let x0 = Vector3::from(spec.x0);
        let s = match spec.kind {
            PlantKind::Physical => spec.physical.internal(&x0),
            _ => x0,
        };
        let rng = Prng::new(spec.seed);
        let faults = FaultState::new(spec.seed);
        let mut plant = Plant {
            spec,
            s,
            phi,
            g,
            dt,
            substep: 0,
            offset: 0.0,
            z: [0.0; 2],
            rng,
            u_applied: 0.0,
            valid: [true; 2],
            faults,
            origin,
            f_input: 0.0,
            f_applied: 0.0,
        };
        plant.f_applied = plant.spec.load.force(origin, 0.5 * dt);
        plant.sample_sensors();
        plant
    }

    /// A plant whose run starts at simulation time `start` (the FMU's
    /// start time; `new` starts at 0): its fault windows are read in
    /// simulation time.
    pub fn starting_at(spec: PlantSpec, start: f64) -> Plant {
        Plant::build(spec, start)
    }

    /// A plant restored from serialized fields (an FMU state), checked
    /// field by field: the derived fields (substep length, ZOH map) are
    /// rebuilt from `spec` (`spec` itself must be a validated one, the
    /// caller compares it with its parameters), and the dynamic fields
    /// must be what `new` and `advance` can produce: a finite state inside
    /// |.| < DIVERGED, an offset in [0, dt), a finite measurement, an
    /// applied input within the pump limit, a live noise generator.
    /// Errors name the field.
    pub fn restored(self) -> Result<Plant, String> {
        let fresh = Plant::build(self.spec.clone(), self.origin);
        let Plant {
            s,
            substep,
            offset,
            z,
            rng,
            u_applied,
            valid,
            faults,
            origin,
            f_input,
            f_applied,
            ..
        } = self;
        if !s.iter().all(|v| v.is_finite() && v.abs() < DIVERGED) {
            return Err(format!(
                "plant state {:?} is not finite or not below {DIVERGED:e}",
                s.as_slice()
            ));
        }
        if !(offset >= 0.0 && offset < fresh.dt) {
            return Err(format!(
                "time into the substep {offset:?} is not in [0, {:?})",
                fresh.dt
            ));
        }
        // Below 2^53 substeps: exactly representable, far beyond any run.
        if substep > 1 << 53 {
            return Err(format!("substep count {substep} is out of range"));
        }
        if !z.iter().zip(valid).all(|(v, ok)| v.is_finite() || !ok) {
            return Err(format!("measurement {z:?} is not finite"));
        }
        if !faults.is_valid() || !origin.is_finite() {
            return Err("the sensor-fault state is not valid".into());
        }
        if !(u_applied.abs() <= fresh.spec.u_max) {
            return Err(format!(
                "applied input {u_applied:?} is not within the pump limit {:?}",
                fresh.spec.u_max
            ));
        }
        if !rng.is_valid() {
            return Err("the noise generator state is all zero".into());
        }
        if !(f_input.is_finite() && f_applied.is_finite()) {
            return Err(format!(
                "external force {f_input:?} / {f_applied:?} is not finite"
            ));
        }
        if fresh.spec.kind != PlantKind::Physical && (f_input != 0.0 || f_applied != 0.0) {
            return Err("an external force on a model without a force balance".into());
        }
        Ok(Plant {
            s,
            substep,
            offset,
            z,
            rng,
            u_applied,
            valid,
            faults,
            origin,
            f_input,
            f_applied,
            ..fresh
        })
    }

    pub fn spec(&self) -> &PlantSpec {
        &self.spec
    }

    /// True (position, velocity, acceleration) now (the acceleration
    /// under the external force of the last substep).
    pub fn true_state(&self) -> State {
        match self.spec.kind {
            PlantKind::Physical => self.spec.physical.output_loaded(&self.s, self.f_applied),
            _ => self.s,
        }
    }

    /// Chamber pressure difference dP (Pa): the physical model's state.
    /// The reduced and linear models have no pressure state and no piston
    /// area: 0 for them (the FMU's description says so).
    pub fn pressure(&self) -> f64 {
        match self.spec.kind {
            PlantKind::Physical => self.s[2],
            _ => 0.0,
        }
    }

    /// The hydraulic force A dP on the load (N); 0 as `pressure`.
    pub fn hydraulic_force(&self) -> f64 {
        match self.spec.kind {
            PlantKind::Physical => self.spec.physical.area * self.s[2],
            _ => 0.0,
        }
    }

    /// Set the external force on the load (N, positive in +x), held from
    /// the next `advance`. Only the physical model has a force balance to
    /// take it: on the others a non-zero force is refused, naming f_ext
    /// and the model (SPEC 2.1, 2.3 have no mass or piston area).
    pub fn set_external_force(&mut self, f: f64) -> Result<(), String> {
        if !f.is_finite() {
            return Err(format!("input 'f_ext' = {f}: inputs must be finite"));
        }
        if f != 0.0 && self.spec.kind != PlantKind::Physical {
            let model = if self.spec.kind == PlantKind::Linear {
                "the linear model (model = 1)"
            } else {
                "the nonlinear reduced model (model = 2)"
            };
            return Err(format!(
                "input 'f_ext' = {f} N: {model} has no mass or piston area to take a force; \
                 the load port needs model = 3 (physical)"
            ));
        }
        self.f_input = f;
        Ok(())
    }

    /// The external force acting in the last substep (f_ext + test load), N.
    pub fn external_force(&self) -> f64 {
        self.f_applied
    }

    /// Held measurement (position, velocity) of the last sample instant
    /// (NaN in a channel during an injected dropout).
    pub fn measurement(&self) -> [f64; 2] {
        self.z
    }

    /// Whether each channel of `measurement` is one (false: a dropout).
    pub fn measurement_valid(&self) -> [bool; 2] {
        self.valid
    }

    /// The saturated input the plant is being driven with.
    pub fn applied_input(&self) -> f64 {
        self.u_applied
    }

    /// Change the pump-speed limit between steps (the one tunable parameter).
    pub fn set_u_max(&mut self, u_max: f64) {
        self.spec.u_max = u_max;
    }

    /// Time since the start, s.
    pub fn time(&self) -> f64 {
        self.substep as f64 * self.dt + self.offset
    }

    /// Integrate over [t, t + h) with u held, t = `time()`. Returns false,
    /// leaving the plant as it was before the call, if the state stops
    /// being finite or leaves |.| < DIVERGED. A step that ends within the
    /// grid tolerance of a substep instant ends on it (`sample_grid`), so a
    /// run of h = Ts pieces stays on the grid.
    pub fn advance(&mut self, u: f64, h: f64) -> bool {
        let end = self.time() + h;
        self.advance_to(u, end, end.abs())
    }

    /// Integrate from `time()` to `end` (time since the start) with u held;
    /// `scale` is the magnitude of the absolute times the caller's `end`
    /// was computed from (communication point, start time). The substep and
    /// sample instants the step reaches are decided by `sample_grid` on the
    /// substep grid, from `end` itself: a master's drifting clock moves the
    /// plant to the grid instant it means, and a shortened last step still
    /// reaches its sample. An `end` that does not lie after the plant's
    /// position leaves it unchanged. Returns false as `advance` does.
    pub fn advance_to(&mut self, u: f64, end: f64, scale: f64) -> bool {
        let target = sample_grid::locate(end, self.dt, scale);
        if (target.index, target.offset) <= (self.substep, self.offset) {
            return true;
        }
        let backup = (
            self.s,
            self.substep,
            self.offset,
            self.z,
            self.rng.clone(),
            self.f_applied,
        );
        self.u_applied = u.clamp(-self.spec.u_max, self.spec.u_max);
        while self.substep < target.index {
            // Whole substeps integrate exactly dt: the h = Ts loop is
            // bit-identical to the native one whatever the master's clock.
            let step = if self.offset == 0.0 {
                self.dt
            } else {
                self.dt - self.offset
            };
            self.integrate(step);
            self.substep += 1;
            self.offset = 0.0;
            if self.spec.integration == Integration::SeedEuler
                || self.substep.is_multiple_of(self.spec.substeps as u64)
            {
                self.sample_instant();
            }
        }
        if target.offset > self.offset {
            // The seed's Euler map only moves at sample instants; its clock
            // still advances in between.
            if self.spec.integration == Integration::Faithful {
                self.integrate(target.offset - self.offset);
            }
            self.offset = target.offset;
        }
        if !self.s.iter().all(|v| v.is_finite() && v.abs() < DIVERGED) {
            (
                self.s,
                self.substep,
                self.offset,
                self.z,
                self.rng,
                self.f_applied,
            ) = backup;
            return false;
        }
        true
    }

    fn integrate(&mut self, dt: f64) {
        let u = self.u_applied;
        if self.spec.kind == PlantKind::Physical {
            // The load held over this substep (load_profile.rs): the FMU's
            // input plus the test load at the substep's start.
            let t = self.origin + self.time();
            self.f_applied = self.f_input + self.spec.load.force(t, 0.5 * self.dt);
        }
        let f = self.f_applied;
        let sp = &self.spec;
        self.s = match (sp.integration, sp.kind) {
            (Integration::SeedEuler, PlantKind::Linear) => {
                let (phi, g) = sp.linear.euler(sp.ts);
                phi * self.s + g * u
            }
            (Integration::SeedEuler, PlantKind::NonlinearReduced) => {
                sp.nonlinear.euler_step(&self.s, u, sp.ts)
            }
            (Integration::SeedEuler, PlantKind::Physical) => {
                self.s + sp.physical.derivative_loaded(&self.s, u, f) * sp.ts
            }
            (Integration::Faithful, PlantKind::Linear) => {
                if dt == self.dt {
                    self.phi * self.s + self.g * u
                } else {
                    let (phi, g) = zoh_map(&sp.linear, dt);
                    phi * self.s + g * u
                }
            }
            (Integration::Faithful, PlantKind::NonlinearReduced) => {
                sp.nonlinear.rk4_step(&self.s, u, dt)
            }
            (Integration::Faithful, PlantKind::Physical) => {
                sp.physical.rk4_step_loaded(&self.s, u, f, dt)
            }
        };
    }

    /// Process noise enters once per sample (the seed's Ts w_k), then the
    /// sensors are read.
    fn sample_instant(&mut self) {
        let kind = self.spec.process_noise;
        let w = [
            kind.sample(&mut self.rng, self.spec.w_max[0]),
            kind.sample(&mut self.rng, self.spec.w_max[1]),
            kind.sample(&mut self.rng, self.spec.w_max[2]),
        ];
        self.s[0] += w[0];
        self.s[1] += w[1];
        self.s[2] += match self.spec.kind {
            // Acceleration noise acts on the pressure state as dP = M a / A.
            PlantKind::Physical => w[2] * self.spec.physical.mass / self.spec.physical.area,
            _ => w[2],
        };
        self.sample_sensors();
    }

    fn sample_sensors(&mut self) {
        let x = self.true_state();
        let kind = self.spec.measurement_noise;
        let v_pos = kind.sample(&mut self.rng, self.spec.v_max[0]);
        let v_vel = kind.sample(&mut self.rng, self.spec.v_max[1]);
        let mut z = [quantise(x[0] + v_pos, self.spec.quantum), x[1] + v_vel];
        let t = self.origin + self.time();
        self.valid = self
            .spec
            .faults
            .apply(t, self.spec.ts, &mut z, self.z, &mut self.faults);
        self.z = z;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::models::nonlinear::{Friction, ParameterSet};

    pub(crate) fn spec(kind: PlantKind, integration: Integration) -> PlantSpec {
        PlantSpec {
            kind,
            integration,
            ts: 1e-3,
            substeps: 10,
            linear: LinearEha::SEED,
            nonlinear: NonlinearEha::from_set(ParameterSet::Thesis, Friction::Sign),
            physical: PhysicalEha::THESIS,
            process_noise: NoiseKind::Uniform,
            w_max: [1e-8, 1e-6, 1e-3],
            measurement_noise: NoiseKind::Uniform,
            v_max: [1e-7, 1e-4],
            quantum: 5e-8,
            u_max: 1e4,
            x0: [0.0, 0.0, 0.0],
            seed: 3,
            faults: SensorFaults::default(),
            load: LoadProfile::default(),
        }
    }

    #[test]
    fn seed_euler_plant_is_the_seed_map() {
        let mut sp = spec(PlantKind::NonlinearReduced, Integration::SeedEuler);
        sp.process_noise = NoiseKind::None;
        let mut p = Plant::new(sp.clone());
        let mut x = Vector3::zeros();
        for k in 0..100 {
            let u = libm::sin(k as f64 * 0.1);
            p.advance(u, 1e-3);
            x = sp.nonlinear.euler_step(&x, u, 1e-3);
        }
        assert_eq!(p.true_state(), x);
    }

    #[test]
    fn split_steps_on_the_grid_are_bit_identical() {
        for kind in [
            PlantKind::Linear,
            PlantKind::NonlinearReduced,
            PlantKind::Physical,
        ] {
            let mut a = Plant::new(spec(kind, Integration::Faithful));
            let mut b = a.clone();
            for k in 0..300 {
                let u = 20.0 * ((k / 50) as f64 - 2.5);
                a.advance(u, 1e-3);
                b.advance(u, 0.5e-3);
                b.advance(u, 0.5e-3);
                assert_eq!(a.true_state(), b.true_state(), "{kind:?} k={k}");
                assert_eq!(a.measurement(), b.measurement());
            }
        }
    }

    #[test]
    fn off_grid_steps_stay_close_and_resync() {
        let mut a = Plant::new(spec(PlantKind::NonlinearReduced, Integration::Faithful));
        let mut b = a.clone();
        for _ in 0..40 {
            a.advance(5.0, 2.5e-3);
            b.advance(5.0, 1e-3);
            b.advance(5.0, 1.5e-3);
        }
        assert!((a.true_state() - b.true_state()).norm() < 1e-9 * (1.0 + a.true_state().norm()));
        assert!((a.time() - 0.1).abs() < 1e-12);
    }

    #[test]
    fn seed_euler_plant_steps_at_sample_instants_for_any_h() {
        // h = 0.4 Ts: the map fires once per Ts grid crossing, so after 25
        // calls (10 Ts) the state equals 10 maps.
        let mut sp = spec(PlantKind::Linear, Integration::SeedEuler);
        sp.process_noise = NoiseKind::None;
        let mut a = Plant::new(sp.clone());
        let mut b = Plant::new(sp);
        for _ in 0..25 {
            a.advance(3.0, 0.4e-3);
        }
        for _ in 0..10 {
            b.advance(3.0, 1e-3);
        }
        assert_eq!(a.true_state(), b.true_state());
        assert!((a.time() - 0.01).abs() < 1e-15);
    }

    #[test]
    fn measurement_is_quantised_and_bounded() {
        let mut p = Plant::new(spec(PlantKind::Linear, Integration::Faithful));
        for _ in 0..500 {
            p.advance(10.0, 1e-3);
            let z = p.measurement();
            let x = p.true_state();
            let q = z[0] / 5e-8;
            assert!((q - q.round()).abs() < 1e-6);
            assert!((z[0] - x[0]).abs() <= 1e-7 + 2.5e-8 + 1e-6 * x[0].abs());
        }
    }

    #[test]
    fn input_is_saturated() {
        let mut p = Plant::new(spec(PlantKind::Linear, Integration::Faithful));
        p.advance(1e9, 1e-3);
        assert_eq!(p.applied_input(), 1e4);
    }
}
