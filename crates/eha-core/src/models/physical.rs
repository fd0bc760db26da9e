//! Physical EHA (SPEC 2.3, from B(1)-(12)): states (x, v, dP),
//!   M v'  = A dP - F(v),   F(v) = a1f v^2 sgn(v) + a2f v + a3f sgn(v),
//!   (V0 / beta_e) dP' = Dp u - A v - (xi + L/2) dP,
//! with optional stiction. Differentiating the first line gives the reduced
//! model (2.3); `reduced()` returns its coefficients.
//!
//! The load port (beyond the seed) adds the external force on the load and
//! the end stops' contact force (end_stops.rs) to the force balance:
//!   M v' = A dP - F(v) + f_ext + F_stop(x, v),
//! and stiction holds the body while |v| < v_stick and the net driving
//! force |A dP + f_ext + F_stop| <= a3f. With f_ext = 0 and the stops off
//! every expression is the seed's, bit for bit (the terms are added only
//! when non-zero).

use super::end_stops::EndStops;
use super::nonlinear::{Friction, NonlinearEha};
use super::{rk4, sgn, State};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PhysicalEha {
    /// Load mass M, kg.
    pub mass: f64,
    /// Piston area A, m^2.
    pub area: f64,
    /// Pump displacement Dp, m^3/rad.
    pub displacement: f64,
    /// Chamber volume V0, m^3.
    pub volume: f64,
    /// Effective bulk modulus beta_e, Pa.
    pub bulk_modulus: f64,
    /// Leakage coefficient xi + L/2, m^3/(s Pa).
    pub leakage: f64,
    /// Friction fit F = a1f v^2 sgn v + a2f v + a3f sgn v (N s^2/m^2, N s/m, N).
    pub a1f: f64,
    pub a2f: f64,
    pub a3f: f64,
    /// Stick while |v| < `stick_velocity` and |A dP| <= a3f (breakaway = Coulomb level).
    pub stiction: bool,
    pub stick_velocity: f64,
    /// Stroke end stops (off by default).
    pub stops: EndStops,
}

impl PhysicalEha {
    /// The thesis' EHA, SPEC 2.2 checked values.
    pub const THESIS: PhysicalEha = PhysicalEha {
        mass: 20.0,
        area: 5.051e-4,
        displacement: 1.6925e-7,
        volume: 6.85e-5,
        bulk_modulus: 2.1e8,
        leakage: 5e-13,
        a1f: 2.1e4,
        a2f: -1450.0,
        a3f: 46.0,
        stiction: false,
        stick_velocity: 1e-6,
        stops: EndStops::OFF,
    };

    pub fn friction(&self, v: f64) -> f64 {
        self.a1f * v * v * sgn(v) + self.a2f * v + self.a3f * sgn(v)
    }

    /// The driving force A dP + f_ext + F_stop on the load (N); exactly
    /// A dP when the load and the stops exert nothing.
    #[inline]
    fn drive(&self, s: &State, f_ext: f64) -> f64 {
        let load = f_ext + self.stops.force(s[0], s[1]);
        if load == 0.0 {
            self.area * s[2]
        } else {
            self.area * s[2] + load
        }
    }

    fn stuck(&self, s: &State, drive: f64) -> bool {
        self.stiction && s[1].abs() < self.stick_velocity && drive.abs() <= self.a3f
    }

    /// Acceleration M^-1 (A dP + f_ext + F_stop - F(v)), 0 while stuck.
    fn acceleration(&self, s: &State, f_ext: f64) -> f64 {
        let drive = self.drive(s, f_ext);
        if self.stuck(s, drive) {
            0.0
        } else {
            (drive - self.friction(s[1])) / self.mass
        }
    }

    /// d(x, v, dP)/dt with the pump speed u and no external force.
    pub fn derivative(&self, s: &State, u: f64) -> State {
        self.derivative_loaded(s, u, 0.0)
    }

    /// d(x, v, dP)/dt with the pump speed u and the external force f_ext (N).
    pub fn derivative_loaded(&self, s: &State, u: f64, f_ext: f64) -> State {
        let (v, dp) = (s[1], s[2]);
        let acc = self.acceleration(s, f_ext);
        let k = self.bulk_modulus / self.volume;
        Vector3::new(
            v,
            acc,
            k * (self.displacement * u - self.area * v - self.leakage * dp),
        )
    }

    pub fn rk4_step(&self, s: &State, u: f64, dt: f64) -> State {
        self.rk4_step_loaded(s, u, 0.0, dt)
    }

    /// One RK4 step with u and f_ext held.
    pub fn rk4_step_loaded(&self, s: &State, u: f64, f_ext: f64, dt: f64) -> State {
        let mut next = rk4(|y| self.derivative_loaded(y, u, f_ext), s, dt);
        if self.stuck(&next, self.drive(&next, f_ext)) {
            next[1] = 0.0;
        }
        next
    }

    /// Map the internal state (x, v, dP) to the common output (x, v, a).
    pub fn output(&self, s: &State) -> State {
        self.output_loaded(s, 0.0)
    }

    /// The common output (x, v, a) under the external force f_ext.
    pub fn output_loaded(&self, s: &State, f_ext: f64) -> State {
        Vector3::new(s[0], s[1], self.acceleration(s, f_ext))
    }

    /// Internal state for a given (x, v, a): dP = (M a + F(v)) / A.
    pub fn internal(&self, x: &State) -> State {
        Vector3::new(
            x[0],
            x[1],
            (self.mass * x[2] + self.friction(x[1])) / self.area,
        )
    }

    /// Coefficients of the reduced model (2.3) implied by these physics
    /// (SPEC 2.2): with k = beta_e / V0, L = xi + L/2:
    ///   b = k A Dp / M, a3 = k L + a2f / M, a2 = k A^2 / M + k L a2f / M,
    ///   a11 = 2 a1f / M, a12 = k L a1f / M, a13 = k L a3f / M.
    pub fn reduced(&self) -> NonlinearEha {
        let k = self.bulk_modulus / self.volume;
        let kl = k * self.leakage;
        let m = self.mass;
        NonlinearEha {
            a3: kl + self.a2f / m,
            a2: k * self.area * self.area / m + kl * self.a2f / m,
            a11: 2.0 * self.a1f / m,
            a12: kl * self.a1f / m,
            a13: kl * self.a3f / m,
            b: k * self.area * self.displacement / m,
            friction: Friction::Sign,
        }
    }

    /// Linear coefficients when the friction fit is replaced by a viscous
    /// damper B (SPEC 2.2: B = 760 N s/m gives the linear model (2.1)).
    pub fn linear_with_viscous(&self, viscous: f64) -> (f64, f64, f64) {
        let k = self.bulk_modulus / self.volume;
        let kl = k * self.leakage;
        let m = self.mass;
        (
            k * self.area * self.area / m + kl * viscous / m,
            kl + viscous / m,
            k * self.area * self.displacement / m,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn physical_coefficients_give_the_thesis_reduced_model() {
        // SPEC 2.2 checked fact: a2 = 38996, a3 = -70.97, a11 = 2100,
        // a12 = 1609.5, a13 = 3.53, b = 13.10.
        let r = PhysicalEha::THESIS.reduced();
        assert!((r.a2 - 38996.0).abs() < 1.0, "{}", r.a2);
        assert!((r.a3 + 70.97).abs() < 0.01, "{}", r.a3);
        assert!((r.a11 - 2100.0).abs() < 1e-9);
        assert!((r.a12 - 1609.5).abs() < 0.1, "{}", r.a12);
        assert!((r.a13 - 3.53).abs() < 0.01, "{}", r.a13);
        assert!((r.b - 13.10).abs() < 0.01, "{}", r.b);
    }

    #[test]
    fn viscous_damper_gives_the_linear_model() {
        let (wn2, two_zeta_wn, gain) = PhysicalEha::THESIS.linear_with_viscous(760.0);
        assert!((wn2 - 39165.2).abs() < 0.5, "{wn2}");
        assert!((two_zeta_wn - 39.53).abs() < 0.01, "{two_zeta_wn}");
        assert!((gain - 13.10).abs() < 0.01, "{gain}");
    }

    #[test]
    fn differentiating_the_physics_reproduces_the_reduced_derivative() {
        // d(a)/dt of the physical model equals x3' of (2.3) away from v = 0.
        let p = PhysicalEha::THESIS;
        let r = p.reduced();
        let x = Vector3::new(0.0, 0.013, 0.4);
        let s = p.internal(&x);
        let u = 7.0;
        let h = 1e-7;
        let a_plus = p.output(&(s + p.derivative(&s, u) * h))[2];
        let a_minus = p.output(&(s - p.derivative(&s, u) * h))[2];
        let jerk = (a_plus - a_minus) / (2.0 * h);
        let reduced = r.derivative(&x, u)[2];
        assert!(
            (jerk - reduced).abs() < 1e-4 * reduced.abs().max(1.0),
            "{jerk} vs {reduced}"
        );
    }

    #[test]
    fn stiction_holds_a_body_below_breakaway() {
        let mut p = PhysicalEha::THESIS;
        p.stiction = true;
        let mut s = Vector3::new(0.0, 0.0, 0.5 * p.a3f / p.area);
        for _ in 0..10 {
            s = p.rk4_step(&s, 0.0, 1e-4);
        }
        assert_eq!(s[0], 0.0);
        assert_eq!(s[1], 0.0);
    }
}
