//! A mechanical load for the actuator's load port (beyond the seed): the
//! core of EhaLoad.fmu. A body of mass m_L (a press ram, a robot link, a
//! control surface reduced to the rod) is tied to the actuator's rod by a
//! compliant coupling (stiffness k_c, damping c_c) and to the ground by a
//! spring and damper (k_g, c_g: the work piece, an aerodynamic hinge
//! stiffness), and feels an external force F_L(t):
//!
//!   m_L y'' = k_c (x - y) + c_c (v - y') - k_g y - c_g y' + F_L(t),
//!   F_L(t)  = F_0 + F_1 sin(2 pi f_1 t),
//!
//! with (x, v) the actuator's position and velocity. The coupling's force
//! on the actuator, the load port's f_ext, is the reaction
//!
//!   f_ext = -(k_c (x - y) + c_c (v - y')).
//!
//! Over a communication step [t, t + h) the actuator is taken as moving
//! at its held velocity, x(tau) = x(t) + v(t) (tau - t) (first-order
//! extrapolation of the held inputs, so the coupling spring stretches
//! during the step as the actuator moves; `extrapolate = false` holds
//! x(t) instead); the load is integrated by RK4 in
//! n = max(substeps, ceil(h / max_step)) equal substeps, and f_ext is
//! computed at t + h from the extrapolated actuator state. f_ext therefore depends on
//! the load's state and the inputs of the step just taken, not on inputs
//! set afterwards (no direct feedthrough; a master may read it before
//! setting the next inputs).

use crate::prelude::*;

use crate::params::ConfigError;
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LoadConfig {
    pub mass: f64,
    pub coupling: [f64; 2],
    pub ground: [f64; 2],
    pub force: [f64; 3],
    pub max_step: f64,
    pub substeps: i32,
    pub extrapolate: bool,
    pub y0: f64,
}

impl Default for LoadConfig {
    /// A 10 kg body on a coupling of 1e6 N/m and 2e3 N s/m (damping
    /// ratio 0.32 on m_L), no ground spring, no external force: the load
    /// follows the rod and pushes back by its inertia.
    fn default() -> Self {
        LoadConfig {
            mass: 10.0,
            coupling: [1e6, 2e3],
            ground: [0.0, 0.0],
            force: [0.0, 0.0, 0.0],
            max_step: 1e-4,
            substeps: 1,
            extrapolate: true,
            y0: 0.0,
        }
    }
}

crate::param_table!(LoadConfig {
    real "mass" ["kg"] fixed mass "Load mass m_L";
    real "coupling_stiffness" ["N/m"] fixed coupling(0) "Stiffness k_c of the coupling between the actuator rod and the load";
    real "coupling_damping" ["N.s/m"] fixed coupling(1) "Damping c_c of the coupling";
    real "ground_stiffness" ["N/m"] fixed ground(0) "Spring k_g from the load to the ground (work piece, aerodynamic hinge stiffness; 0: none)";
    real "ground_damping" ["N.s/m"] fixed ground(1) "Damper c_g from the load to the ground (0: none)";
    real "force" ["N"] tunable force(0) "Constant external force F_0 on the load, positive in +x";
    real "force_sine_amplitude" ["N"] fixed force(1) "Sinusoidal external force on the load: amplitude F_1 (0: none)";
    real "force_sine_freq" ["Hz"] fixed force(2) "Sinusoidal external force on the load: frequency f_1 (phase 0 at t = 0)";
    real "max_step" ["s"] fixed max_step "Longest RK4 substep of the load's integration within a communication step";
    int "substeps" [""] fixed substeps "Least RK4 substeps per communication step (more when h / max_step is larger)";
    bool "extrapolate" [""] fixed extrapolate "Over a step, move the rod at its held x_vel from x_pos (true) or hold x_pos (false)";
    real "y0_pos" ["m"] fixed y0 "Initial load position (at rest; the coupling is unstretched for x_pos = y0_pos)";
});

/// The validated load.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MechanicalLoad {
    pub mass: f64,
    pub k_c: f64,
    pub c_c: f64,
    pub k_g: f64,
    pub c_g: f64,
    pub f0: f64,
    pub f1: f64,
    pub freq: f64,
    pub max_step: f64,
    pub substeps: f64,
    pub extrapolate: bool,
}

fn non_negative(name: &'static str, v: f64) -> Result<f64, ConfigError> {
    if v >= 0.0 {
        Ok(v)
    } else {
        Err(ConfigError::new(name, format!("{v} must be >= 0")))
    }
}

impl LoadConfig {
    pub fn build(&self) -> Result<MechanicalLoad, ConfigError> {
        if !(self.mass > 0.0) {
            return Err(ConfigError::new(
                "mass",
                format!("{} must be > 0", self.mass),
            ));
        }
        if !(self.max_step > 0.0) {
            return Err(ConfigError::new(
                "max_step",
                format!("{} must be > 0", self.max_step),
            ));
        }
        if !(1..=1_000_000).contains(&self.substeps) {
            return Err(ConfigError::new(
                "substeps",
                format!("{} is not in 1..1000000", self.substeps),
            ));
        }
        Ok(MechanicalLoad {
            substeps: self.substeps as f64,
            extrapolate: self.extrapolate,
            mass: self.mass,
            k_c: non_negative("coupling_stiffness", self.coupling[0])?,
            c_c: non_negative("coupling_damping", self.coupling[1])?,
            k_g: non_negative("ground_stiffness", self.ground[0])?,
            c_g: non_negative("ground_damping", self.ground[1])?,
            f0: self.force[0],
            f1: self.force[1],
            freq: non_negative("force_sine_freq", self.force[2])?,
            max_step: self.max_step,
        })
    }
}

/// The load's state (y, y') and its clock.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LoadState {
    pub y: f64,
    pub w: f64,
}

impl MechanicalLoad {
    /// The coupling's force on the actuator, f_ext (module comment).
    #[inline]
    pub fn reaction(&self, s: &LoadState, x: f64, v: f64) -> f64 {
        -(self.k_c * (x - s.y) + self.c_c * (v - s.w))
    }

    /// F_L(t).
    #[inline]
    pub fn external(&self, t: f64) -> f64 {
        if self.f1 == 0.0 {
            self.f0
        } else {
            self.f0 + self.f1 * libm::sin(2.0 * core::f64::consts::PI * self.freq * t)
        }
    }

    /// (y', y'') at time t with the actuator at (x, v).
    #[inline]
    fn derivative(&self, s: &LoadState, t: f64, x: f64, v: f64) -> (f64, f64) {
        let acc = (-self.reaction(s, x, v) - self.k_g * s.y - self.c_g * s.w + self.external(t))
            / self.mass;
        (s.w, acc)
    }

    /// Substeps a step of h takes (max(substeps, ceil(h / max_step))).
    pub fn substeps(&self, h: f64) -> f64 {
        libm::ceil(h / self.max_step).max(self.substeps)
    }

    /// Advance [t, t + h) with the actuator at x + v (tau - t); returns
    /// f_ext at t + h.
    pub fn advance(&self, s: &mut LoadState, t: f64, h: f64, x: f64, v: f64) -> f64 {
        let n = self.substeps(h);
        let dt = h / n;
        let v_rod = if self.extrapolate { v } else { 0.0 };
        let mut tau = 0.0;
        for _ in 0..n as u64 {
            let at = |p: f64| (t + p, x + v_rod * p);
            let f = |st: &LoadState, p: f64| {
                let (tt, xx) = at(p);
                self.derivative(st, tt, xx, v)
            };
            let k1 = f(s, tau);
            let s2 = LoadState {
                y: s.y + 0.5 * dt * k1.0,
                w: s.w + 0.5 * dt * k1.1,
            };
            let k2 = f(&s2, tau + 0.5 * dt);
            let s3 = LoadState {
                y: s.y + 0.5 * dt * k2.0,
                w: s.w + 0.5 * dt * k2.1,
            };
            let k3 = f(&s3, tau + 0.5 * dt);
            let s4 = LoadState {
                y: s.y + dt * k3.0,
                w: s.w + dt * k3.1,
            };
            let k4 = f(&s4, tau + dt);
            s.y += dt / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0);
            s.w += dt / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1);
            tau += dt;
        }
        self.reaction(s, x + v_rod * h, v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hand_computed_reaction_and_rest() {
        let l = LoadConfig::default().build().unwrap();
        let s = LoadState { y: 1e-4, w: 0.0 };
        // The rod 1e-4 m ahead at 0.01 m/s: -(1e6 1e-4 + 2e3 0.01) = -120 N.
        assert!((l.reaction(&s, 2e-4, 0.01) + 120.0).abs() < 1e-9);
        // At rest with the rod at the load: nothing moves, f_ext = 0.
        let mut s = LoadState { y: 0.0, w: 0.0 };
        assert_eq!(l.advance(&mut s, 0.0, 1e-3, 0.0, 0.0), 0.0);
        assert_eq!(s, LoadState { y: 0.0, w: 0.0 });
    }

    #[test]
    fn a_constant_force_settles_on_the_coupling() {
        // F_0 = 100 N with the rod held at 0: y -> F_0 / k_c = 1e-4 m and
        // the rod feels f_ext = +100 N (the load pushes it in +x).
        let mut c = LoadConfig::default();
        c.force[0] = 100.0;
        let l = c.build().unwrap();
        let mut s = LoadState { y: 0.0, w: 0.0 };
        let mut f = 0.0;
        for k in 0..2000 {
            f = l.advance(&mut s, k as f64 * 1e-3, 1e-3, 0.0, 0.0);
        }
        assert!((s.y - 1e-4).abs() < 1e-9, "{}", s.y);
        assert!((f - 100.0).abs() < 1e-3, "{f}");
    }

    #[test]
    fn bad_values_name_the_parameter() {
        let c = LoadConfig {
            mass: 0.0,
            ..LoadConfig::default()
        };
        assert_eq!(c.build().unwrap_err().param, "mass");
        let mut c = LoadConfig::default();
        c.coupling[0] = -1.0;
        assert_eq!(c.build().unwrap_err().param, "coupling_stiffness");
        let c = LoadConfig {
            max_step: 0.0,
            ..LoadConfig::default()
        };
        assert_eq!(c.build().unwrap_err().param, "max_step");
    }
}
