//! Variable Structure Filter, A(31), A(68)-(70), (2.48)-(2.49), on the
//! linear model with H = [1 0 0]:
//!
//!   K_k = Phi^-1 H+ ( |H Phi| F_k  o  sat(e_{z,k|k-1}, psi_f) ),
//!   F_k = Y |H+| |e| + |Phi^-1 H+ xi~ z_k| + |Phi^-1 H+| (|xi^| + xi~ + I) V_max
//!         + |Phi^-1 H+ delta~ u_k| + (|Phi^-1| + |Phi^-1 H+ H~|) W_max.
//!
//! With H = [1 0 0], Phi^-1 H+ = e1: the VSF corrects the position only and
//! velocity and acceleration come from the model, as the seed specifies.
//!
//! Boundary layer (SPEC 3): A(32)/(51) prints psi_f as an n-vector for an
//! m = 1 output, which is dimensionally inconsistent. psi_f is the m-vector
//! (here a scalar) of the output layer; its default is the e-independent part
//! of |H Phi| F_k, i.e. A(32) with the ~max terms at their bounds, so that
//! inside the layer the output correction is about e_z (3.0e-3 at A's bounds).

use crate::prelude::*;

use super::{finite, sat, Correction, Estimator};
use crate::models::linear::LinearEuler;
use crate::models::{DiscreteModel, State};
use nalgebra::{Matrix3, RowVector3, Vector2, Vector3};
use serde::{Deserialize, Serialize};

/// Design bounds of A(31).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct VsfDesign {
    /// Y = y I, y >= 1 (seed: 1.9).
    pub y: f64,
    /// W_max (per state, per step).
    pub w_max: [f64; 3],
    /// V_max of the position measurement.
    pub v_max: f64,
    /// Model-uncertainty bounds xi~max, delta~max, H~max (default 0).
    pub xi_max: f64,
    pub delta_max: f64,
    pub h_max: [f64; 3],
    /// Output boundary layer; None = the default described above.
    pub psi: Option<f64>,
}

impl VsfDesign {
    /// A's bounds: w_max = [1e-3]*3, v_max = 1e-3, Y = 1.9 I.
    pub const SEED: VsfDesign = VsfDesign {
        y: 1.9,
        w_max: [1e-3; 3],
        v_max: 1e-3,
        xi_max: 0.0,
        delta_max: 0.0,
        h_max: [0.0; 3],
        psi: None,
    };
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Vsf {
    model: LinearEuler,
    design: VsfDesign,
    h: RowVector3<f64>,
    h_pinv: Vector3<f64>,
    phi_inv: Matrix3<f64>,
    /// |H Phi|, the row that maps F_k to the output.
    abs_h_phi: RowVector3<f64>,
    /// The parts of F_k that depend on neither e, z nor u.
    f_const: Vector3<f64>,
    psi_f: f64,
    x_prior: State,
    x_post: State,
    k: State,
    u_prev: f64,
}

impl Vsf {
    /// `model` must have an invertible Phi (checked by the caller's validation).
    pub fn new(model: LinearEuler, design: VsfDesign, x0: State) -> Option<Vsf> {
        let phi = model.phi;
        let phi_inv = phi.try_inverse()?;
        let h = RowVector3::new(1.0, 0.0, 0.0);
        let h_pinv = h.transpose() / (h * h.transpose())[0];
        let abs = |m: Matrix3<f64>| m.abs();
        let pinv_col = phi_inv * h_pinv; // Phi^-1 H+ (n x 1)
        let xi_hat = (h * phi * h_pinv)[0];
        let h_tilde = RowVector3::from(design.h_max);
        let w = Vector3::from(design.w_max);
        let f_const = pinv_col.abs() * ((xi_hat.abs() + design.xi_max + 1.0) * design.v_max)
            + (abs(phi_inv) + (pinv_col * h_tilde).abs()) * w;
        let abs_h_phi = (h * phi).abs();
        let psi_f = design.psi.unwrap_or_else(|| (abs_h_phi * f_const)[0]);
        Some(Vsf {
            model,
            design,
            h,
            h_pinv,
            phi_inv,
            abs_h_phi,
            f_const,
            psi_f,
            x_prior: x0,
            x_post: x0,
            k: State::zeros(),
            u_prev: 0.0,
        })
    }

    pub fn boundary_layer(&self) -> f64 {
        self.psi_f
    }
}

impl Estimator for Vsf {
    fn predict(&mut self, u_prev: f64) {
        // A(40)
        self.x_prior = self.model.step(&self.x_post, u_prev);
        self.u_prev = u_prev;
    }

    fn correct(&mut self, z: &Vector2<f64>) -> Correction {
        if !finite(z, 1) {
            self.k = State::zeros();
            self.x_post = self.x_prior;
            return Correction::MissingMeasurement;
        }
        let d = &self.design;
        let e = z[0] - (self.h * self.x_prior)[0]; // A(41), innovation
        let pinv_col = self.phi_inv * self.h_pinv;
        // A(31): F_k; the z_k and u_k terms vanish unless ~max bounds are set.
        let f = self.h_pinv.abs() * (d.y * e.abs())
            + (pinv_col * (d.xi_max * z[0])).abs()
            + (pinv_col * (d.delta_max * self.u_prev)).abs()
            + self.f_const;
        let magnitude = (self.abs_h_phi * f)[0];
        self.k = pinv_col * (magnitude * sat(e, self.psi_f));
        self.x_post = self.x_prior + self.k; // A(42)
        Correction::Applied
    }

    fn prior(&self) -> State {
        self.x_prior
    }
    fn posterior(&self) -> State {
        self.x_post
    }
    fn gain(&self) -> State {
        self.k
    }
    fn restart(&mut self, x0: State) {
        self.x_prior = x0;
        self.x_post = x0;
        self.k = State::zeros();
        self.u_prev = 0.0;
    }

    fn adopt(&mut self, from: &Self) -> Result<(), String> {
        use crate::restore::finite;
        finite("VSF a priori estimate", from.x_prior.as_slice())?;
        finite("VSF estimate", from.x_post.as_slice())?;
        finite("VSF gain", from.k.as_slice())?;
        finite("VSF previous input", &[from.u_prev])?;
        self.x_prior = from.x_prior;
        self.x_post = from.x_post;
        self.k = from.k;
        self.u_prev = from.u_prev;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::models::linear::LinearEha;

    fn vsf() -> Vsf {
        Vsf::new(
            LinearEuler::new(LinearEha::SEED, 1e-3),
            VsfDesign::SEED,
            State::zeros(),
        )
        .unwrap()
    }

    #[test]
    fn default_boundary_layer_is_3e_3_at_seed_bounds() {
        // SPEC 3: |H Phi| F_k without the e term = 3.0e-3 at A's bounds.
        let f = vsf();
        assert!(
            (f.boundary_layer() - 3.0e-3).abs() < 2e-5,
            "{}",
            f.boundary_layer()
        );
    }

    #[test]
    fn corrects_position_only_by_hand() {
        // e = 1e-4 inside the layer: K_1 = (1.9 |e| + psi_f) * e / psi_f.
        let mut f = vsf();
        f.predict(0.0);
        f.correct(&Vector2::new(1e-4, f64::NAN));
        let psi = f.boundary_layer();
        let expect = (1.9e-4 + psi) * 1e-4 / psi;
        assert!((f.gain()[0] - expect).abs() < 1e-18);
        assert_eq!(f.gain()[1], 0.0);
        assert_eq!(f.gain()[2], 0.0);
    }

    #[test]
    fn outside_the_layer_the_gain_is_the_full_bound() {
        let mut f = vsf();
        f.predict(0.0);
        f.correct(&Vector2::new(-0.05, 0.0));
        let psi = f.boundary_layer();
        assert!((f.gain()[0] + (1.9 * 0.05 + psi)).abs() < 1e-15);
    }

    #[test]
    fn estimate_lags_truth_by_about_one_sample() {
        // Noise-free ramp in position: the posterior position reaches the
        // measurement within one sample of the start.
        let m = LinearEuler::new(LinearEha::SEED, 1e-3);
        let mut f = vsf();
        let mut x = Vector3::new(1e-3, 0.0, 0.0);
        for _ in 0..50 {
            f.predict(0.0);
            f.correct(&Vector2::new(x[0], 0.0));
            x = m.step(&x, 0.0);
        }
        assert!((f.posterior()[0] - 1e-3).abs() < 1e-3 * 0.05);
    }

    #[test]
    fn non_finite_measurement_predicts_only() {
        let mut f = vsf();
        f.predict(1.0);
        assert_eq!(
            f.correct(&Vector2::new(f64::INFINITY, 0.0)),
            Correction::MissingMeasurement
        );
        assert_eq!(f.posterior(), f.prior());
    }
}
