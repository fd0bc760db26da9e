//! Nonlinear reduced EHA, (2.3), B(12), C(35), E(47):
//!   x1' = x2,  x2' = x3,
//!   x3' = -a3 x3 - a2 x2 - (a11 x2 x3 + a12 x2^2 + a13) s(x2) + b u,
//! with s = sign (plant truth) or tanh(lambda x2) (the smoothing C(35) needs).
//! a3 < 0 is real (Stribeck slope, SPEC 2.2): open-loop unstable near v = 0.

use crate::prelude::*;

use super::{rk4, sgn, DiscreteModel, State};
use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Friction {
    /// sgn(x2): the discontinuous Coulomb term of (2.3).
    Sign,
    /// tanh(lambda x2): C(35), lambda = 100 in the seed.
    Tanh { lambda: f64 },
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct NonlinearEha {
    pub a3: f64,
    pub a2: f64,
    pub a11: f64,
    pub a12: f64,
    pub a13: f64,
    pub b: f64,
    pub friction: Friction,
}

/// The four parameter sets printed in the seed (SPEC 2.2 table).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum ParameterSet {
    /// (2.3): the thesis' 20 kg EHA, u = pump speed in rad/s.
    Thesis = 1,
    /// C(35), D(27): a2 = 78100; b not given, 13.1 used.
    SvsfExample = 2,
    /// E(46): u = motor voltage, b = 535.
    SsmcfVoltage = 3,
    /// E section 4: every coefficient of E(46) +20 %.
    SsmcfPerturbed = 4,
}

/// The parameter names of (a3, a2, a11, a12, a13, b), as in both
/// parameter tables.
pub const COEFFICIENT_NAMES: [&str; 6] = ["a3", "a2", "a11", "a12", "a13", "b"];

impl ParameterSet {
    /// The name the parameter tables give this set.
    pub fn name(self) -> &'static str {
        match self {
            Self::Thesis => "thesis",
            Self::SvsfExample => "svsf-example",
            Self::SsmcfVoltage => "ssmcf-voltage",
            Self::SsmcfPerturbed => "ssmcf-perturbed",
        }
    }

    pub fn from_code(code: i32) -> Option<Self> {
        match code {
            1 => Some(Self::Thesis),
            2 => Some(Self::SvsfExample),
            3 => Some(Self::SsmcfVoltage),
            4 => Some(Self::SsmcfPerturbed),
            _ => None,
        }
    }

    /// (a3, a2, a11, a12, a13, b).
    pub fn coefficients(self) -> [f64; 6] {
        match self {
            Self::Thesis => [-71.0, 39000.0, 2100.0, 1610.0, 3.5, 13.1],
            Self::SvsfExample => [-71.0, 78100.0, 2100.0, 1610.0, 3.5, 13.1],
            Self::SsmcfVoltage => [-71.0, 39000.0, 2100.0, 1610.0, 3.5, 535.0],
            Self::SsmcfPerturbed => [-85.0, 46800.0, 2520.0, 1932.0, 4.2, 642.0],
        }
    }
}

impl NonlinearEha {
    /// The model of the named parameters `param_set` (0: the custom
    /// coefficients (a3, a2, a11, a12, a13, b) given) with `friction`;
    /// a ConfigError names `param_set`, `b` (b = 0 cannot be controlled) or
    /// a coefficient that a preset would silently override.
    ///
    /// A preset (param_set 1..4) replaces all six coefficients, so a
    /// coefficient set to anything else would be ignored: it is refused,
    /// with a message that says to select param_set = 0. "Anything else"
    /// means neither the preset's own value nor the start value (the
    /// thesis coefficients, `ParameterSet::Thesis`): a master that writes
    /// every start value before it changes param_set must still work, and
    /// a start value cannot be told from one never set. The check is made
    /// on the complete configuration (fmi2ExitInitializationMode, scenario
    /// load), so the order in which parameters are set does not matter.
    pub fn from_params(
        param_set: i32,
        custom: [f64; 6],
        friction: Friction,
    ) -> Result<Self, crate::params::ConfigError> {
        use crate::params::ConfigError;
        let [a3, a2, a11, a12, a13, b] = match param_set {
            0 => custom,
            code => {
                let set = ParameterSet::from_code(code)
                    .ok_or_else(|| ConfigError::new("param_set", format!("{code} is not 0..4")))?;
                let preset = set.coefficients();
                let start = ParameterSet::Thesis.coefficients();
                for i in 0..6 {
                    let v = custom[i];
                    if v.to_bits() != preset[i].to_bits() && v.to_bits() != start[i].to_bits() {
                        return Err(ConfigError::new(
                            COEFFICIENT_NAMES[i],
                            format!(
                                "{v:?} would be ignored: param_set = {code} ({}) sets {} = {:?}; \
                                 set param_set = 0 to use a3, a2, a11, a12, a13, b as given",
                                set.name(),
                                COEFFICIENT_NAMES[i],
                                preset[i]
                            ),
                        ));
                    }
                }
                preset
            }
        };
        if b == 0.0 {
            return Err(ConfigError::new(
                "b",
                "input gain b = 0: the actuator cannot be controlled (C b^ = 0)",
            ));
        }
        Ok(NonlinearEha {
            a3,
            a2,
            a11,
            a12,
            a13,
            b,
            friction,
        })
    }

    pub fn from_set(set: ParameterSet, friction: Friction) -> Self {
        let [a3, a2, a11, a12, a13, b] = set.coefficients();
        NonlinearEha {
            a3,
            a2,
            a11,
            a12,
            a13,
            b,
            friction,
        }
    }

    pub fn coefficients(&self) -> [f64; 6] {
        [self.a3, self.a2, self.a11, self.a12, self.a13, self.b]
    }

    fn s(&self, x2: f64) -> f64 {
        match self.friction {
            Friction::Sign => sgn(x2),
            Friction::Tanh { lambda } => libm::tanh(lambda * x2),
        }
    }

    fn ds(&self, x2: f64) -> f64 {
        match self.friction {
            // The derivative of sign is dropped, as B(8) does.
            Friction::Sign => 0.0,
            Friction::Tanh { lambda } => {
                let t = libm::tanh(lambda * x2);
                lambda * (1.0 - t * t)
            }
        }
    }

    /// Continuous drift f(x) without the input, (2.3).
    pub fn drift(&self, x: &State) -> State {
        let (x2, x3) = (x[1], x[2]);
        let friction = (self.a11 * x2 * x3 + self.a12 * x2 * x2 + self.a13) * self.s(x2);
        Vector3::new(x2, x3, -self.a3 * x3 - self.a2 * x2 - friction)
    }

    /// x' = f(x) + b u.
    pub fn derivative(&self, x: &State, u: f64) -> State {
        let mut d = self.drift(x);
        d[2] += self.b * u;
        d
    }

    /// The seed's forward-Euler map (2.3): x + Ts (f(x) + b u).
    pub fn euler_step(&self, x: &State, u: f64, ts: f64) -> State {
        x + self.derivative(x, u) * ts
    }

    /// `n` RK4 substeps over `dt` with u held (the faithful plant, SPEC 2.1).
    pub fn rk4_step(&self, x: &State, u: f64, dt: f64) -> State {
        rk4(|y| self.derivative(y, u), x, dt)
    }

    /// d(x + Ts f(x) + Ts b u)/dx, D(21).
    pub fn euler_jacobian(&self, x: &State, ts: f64) -> Matrix3<f64> {
        let (x2, x3) = (x[1], x[2]);
        let s = self.s(x2);
        let p = self.a11 * x2 * x3 + self.a12 * x2 * x2 + self.a13;
        let d32 = -self.a2 - (self.a11 * x3 + 2.0 * self.a12 * x2) * s - p * self.ds(x2);
        let d33 = -self.a3 - self.a11 * x2 * s;
        Matrix3::new(1.0, ts, 0.0, 0.0, 1.0, ts, 0.0, ts * d32, 1.0 + ts * d33)
    }
}

/// The nonlinear model as filters and controllers use it: Euler map at Ts.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct NonlinearEuler {
    pub model: NonlinearEha,
    pub ts: f64,
}

impl DiscreteModel for NonlinearEuler {
    fn ts(&self) -> f64 {
        self.ts
    }
    fn step(&self, x: &State, u: f64) -> State {
        self.model.euler_step(x, u, self.ts)
    }
    fn jacobian(&self, x: &State, _u: f64) -> Matrix3<f64> {
        self.model.euler_jacobian(x, self.ts)
    }
    fn drift(&self, x: &State) -> State {
        self.model.drift(x)
    }
    fn input_vector(&self) -> State {
        Vector3::new(0.0, 0.0, self.model.b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_coefficient_a_preset_would_ignore_is_refused() {
        let f = Friction::Sign;
        let start = ParameterSet::Thesis.coefficients();
        // Start values and the preset's own values pass, for every preset.
        for code in 1..=4 {
            let set = ParameterSet::from_code(code).unwrap();
            let m = NonlinearEha::from_params(code, start, f).unwrap();
            assert_eq!(m.coefficients(), set.coefficients());
            NonlinearEha::from_params(code, set.coefficients(), f).unwrap();
        }
        // Any other value of any coefficient is refused, naming it and the way out.
        for i in 0..6 {
            let mut c = start;
            c[i] = 1.25 * c[i] + 1.0;
            let e = NonlinearEha::from_params(2, c, f).unwrap_err();
            assert_eq!(e.param, COEFFICIENT_NAMES[i]);
            assert!(
                e.reason.contains("would be ignored")
                    && e.reason.contains("param_set = 2 (svsf-example)")
                    && e.reason.contains("set param_set = 0"),
                "{e}"
            );
            // With param_set = 0 it counts.
            let m = NonlinearEha::from_params(0, c, f).unwrap();
            assert_eq!(m.coefficients()[i], c[i]);
        }
        // The preset's own value passes; the same value under another preset does not.
        let mut c = start;
        c[1] = 78100.0;
        assert_eq!(NonlinearEha::from_params(2, c, f).unwrap().a2, 78100.0);
        assert_eq!(NonlinearEha::from_params(1, c, f).unwrap_err().param, "a2");
    }

    fn thesis(friction: Friction) -> NonlinearEha {
        NonlinearEha::from_set(ParameterSet::Thesis, friction)
    }

    #[test]
    fn euler_step_by_hand() {
        // x = [0.01, 0.02, -0.5], u = 3, Ts = 1e-3, sign friction:
        // x3' = 71*(-0.5) - 39000*0.02 - (2100*0.02*(-0.5) + 1610*0.0004 + 3.5)*1 + 13.1*3
        //     = -35.5 - 780 - (-21 + 0.644 + 3.5) + 39.3 = -759.344
        let m = thesis(Friction::Sign);
        let x = Vector3::new(0.01, 0.02, -0.5);
        let y = m.euler_step(&x, 3.0, 1e-3);
        assert!((y[0] - 0.01002).abs() < 1e-15);
        assert!((y[1] - (0.02 - 0.0005)).abs() < 1e-15);
        assert!((y[2] - (-0.5 - 0.759344)).abs() < 1e-12, "{}", y[2]);
    }

    #[test]
    fn sign_of_zero_velocity_applies_no_coulomb_force() {
        let m = thesis(Friction::Sign);
        let d = m.derivative(&Vector3::zeros(), 0.0);
        assert_eq!(d, Vector3::zeros());
    }

    #[test]
    fn jacobian_matches_finite_differences() {
        let m = thesis(Friction::Tanh { lambda: 100.0 });
        let x = Vector3::new(0.003, 0.004, 0.7);
        let j = m.euler_jacobian(&x, 1e-3);
        for c in 0..3 {
            let h = 1e-7;
            let mut xp = x;
            xp[c] += h;
            let mut xm = x;
            xm[c] -= h;
            let fd = (m.euler_step(&xp, 1.0, 1e-3) - m.euler_step(&xm, 1.0, 1e-3)) / (2.0 * h);
            for r in 0..3 {
                assert!(
                    (fd[r] - j[(r, c)]).abs() < 1e-6 * (1.0 + j[(r, c)].abs()),
                    "({r},{c}) {} vs {}",
                    fd[r],
                    j[(r, c)]
                );
            }
        }
    }

    #[test]
    fn open_loop_is_unstable_near_zero_velocity() {
        // SPEC 2.2: the Euler map grows at about +52 1/s near v = 0 (a3 < 0).
        let m = thesis(Friction::Tanh { lambda: 100.0 });
        let j = m.euler_jacobian(&Vector3::zeros(), 1e-3);
        let rho = j
            .complex_eigenvalues()
            .iter()
            .map(|e| e.norm())
            .fold(0.0, f64::max);
        let rate = libm::log(rho) / 1e-3;
        assert!(rate > 30.0, "growth rate {rate}");
    }

    #[test]
    fn rk4_converges_at_fourth_order() {
        let m = thesis(Friction::Tanh { lambda: 100.0 });
        let x0 = Vector3::new(0.0, 0.001, 0.1);
        let run = |n: usize| {
            let mut x = x0;
            for _ in 0..n {
                x = m.rk4_step(&x, 0.5, 0.01 / n as f64);
            }
            x
        };
        let (a, b, c) = (run(10), run(20), run(40));
        let ratio = (a - b).norm() / (b - c).norm();
        assert!(ratio > 12.0 && ratio < 20.0, "{ratio}");
    }
}
