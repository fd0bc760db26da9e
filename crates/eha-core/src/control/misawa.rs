//! Misawa's discrete nonlinear sliding-mode control with boundary layer,
//! B(36)-(40) and, with the filter gain inside, E(24)-(28):
//!   S_k   = C (x_{d,k} - x^_{k|k})
//!   p^_k  = C (-Ts f^(x^_{k|k}) + dx_{d,k} - K_{k+1}) / (Ts C b^)                 E(25)
//!   u_k   = (b^2+1)/(2 b) p^ + [ (b^2-1)/(2 b) |p^| + b Kc / (C b^) ] sat(S_k / phi_k)  E(24), E(28)
//!   phi_k = Ts/2 { C b^ (b^2-1)/(2 b^2) mu [ (3 b^2+1) |p^| + (b^2-1) p^ sat(S_k / phi_{k-1}) ]
//!                  + (1 + b^2) Sigma + 2 b^2 eps }                                   B(40)
//! (b = beta here). E(27) drops p^ inside the bracket where B(40) keeps it;
//! B(40) is used (SPEC 4). With beta = 1 the mu term vanishes and
//! S_{k+1} = S_k - Ts Kc sat(S_k / phi_k) on the model; phi = Ts (Sigma + eps)
//! and Kc >= Sigma + 2 eps (E(26)) keep the inside-layer factor in (-1, 0].
//!
//! K_{k+1} (the next step's filter gain) is not known at step k (SPEC 4):
//! the caller passes the latest gain K_k or zero.

use crate::prelude::*;

use super::ControlOutput;
use crate::estimators::sat;
use crate::models::{DiscreteModel, State};
use nalgebra::RowVector3;
use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MisawaDesign {
    pub c: [f64; 3],
    pub beta: f64,
    pub mu: f64,
    pub kc: f64,
    /// Sigma and epsilon of E(26)-(27).
    pub sigma: f64,
    pub eps: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Misawa<M> {
    model: M,
    design: MisawaDesign,
    c: RowVector3<f64>,
    /// C b^
    cb: f64,
    phi_prev: f64,
}

impl<M: DiscreteModel> Misawa<M> {
    /// None when C b^ = 0.
    pub fn new(model: M, design: MisawaDesign) -> Option<Self> {
        let c = RowVector3::from(design.c);
        let cb = (c * model.input_vector())[0];
        if cb == 0.0 || !cb.is_finite() {
            return None;
        }
        let mut law = Misawa {
            model,
            design,
            c,
            cb,
            phi_prev: 0.0,
        };
        law.restart();
        Some(law)
    }

    pub fn design(&self) -> &MisawaDesign {
        &self.design
    }

    pub fn set_design(&mut self, design: MisawaDesign) -> bool {
        let c = RowVector3::from(design.c);
        let cb = (c * self.model.input_vector())[0];
        if cb == 0.0 || !cb.is_finite() {
            return false;
        }
        (self.design, self.c, self.cb) = (design, c, cb);
        true
    }

    /// The surface C and Ts C b^ (how much one unit of input moves S in one sample).
    pub fn surface(&self) -> (RowVector3<f64>, f64) {
        (self.c, self.model.ts() * self.cb)
    }

    /// The controller's model.
    pub fn model(&self) -> &M {
        &self.model
    }

    /// The layer with p^ = 0: Ts/2 ((1 + b^2) Sigma + 2 b^2 eps).
    fn base_layer(&self) -> f64 {
        let d = &self.design;
        let b2 = d.beta * d.beta;
        0.5 * self.model.ts() * ((1.0 + b2) * d.sigma + 2.0 * b2 * d.eps)
    }

    pub fn restart(&mut self) {
        self.phi_prev = self.base_layer();
    }

    /// Take the boundary-layer memory of `from`, a deserialized copy of
    /// this law (crate::restore): finite and at least the base layer, as
    /// `control` keeps it.
    pub fn adopt(&mut self, from: &Self) -> Result<(), String> {
        let phi = from.phi_prev;
        if !(phi.is_finite() && phi >= self.base_layer()) {
            return Err(format!(
                "DSMC boundary layer {phi:?} is not finite or below its base {:?}",
                self.base_layer()
            ));
        }
        self.phi_prev = phi;
        Ok(())
    }

    /// The boundary layer used at the last step.
    pub fn layer(&self) -> f64 {
        self.phi_prev
    }

    pub fn control(
        &mut self,
        x_hat: &State,
        xd: &State,
        xd_next: &State,
        k_next: &State,
    ) -> ControlOutput {
        let d = self.design;
        let ts = self.model.ts();
        let s = (self.c * (xd - x_hat))[0];
        let drift = self.model.drift(x_hat);
        let p = (self.c * (-drift * ts + (xd_next - xd) - k_next))[0] / (ts * self.cb); // E(25)
        let b = d.beta;
        let b2 = b * b;
        // B(40), with p^ kept inside the bracket.
        let phi = 0.5
            * ts
            * (self.cb * (b2 - 1.0) / (2.0 * b2)
                * d.mu
                * ((3.0 * b2 + 1.0) * p.abs() + (b2 - 1.0) * p * sat(s, self.phi_prev))
                + (1.0 + b2) * d.sigma
                + 2.0 * b2 * d.eps);
        // The mu-bracket can be negative when C b^ < 0; the layer must stay positive.
        let phi = phi.max(self.base_layer());
        if !phi.is_finite() {
            // p^ beyond any actuator (an estimate far from any run, e.g.
            // stepped on from a restored state): no command. NaN is the
            // pipeline's divergence (StepFault::Diverged, fmi2Discard); the
            // layer keeps its last value, one `adopt` accepts.
            return ControlOutput { u: f64::NAN, s };
        }
        let u = (b2 + 1.0) / (2.0 * b) * p
            + ((b2 - 1.0) / (2.0 * b) * p.abs() + b * d.kc / self.cb) * sat(s, phi); // E(24), E(28)
        self.phi_prev = phi;
        ControlOutput { u, s }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::models::nonlinear::{Friction, NonlinearEha, NonlinearEuler, ParameterSet};
    use nalgebra::Vector3;

    fn model() -> NonlinearEuler {
        NonlinearEuler {
            model: NonlinearEha::from_set(ParameterSet::Thesis, Friction::Tanh { lambda: 100.0 }),
            ts: 1e-3,
        }
    }

    fn design(beta: f64) -> MisawaDesign {
        MisawaDesign {
            c: [35.0, 370.0, 1.0],
            beta,
            mu: 0.5,
            kc: 6.0,
            sigma: 4.0,
            eps: 1.0,
        }
    }

    #[test]
    fn beta_one_gives_the_discrete_reaching_law() {
        // With beta = 1, K = 0 and the exact model: S_{k+1} = S_k - Ts Kc sat(S_k / phi_k).
        let m = model();
        let mut law = Misawa::new(m, design(1.0)).unwrap();
        let mut x = Vector3::new(2e-3, -0.01, 0.5);
        let xd = |k: usize| {
            let t = k as f64 * 1e-3;
            Vector3::new(0.01 * t, 0.01, 0.0)
        };
        for k in 0..300 {
            let out = law.control(&x, &xd(k), &xd(k + 1), &State::zeros());
            let phi = law.layer();
            x = m.step(&x, out.u);
            let s_next = (RowVector3::from(design(1.0).c) * (xd(k + 1) - x))[0];
            let expect = out.s - 1e-3 * 6.0 * sat(out.s, phi);
            assert!(
                (s_next - expect).abs() < 1e-9 * (1.0 + out.s.abs()),
                "k={k}: {s_next} vs {expect}"
            );
        }
        assert!((law.layer() - 1e-3 * 5.0).abs() < 1e-15); // Ts (Sigma + eps)
    }

    #[test]
    fn beta_above_one_widens_the_layer_with_p() {
        let m = model();
        let mut law = Misawa::new(m, design(1.55)).unwrap();
        let out = law.control(
            &Vector3::zeros(),
            &Vector3::new(1e-3, 0.0, 0.0),
            &Vector3::new(1e-3, 0.0, 10.0),
            &State::zeros(),
        );
        assert!(out.u.is_finite());
        assert!(law.layer() > law.base_layer());
    }

    #[test]
    fn refuses_c_orthogonal_to_b() {
        let mut d = design(1.0);
        d.c = [1.0, 1.0, 0.0];
        assert!(Misawa::new(model(), d).is_none());
    }
}
