//! Linear EHA, A(47)-(49) and (2.1): 13.1 / (s (s^2 + 39.53 s + 39165)).

use super::{DiscreteModel, State};
#[cfg(feature = "std")]
use nalgebra::Matrix4;
use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LinearEha {
    /// omega_n^2, 1/s^2.
    pub omega_n2: f64,
    /// 2 zeta omega_n, 1/s.
    pub two_zeta_omega_n: f64,
    /// Input gain, (m/s^3) per (rad/s).
    pub gain: f64,
}

impl LinearEha {
    /// The seed's values, A(47).
    pub const SEED: LinearEha = LinearEha {
        omega_n2: 39165.0,
        two_zeta_omega_n: 39.53,
        gain: 13.1,
    };

    /// Continuous A, b of x' = A x + b u.
    pub fn continuous(&self) -> (Matrix3<f64>, Vector3<f64>) {
        let a = Matrix3::new(
            0.0,
            1.0,
            0.0,
            0.0,
            0.0,
            1.0,
            0.0,
            -self.omega_n2,
            -self.two_zeta_omega_n,
        );
        (a, Vector3::new(0.0, 0.0, self.gain))
    }

    /// The seed's forward-Euler map (2.1)/A(48): Phi = I + Ts A, G = Ts b.
    pub fn euler(&self, ts: f64) -> (Matrix3<f64>, Vector3<f64>) {
        let (a, b) = self.continuous();
        (Matrix3::identity() + a * ts, b * ts)
    }

    /// Exact zero-order-hold discretisation over `ts` (SPEC 2.1: the faithful
    /// plant). exp([[A, b], [0, 0]] ts) = [[Phi, G], [0, 1]].
    #[cfg(feature = "std")]
    pub fn zoh(&self, ts: f64) -> (Matrix3<f64>, Vector3<f64>) {
        let (a, b) = self.continuous();
        let mut m = Matrix4::zeros();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&(a * ts));
        m.fixed_view_mut::<3, 1>(0, 3).copy_from(&(b * ts));
        let e = m.exp();
        (
            e.fixed_view::<3, 3>(0, 0).into_owned(),
            e.fixed_view::<3, 1>(0, 3).into_owned(),
        )
    }
}

/// The linear model as the filters and controllers use it: the seed's
/// Euler map at a fixed Ts.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LinearEuler {
    pub model: LinearEha,
    pub ts: f64,
    pub phi: Matrix3<f64>,
    pub g: Vector3<f64>,
}

impl LinearEuler {
    pub fn new(model: LinearEha, ts: f64) -> Self {
        let (phi, g) = model.euler(ts);
        LinearEuler { model, ts, phi, g }
    }
}

impl DiscreteModel for LinearEuler {
    fn ts(&self) -> f64 {
        self.ts
    }
    fn step(&self, x: &State, u: f64) -> State {
        self.phi * x + self.g * u
    }
    fn jacobian(&self, _x: &State, _u: f64) -> Matrix3<f64> {
        self.phi
    }
    fn drift(&self, x: &State) -> State {
        self.model.continuous().0 * x
    }
    fn input_vector(&self) -> State {
        Vector3::new(0.0, 0.0, self.model.gain)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn euler_map_matches_a48() {
        // A(48): Phi row 3 = [0, -39.165, 0.96047], G = [0, 0, 0.0131] at Ts = 1 ms.
        let (phi, g) = LinearEha::SEED.euler(1e-3);
        assert_eq!(phi[(0, 1)], 1e-3);
        assert_eq!(phi[(1, 2)], 1e-3);
        assert!((phi[(2, 1)] + 39.165).abs() < 1e-12);
        assert!((phi[(2, 2)] - (1.0 - 0.03953)).abs() < 1e-15);
        assert!((g[2] - 0.0131).abs() < 1e-15);
    }

    #[test]
    fn euler_damping_is_nearly_cancelled_but_zoh_keeps_it() {
        // SPEC 2.1 checked fact: |eig(Phi_euler)| = 0.99982 (zeta ~ 0.0009),
        // the ZOH map keeps zeta = 0.0999.
        let (phi, _) = LinearEha::SEED.euler(1e-3);
        let ev = phi.complex_eigenvalues();
        let pair = ev.iter().find(|e| e.im.abs() > 1e-9).unwrap();
        let m = pair.norm();
        assert!((m - 0.99982).abs() < 5e-6, "{m}");
        let (phi_z, _) = LinearEha::SEED.zoh(1e-3);
        let ev = phi_z.complex_eigenvalues();
        let c = ev.iter().find(|e| e.im.abs() > 1e-9).unwrap();
        let s = c.ln() / 1e-3; // continuous pole
        let zeta = -s.re / s.norm();
        assert!((zeta - 0.0999).abs() < 1e-4, "{zeta}");
    }

    #[test]
    fn zoh_gain_matches_integral() {
        // Static check: for a constant input the ZOH map reaches the same
        // velocity slope as the continuous model (DC velocity gain 13.1/39165).
        let (phi, g) = LinearEha::SEED.zoh(1e-3);
        let mut x = Vector3::zeros();
        for _ in 0..20000 {
            x = phi * x + g * 1.0;
        }
        assert!((x[1] - 13.1 / 39165.0).abs() < 1e-9, "{}", x[1]);
    }
}
