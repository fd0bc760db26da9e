//! Integral estimate of the matched input disturbance (beyond the seed).
//!
//! E(25) puts the next filter gain K_{k+1} into the equivalent control: the
//! filter's correction is the part of the motion the model did not predict,
//! and C K / (Ts C b^) is the input that would have produced it. K_{k+1} is
//! not known at step k, and using K_k in its place made the SSMCF loop
//! diverge (SPEC 4, `gain_feedforward`). The seed's model error, though, is
//! slow: a 20 % error in b or a2 gives a lumped input error that moves with
//! the trajectory, not from sample to sample. So it is estimated as a
//! disturbance observer does (the nominal model sees the law's command; the
//! plant gets the command minus the estimate):
//!   d^_k = d^_{k-1} + g C K_k / (Ts C b^),    u_k = u_law,k - d^_k,
//! with the filter predicting from u_law. Then K measures the residual
//! mismatch, d^ integrates it to zero, and 0 < g <= 1 sets how many samples
//! (about 1 / g) the estimate takes. g = 0 switches it off (the seed).
//! Every model error of the EHA enters through the acceleration row, the
//! row the input acts on, so it is matched and an input estimate can
//! cancel it.
//!
//! With an input delay d (controller_filter/delay.rs) the correction K_k
//! measures the plant's response to the input applied d samples earlier,
//! u_law,k-1-d - d^_{k-1-d}: it sees the residual against the estimate
//! applied then, not against the latest. So the observation of the
//! disturbance is y_k = d^_{k-1-d} + C K_k / (Ts C b^), and the estimate
//! filters it: d^_k = d^_{k-1} + g (C K_k / (Ts C b^) + (d^_{k-1-d} - d^_{k-1})).
//! For d = 0 the bracket is 0 and this is the update above, bit for bit;
//! without the bracket a delay puts the integrator in a loop with d samples
//! of dead time (z^2 - z + g for d = 1), which rings at the default gain
//! (measured: SSMCF on the reduced plant under a Jacobi master, 2.5e-4 m).

use crate::prelude::*;

use serde::{Deserialize, Serialize};
/// Weight of the running mean the estimate holds while the filter coasts
/// (20 samples). Measured on the default loop, SSMCF under Gauss-Seidel,
/// 50 ms sensor dropouts at 11 start times: worst 7.6e-5 m holding this
/// mean against 1.0e-4 m holding the last estimate (1/50 and 1/200: the
/// same within 1 %).
const COAST_MEAN_WEIGHT: f64 = 1.0 / 20.0;

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct InputDisturbance {
    pub gain: f64,
    value: f64,
    /// Running mean of the estimate over the samples with a correction.
    mean: f64,
    /// The filter runs on its prediction (no correction to learn from).
    coasting: bool,
}

impl InputDisturbance {
    pub fn new(gain: f64) -> Self {
        InputDisturbance {
            gain,
            value: 0.0,
            mean: 0.0,
            coasting: false,
        }
    }

    pub fn restart(&mut self) {
        self.value = 0.0;
        self.mean = 0.0;
        self.coasting = false;
    }

    /// The estimate d^ (input units).
    pub fn value(&self) -> f64 {
        self.value
    }

    /// Take over the estimate of a restored state (checked: finite).
    pub fn adopt(&mut self, from: &InputDisturbance) -> Result<(), String> {
        crate::restore::finite("disturbance estimate", &[from.value, from.mean])?;
        self.value = from.value;
        self.mean = from.mean;
        self.coasting = from.coasting;
        Ok(())
    }

    /// Fold in the filter correction C K_k; `ts_cb` = Ts C b^; `applied` is
    /// the estimate the plant's last input carried, d^_{k-1-d} (the latest
    /// estimate when there is no delay).
    /// While the filter coasts (a measurement missing or rejected:
    /// controller_filter/supervision.rs) its correction is zero and the
    /// estimate would hold its last value, which carries that sample's
    /// noise (the correction of one sample, amplified by g / (Ts C b^)):
    /// it holds its recent mean instead, from the first coasting sample on.
    pub fn coast(&mut self, coasting: bool) {
        if coasting && !self.coasting {
            self.value = self.mean;
        }
        self.coasting = coasting;
    }

    pub fn update(&mut self, c_k: f64, ts_cb: f64, applied: f64) -> f64 {
        if !self.coasting && self.gain > 0.0 {
            self.mean += COAST_MEAN_WEIGHT * (self.value - self.mean);
        }
        if self.gain > 0.0 {
            self.value += self.gain * (c_k / ts_cb + (applied - self.value));
        }
        self.value
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::misawa::{Misawa, MisawaDesign};
    use crate::estimators::svsf::{Svsf, SvsfDesign};
    use crate::estimators::Estimator;
    use crate::models::nonlinear::{Friction, NonlinearEha, NonlinearEuler, ParameterSet};
    use crate::models::{DiscreteModel, State};
    use nalgebra::{RowVector3, Vector2};

    /// A plant that is the filter's own model plus a constant input
    /// disturbance: the estimate converges to it.
    #[test]
    fn converges_to_an_injected_input_disturbance() {
        let model = NonlinearEuler {
            model: NonlinearEha::from_set(ParameterSet::Thesis, Friction::Tanh { lambda: 100.0 }),
            ts: 1e-3,
        };
        let design = SvsfDesign {
            gamma: [0.1; 3],
            psi: [2e-7, 2e-4, 0.1],
            revised: true,
            unmeasured_scale: Some(0.3),
        };
        let mut f = Svsf::new(model, design, State::zeros());
        let md = MisawaDesign {
            c: [9317.0, 141.2, 1.0],
            beta: 1.0,
            mu: 0.5,
            kc: 20.0,
            sigma: 16.0,
            eps: 2.0,
        };
        let mut law = Misawa::new(model, md).unwrap();
        let c = RowVector3::from(md.c);
        let ts_cb = 1e-3 * 13.1;
        let mut d = InputDisturbance::new(0.05);
        let injected = 7.5; // rad/s
        let mut x = State::zeros();
        let mut u_law: f64 = 0.0;
        for k in 0..4000 {
            if k > 0 {
                f.predict(u_law);
            }
            f.correct(&Vector2::new(x[0], x[1]));
            let dh = d.update((c * f.gain())[0], ts_cb, d.value());
            // Regulate to a constant 1 mm (the model is open-loop unstable).
            let xd = State::new(1e-3, 0.0, 0.0);
            u_law = law.control(&f.posterior(), &xd, &xd, &State::zeros()).u;
            let u = u_law - dh;
            x = model.step(&x, u + injected);
        }
        assert!(
            (d.value() - injected).abs() < 0.01 * injected,
            "estimate {} vs injected {injected}",
            d.value()
        );
        let mut off = InputDisturbance::new(0.0);
        assert_eq!(off.update(1.0, ts_cb, 0.0), 0.0);
    }
}
