//! PID on the measured position with a second-order low-pass derivative
//! filter (A section 7: cut-off 2.25 Hz; the seed gives no PID gains):
//!   u = Kp e + Ki sum(e) Ts + Kd D_f(e),
//!   D_f(s) = s wc^2 / (s^2 + 2 zeta wc s + wc^2), zeta = 1/sqrt(2),
//! discretised by the bilinear (Tustin) transform.

use crate::prelude::*;

use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PidGains {
    pub kp: f64,
    pub ki: f64,
    pub kd: f64,
    /// Derivative-filter cut-off, Hz.
    pub filter_hz: f64,
}

/// y = (n0 + n1 z^-1 + n2 z^-2) / (1 + d1 z^-1 + d2 z^-2) x, direct form I.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Biquad {
    pub n: [f64; 3],
    pub d: [f64; 2],
    x1: f64,
    x2: f64,
    y1: f64,
    y2: f64,
}

impl Biquad {
    /// Tustin discretisation of (b0 s^2 + b1 s + b2) / (s^2 + a1 s + a2).
    pub fn tustin(b: [f64; 3], a1: f64, a2: f64, ts: f64) -> Biquad {
        let k = 2.0 / ts;
        let k2 = k * k;
        let den0 = k2 + a1 * k + a2;
        let n = [
            (b[0] * k2 + b[1] * k + b[2]) / den0,
            (2.0 * b[2] - 2.0 * b[0] * k2) / den0,
            (b[0] * k2 - b[1] * k + b[2]) / den0,
        ];
        let d = [(2.0 * a2 - 2.0 * k2) / den0, (k2 - a1 * k + a2) / den0];
        Biquad {
            n,
            d,
            x1: 0.0,
            x2: 0.0,
            y1: 0.0,
            y2: 0.0,
        }
    }

    pub fn filter(&mut self, x: f64) -> f64 {
        let y = self.n[0] * x + self.n[1] * self.x1 + self.n[2] * self.x2
            - self.d[0] * self.y1
            - self.d[1] * self.y2;
        (self.x2, self.x1, self.y2, self.y1) = (self.x1, x, self.y1, y);
        y
    }

    pub fn reset(&mut self) {
        (self.x1, self.x2, self.y1, self.y2) = (0.0, 0.0, 0.0, 0.0);
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Pid {
    pub gains: PidGains,
    ts: f64,
    integral: f64,
    derivative: Biquad,
}

impl Pid {
    pub fn new(gains: PidGains, ts: f64) -> Pid {
        let wc = 2.0 * core::f64::consts::PI * gains.filter_hz;
        let zeta = core::f64::consts::FRAC_1_SQRT_2;
        let derivative = Biquad::tustin([0.0, wc * wc, 0.0], 2.0 * zeta * wc, wc * wc, ts);
        Pid {
            gains,
            ts,
            integral: 0.0,
            derivative,
        }
    }

    pub fn derivative_filter(&self) -> &Biquad {
        &self.derivative
    }

    /// Gains change between steps without losing the filter or integral state.
    pub fn retune(&mut self, gains: PidGains) {
        let states = (self.integral, self.derivative);
        let filter_changed = gains.filter_hz != self.gains.filter_hz;
        *self = Pid::new(gains, self.ts);
        self.integral = states.0;
        if !filter_changed {
            self.derivative = states.1;
        }
    }

    pub fn control(&mut self, e: f64) -> f64 {
        let d = self.derivative.filter(e);
        let u = self.gains.kp * e + self.gains.ki * self.integral + self.gains.kd * d;
        self.integral += e * self.ts;
        u
    }

    /// Anti-windup by conditional integration: the command of the last
    /// `control(e)` was limited by `excess` (wanted minus sent); the
    /// integral step it took is taken back when it pushed further into the
    /// limit (the error and the excess of the same sign, for Ki > 0).
    pub fn anti_windup(&mut self, e: f64, excess: f64) {
        if e * excess * self.gains.ki > 0.0 {
            self.integral -= e * self.ts;
        }
    }

    pub fn restart(&mut self) {
        self.integral = 0.0;
        self.derivative.reset();
    }

    /// Take the integral and derivative-filter memories of `from`, a
    /// deserialized copy of this controller (crate::restore).
    pub fn adopt(&mut self, from: &Self) -> Result<(), String> {
        let d = &from.derivative;
        crate::restore::finite("PID integral", &[from.integral])?;
        crate::restore::finite("PID derivative-filter memory", &[d.x1, d.x2, d.y1, d.y2])?;
        self.integral = from.integral;
        (self.derivative.x1, self.derivative.x2) = (d.x1, d.x2);
        (self.derivative.y1, self.derivative.y2) = (d.y1, d.y2);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derivative_filter_differentiates_a_slow_ramp() {
        // Below cut-off the filter is a differentiator: ramp slope 0.5 -> 0.5.
        let mut pid = Pid::new(
            PidGains {
                kp: 0.0,
                ki: 0.0,
                kd: 1.0,
                filter_hz: 2.25,
            },
            1e-3,
        );
        let mut y = 0.0;
        for k in 0..20000 {
            y = pid.control(0.5 * k as f64 * 1e-3);
        }
        assert!((y - 0.5).abs() < 1e-6, "{y}");
    }

    #[test]
    fn tustin_dc_gain_matches_continuous() {
        // Low-pass 1 / (s^2 + s + 4): DC gain 1/4 at z = 1.
        let q = Biquad::tustin([0.0, 0.0, 1.0], 1.0, 4.0, 1e-2);
        let dc = (q.n[0] + q.n[1] + q.n[2]) / (1.0 + q.d[0] + q.d[1]);
        assert!((dc - 0.25).abs() < 1e-12);
    }

    #[test]
    fn proportional_and_integral_terms_by_hand() {
        let mut pid = Pid::new(
            PidGains {
                kp: 2.0,
                ki: 10.0,
                kd: 0.0,
                filter_hz: 2.25,
            },
            1e-3,
        );
        assert_eq!(pid.control(1.0), 2.0); // integral still 0
        assert_eq!(pid.control(1.0), 2.0 + 10.0 * 1e-3);
    }
}
