//! Coulomb-friction compensation at the reference's velocity reversals
//! (beyond the seed; SPEC 5.2 checked fact). The reduced model (2.3) is the
//! derivative of the physical one with the derivative of sign(v) dropped
//! (B(8)), so it never sees what the physical plant does when v changes
//! sign: the Coulomb force a3f sgn(v) flips by 2 a3f, an acceleration step of
//! 2 a3f / M (4.6 m/s^2 on the thesis' EHA). Feedback alone rebuilds the
//! missing pressure only after an error has built up; the error of the
//! default loop on the physical plant sits right after each reversal.
//!
//! The reference's reversal instants are known one sample ahead (x_{d,k+1}
//! is generated inside the controller), so the pressure step the flip needs
//! is fed forward: when sgn(v_{d,k+1}) differs from the last non-zero sign
//! s_old, the input gets the extra pump-angle impulse
//!   integral u dt = (a3f / M) (s_new - s_old) / b^
//! (b^ the model's input gain, m/s^3 per rad/s: b^ integral u dt is the
//! acceleration the pressure step produces), spread evenly over `samples`
//! samples so that a pump-speed limit can follow it. From rest (s_old = 0) the
//! impulse is half a reversal's: the breakaway force a3f alone.
//! The filter does not see this input (it cancels a force its model does not
//! contain), see `ControllerFilter`.

use crate::prelude::*;

use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReversalCompensation {
    /// a3f / M, m/s^2 (0: off).
    pub coulomb_acc: f64,
    /// Samples the impulse is spread over (>= 1).
    pub samples: u32,
    /// Input gain b^ of the controller's model.
    pub b: f64,
    pub ts: f64,
    last_sign: f64,
    remaining: u32,
    level: f64,
}

fn sign(v: f64) -> f64 {
    if v > 0.0 {
        1.0
    } else if v < 0.0 {
        -1.0
    } else {
        0.0
    }
}

impl ReversalCompensation {
    pub fn new(coulomb_acc: f64, samples: u32, b: f64, ts: f64) -> Self {
        ReversalCompensation {
            coulomb_acc,
            samples: samples.max(1),
            b,
            ts,
            last_sign: 0.0,
            remaining: 0,
            level: 0.0,
        }
    }

    /// Change the gains, keeping the reversal state.
    pub fn retune(&mut self, coulomb_acc: f64, samples: u32) {
        self.coulomb_acc = coulomb_acc;
        self.samples = samples.max(1);
    }

    pub fn restart(&mut self) {
        (self.last_sign, self.remaining, self.level) = (0.0, 0, 0.0);
    }

    /// Take over the reversal state of a restored state (checked).
    pub fn adopt(&mut self, from: &ReversalCompensation) -> Result<(), String> {
        if ![-1.0, 0.0, 1.0].contains(&from.last_sign) {
            return Err(format!(
                "reversal sign {:?} is not -1, 0 or 1",
                from.last_sign
            ));
        }
        if from.remaining > self.samples {
            return Err(format!(
                "reversal impulse has {} samples to go, more than friction_comp_samples = {}",
                from.remaining, self.samples
            ));
        }
        crate::restore::finite("reversal impulse level", &[from.level])?;
        (self.last_sign, self.remaining, self.level) = (from.last_sign, from.remaining, from.level);
        Ok(())
    }

    /// The feedforward input of sample k, given the reference velocity of the
    /// next sample v_{d,k+1}.
    pub fn update(&mut self, vd_next: f64) -> f64 {
        let s = sign(vd_next);
        if s != 0.0 && s != self.last_sign {
            let impulse = self.coulomb_acc * (s - self.last_sign) / self.b;
            self.level = impulse / (self.samples as f64 * self.ts);
            self.remaining = self.samples;
            self.last_sign = s;
        }
        if self.remaining > 0 {
            self.remaining -= 1;
            self.level
        } else {
            0.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn impulse_is_the_pressure_step_of_the_flip() {
        // b^ = 13.1, a3f / M = 2.3: a reversal needs 2 * 2.3 / 13.1 rad.
        let mut c = ReversalCompensation::new(2.3, 2, 13.1, 1e-3);
        let start: f64 = (0..5).map(|_| c.update(0.01)).sum::<f64>() * 1e-3;
        assert!((start - 2.3 / 13.1).abs() < 1e-12, "from rest: {start}");
        let vs = [0.01, 0.0, -1e-9, -0.01, -0.01, -0.01];
        let u: Vec<f64> = vs.iter().map(|&v| c.update(v)).collect();
        assert_eq!(u[0], 0.0);
        assert_eq!(u[1], 0.0); // zero velocity is not a sign
        assert!((u[2] + 2.0 * 2.3 / 13.1 / 2e-3).abs() < 1e-9);
        assert_eq!(u[2], u[3]); // spread over two samples
        assert_eq!(u[4], 0.0);
        let mut off = ReversalCompensation::new(0.0, 1, 13.1, 1e-3);
        assert!(vs.iter().all(|&v| off.update(v) == 0.0));
    }
}
