//! Smooth Variable Structure Filter with H = [[1,0,0],[0,1,0]] (position and
//! velocity measured, acceleration not).
//!
//! Measured rows, C(17)/E(11)/C(30):
//!   K^(m)_k = (|e_{z,k|k-1}| + gamma |e_{z,k-1|k-1}|) o sat(e_{z,k|k-1}, psi_z).
//! With `revised`, the unmeasured row gets the revised gain C(29)/D(16):
//!   K^(u)_k = Ts (|e_{y,k|k-1}| + gamma_u |e_{y,k-1|k-1}|) o sat(e_{y,k|k-1}, psi_y),
//! where e_y compares the a priori acceleration with a pseudo-measurement
//! obtained by inverting the model rows of the measured states, C(24)-(27).
//!
//! Index choice (SPEC 3: the seed's indices are not causal as printed).
//! C(24) writes sigma_{k+1} = Theta1^-1(z_k, z_{k+1}, u_k): the acceleration
//! that carries the velocity row from z_k to z_{k+1}. At step k we can only
//! use z_{k-1} and z_k, so
//!   sigma_k     = (z2_k - z2_{k-1}) / Ts                       (acceleration at k-1),
//!   y^(u)_k     = Theta2(z_{k-1}, sigma_k, u_{k-1})            (C(25): propagated to k),
//!   e_{y,k|k-1} = y^(u)_k - x3^_{k|k-1},  e_{y,k|k} = y^(u)_k - x3^_{k|k}.
//! Before two measurements exist (k = 0) the unmeasured row is not corrected.

use crate::prelude::*;

use super::{finite, sat, Correction, Estimator};
use crate::models::{DiscreteModel, State};
use nalgebra::{Vector2, Vector3};
use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SvsfDesign {
    /// gamma for (position, velocity, acceleration), each in [0, 1).
    pub gamma: [f64; 3],
    /// Boundary layers psi_z (position, velocity) and psi_y (acceleration).
    pub psi: [f64; 3],
    /// Use the revised gain C(18)-(33) for the acceleration row.
    pub revised: bool,
    /// Scale of the revised gain of the unmeasured row. C(29) uses Ts; with
    /// a3 < 0 the acceleration row of the model grows by (1 - Ts a3) per
    /// step, so a correction of only Ts (1 + gamma) of the error per step
    /// cannot hold it (SPEC 2.2). `None` keeps the seed's Ts.
    pub unmeasured_scale: Option<f64>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Svsf<M> {
    model: M,
    design: SvsfDesign,
    x_prior: State,
    x_post: State,
    k: State,
    /// e_{z,k-1|k-1}, e_{y,k-1|k-1}.
    e_post: Vector3<f64>,
    z_prev: Option<Vector2<f64>>,
    u_prev: f64,
    /// Pseudo-measurement of the unmeasured state, last computed.
    pseudo: f64,
}

impl<M: DiscreteModel + Clone> Svsf<M> {
    pub fn new(model: M, design: SvsfDesign, x0: State) -> Self {
        Svsf {
            model,
            design,
            x_prior: x0,
            x_post: x0,
            k: State::zeros(),
            e_post: Vector3::zeros(),
            z_prev: None,
            u_prev: 0.0,
            pseudo: 0.0,
        }
    }

    /// e_{z,k|k} and e_{y,k|k} of the last step (Lemma 1 is stated on these).
    pub fn posterior_errors(&self) -> Vector3<f64> {
        self.e_post
    }

    pub fn pseudo_measurement(&self) -> f64 {
        self.pseudo
    }

    pub fn model(&self) -> &M {
        &self.model
    }
}

impl<M: DiscreteModel + Clone> Estimator for Svsf<M> {
    fn predict(&mut self, u_prev: f64) {
        let prior = self.model.step(&self.x_post, u_prev);
        self.predict_given(u_prev, &prior);
    }

    fn predict_given(&mut self, u_prev: f64, prior: &State) {
        // E(8), F(x_post, u_prev) computed by `predict` or by the caller
        self.x_prior = *prior;
        self.u_prev = u_prev;
    }

    fn correct(&mut self, z: &Vector2<f64>) -> Correction {
        if !z[0].is_finite() && !z[1].is_finite() {
            self.k = State::zeros();
            self.x_post = self.x_prior;
            self.z_prev = None;
            return Correction::MissingMeasurement;
        }
        let d = self.design;
        let mut k = State::zeros();
        // Measured rows, C(30) with sat, C(33). A channel that is not
        // measured at this sample (NaN) is not corrected: its row runs on
        // the prediction, and its output error keeps its last value.
        for i in 0..2 {
            if z[i].is_finite() {
                let e = z[i] - self.x_prior[i];
                k[i] = (e.abs() + d.gamma[i] * self.e_post[i].abs()) * sat(e, d.psi[i]);
            }
        }
        // Unmeasured row, C(29) with sat: its pseudo-measurement C(24)-(25)
        // needs both channels now and at the previous sample.
        let pseudo = match (d.revised, self.z_prev) {
            (true, Some(zp)) if finite(z, 2) => {
                let ts = self.model.ts();
                let sigma = (z[1] - zp[1]) / ts; // C(24)
                let carried = self
                    .model
                    .step(&Vector3::new(zp[0], zp[1], sigma), self.u_prev); // C(25)
                Some(carried[2])
            }
            _ => None,
        };
        if let Some(y) = pseudo {
            let e = y - self.x_prior[2]; // C(27)
            let scale = d.unmeasured_scale.unwrap_or(self.model.ts());
            k[2] = scale * (e.abs() + d.gamma[2] * self.e_post[2].abs()) * sat(e, d.psi[2]);
            self.pseudo = y;
        }
        self.k = k;
        self.x_post = self.x_prior + k; // E(10)
        for i in 0..2 {
            if z[i].is_finite() {
                self.e_post[i] = z[i] - self.x_post[i];
            }
        }
        self.e_post[2] = pseudo.map_or(0.0, |y| y - self.x_post[2]);
        self.z_prev = finite(z, 2).then_some(*z);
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
        self.e_post = Vector3::zeros();
        self.z_prev = None;
        self.u_prev = 0.0;
        self.pseudo = 0.0;
    }

    fn adopt(&mut self, from: &Self) -> Result<(), String> {
        use crate::restore::finite;
        finite("SVSF a priori estimate", from.x_prior.as_slice())?;
        finite("SVSF estimate", from.x_post.as_slice())?;
        finite("SVSF gain", from.k.as_slice())?;
        finite("SVSF output errors", from.e_post.as_slice())?;
        // Only finite measurements are kept (correct).
        if let Some(z) = &from.z_prev {
            finite("SVSF previous measurement", z.as_slice())?;
        }
        finite("SVSF previous input", &[from.u_prev])?;
        finite("SVSF pseudo-measurement", &[from.pseudo])?;
        self.x_prior = from.x_prior;
        self.x_post = from.x_post;
        self.k = from.k;
        self.e_post = from.e_post;
        self.z_prev = from.z_prev;
        self.u_prev = from.u_prev;
        self.pseudo = from.pseudo;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::models::nonlinear::{Friction, NonlinearEha, NonlinearEuler, ParameterSet};

    fn model() -> NonlinearEuler {
        NonlinearEuler {
            model: NonlinearEha::from_set(
                ParameterSet::SvsfExample,
                Friction::Tanh { lambda: 100.0 },
            ),
            ts: 1e-3,
        }
    }

    fn design() -> SvsfDesign {
        SvsfDesign {
            gamma: [0.1; 3],
            psi: [1e-3, 1e-2, 1.0],
            revised: true,
            unmeasured_scale: None,
        }
    }

    #[test]
    fn gain_by_hand_outside_the_layer() {
        let mut f = Svsf::new(model(), design(), State::zeros());
        f.predict(0.0);
        f.correct(&Vector2::new(0.01, -0.05));
        // |e| + gamma * 0 = |e|, sat = sign: K = e, so the posterior hits z.
        assert_eq!(f.gain()[0], 0.01);
        assert_eq!(f.gain()[1], -0.05);
        assert_eq!(f.gain()[2], 0.0); // no pseudo-measurement at k = 0
        f.predict(0.0);
        let prior = f.prior();
        f.correct(&Vector2::new(0.02, -0.04));
        let e1 = 0.02 - prior[0];
        assert!((f.gain()[0] - (e1.abs() + 0.0) * sat(e1, 1e-3)).abs() < 1e-15);
    }

    #[test]
    fn lemma1_posterior_error_decreases_during_reaching() {
        // C Lemma 1: |e_{z,k|k}| < |e_{z,k-1|k-1}| while reaching, noiseless.
        // Outside the layer C(17) gives e_{z,k|k} = -gamma |e_{z,k-1|k-1}| sgn(e),
        // so the posterior error shrinks by gamma each step (to exactly 0
        // from a start at rest).
        let m = model();
        let mut f = Svsf::new(m, design(), Vector3::new(0.05, 0.2, 0.0));
        let mut x = State::zeros();
        let mut last = [f64::INFINITY; 2];
        let mut checked = 0;
        let mut u_prev = 0.0;
        for k in 0..200 {
            let u = 50.0 * libm::sin(k as f64 * 0.05);
            f.predict(u_prev);
            u_prev = u;
            f.correct(&Vector2::new(x[0], x[1]));
            let e = f.posterior_errors();
            for i in 0..2 {
                let prior_e = (x[i] - f.prior()[i]).abs();
                if prior_e > design().psi[i] {
                    assert!(
                        e[i].abs() <= 0.1 * last[i] + 1e-15,
                        "k={k} i={i}: {} vs {}",
                        e[i].abs(),
                        last[i]
                    );
                    assert!(last[i] < 1e-14 || e[i].abs() < last[i]);
                    checked += 1;
                }
                last[i] = e[i].abs();
            }
            x = m.step(&x, u);
        }
        assert!(checked >= 2);
    }

    #[test]
    fn revised_gain_converges_acceleration_on_exact_model() {
        // On an exact noiseless model the pseudo-measurement C(24)-(25) is
        // the true acceleration, and the Ts-scaled gain C(29) pulls the
        // estimate onto it (slowly: about Ts of the error per step).
        let m = model();
        let mut f = Svsf::new(m, design(), State::zeros());
        let mut x = Vector3::new(0.0, 0.0, 0.5);
        let mut u_prev = 0.0;
        let mut early = 0.0;
        let mut late = 0.0;
        for k in 0..400 {
            let u = 30.0 * ((k / 100) as f64 - 1.5);
            f.predict(u_prev);
            u_prev = u;
            f.correct(&Vector2::new(x[0], x[1]));
            if k >= 1 {
                assert!((f.pseudo_measurement() - x[2]).abs() < 1e-9 * (1.0 + x[2].abs()));
            }
            let err = (f.posterior()[2] - x[2]).abs();
            if (20..70).contains(&k) {
                early = f64::max(early, err);
            }
            if k >= 350 {
                late = f64::max(late, err);
            }
            x = m.step(&x, u);
        }
        assert!(late < early / 5.0, "early {early} late {late}");
    }
}
