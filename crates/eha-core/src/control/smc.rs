//! Linear discrete sliding-mode control, A(16), A(23), A(59):
//!   S_k  = C (x_{d,k} - x^_k)
//!   u_eq = (C G)^-1 C (x_{d,k+1} - Phi x^_k)                         A(16)
//!   u_k  = u_eq - (C G)^-1 S_k + (C G)^-1 Kc sat(S_k / psi_c)        A(23)
//! On the noise-free model this gives S_{k+1} = S_k - Kc sat(S_k / psi_c):
//! inside the layer S_{k+1} = (1 - Kc / psi_c) S_k, so the seed's pair
//! Kc = 10, psi_c = 5 sits exactly on the stability edge (factor -1).
//! `reaching_factor` exposes 1 - Kc / psi_c so callers can refuse |.| >= 1.

use super::ControlOutput;
use crate::estimators::sat;
use crate::models::State;
use nalgebra::{Matrix3, RowVector3, Vector3};
use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LinearSmc {
    pub c: RowVector3<f64>,
    pub kc: f64,
    pub psi_c: f64,
    phi: Matrix3<f64>,
    /// (C G)^-1
    cg_inv: f64,
}

impl LinearSmc {
    /// None when C G = 0 (no equivalent control exists).
    pub fn new(
        c: [f64; 3],
        kc: f64,
        psi_c: f64,
        phi: Matrix3<f64>,
        g: Vector3<f64>,
    ) -> Option<Self> {
        let c = RowVector3::from(c);
        let cg = (c * g)[0];
        if cg == 0.0 || !cg.is_finite() {
            return None;
        }
        Some(LinearSmc {
            c,
            kc,
            psi_c,
            phi,
            cg_inv: 1.0 / cg,
        })
    }

    /// Inside-layer factor of S_{k+1} = (1 - Kc/psi_c) S_k.
    pub fn reaching_factor(kc: f64, psi_c: f64) -> f64 {
        1.0 - kc / psi_c
    }

    /// C G: how much one unit of input moves S in one sample.
    pub fn cg(&self) -> f64 {
        1.0 / self.cg_inv
    }

    pub fn control(&self, x_hat: &State, xd: &State, xd_next: &State) -> ControlOutput {
        let s = (self.c * (xd - x_hat))[0];
        let u_eq = self.cg_inv * (self.c * (xd_next - self.phi * x_hat))[0]; // A(16)
        let u = u_eq - self.cg_inv * s + self.cg_inv * self.kc * sat(s, self.psi_c); // A(23)
        ControlOutput { u, s }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::models::linear::LinearEha;

    #[test]
    fn reaching_law_holds_on_the_noiseless_model() {
        // S_{k+1} = S_k - Kc sat(S_k / psi_c), SPEC 4 checked fact.
        let (phi, g) = LinearEha::SEED.euler(1e-3);
        let smc = LinearSmc::new([358.0318, 196.2450, 35.8423], 10.0, 20.0, phi, g).unwrap();
        let mut x = Vector3::new(0.01, -0.02, 0.3);
        let xd = |k: usize| Vector3::new(1e-3 * k as f64 * 1e-3, 1e-3, 0.0);
        for k in 0..200 {
            let out = smc.control(&x, &xd(k), &xd(k + 1));
            x = phi * x + g * out.u;
            let s_next = (smc.c * (xd(k + 1) - x))[0];
            let expect = out.s - 10.0 * sat(out.s, 20.0);
            assert!(
                (s_next - expect).abs() < 1e-9 * (1.0 + out.s.abs()),
                "k={k}: {s_next} vs {expect}"
            );
        }
    }

    #[test]
    fn seed_pair_is_on_the_stability_edge() {
        assert_eq!(LinearSmc::reaching_factor(10.0, 5.0), -1.0);
    }

    #[test]
    fn refuses_c_orthogonal_to_g() {
        let (phi, g) = LinearEha::SEED.euler(1e-3);
        assert!(LinearSmc::new([1.0, 1.0, 0.0], 1.0, 1.0, phi, g).is_none());
    }
}
