//! State-variable filter (Young's SVF, the classic route to continuous-time
//! identification from sampled data): every signal w of the model equation
//! is passed through the same stable filter L(s) = lambda^3 / (s + lambda)^3,
//! whose states give L w, s L w and s^2 L w without differentiating noisy
//! data. The filter is discretised exactly at the log's period for the way
//! each signal behaves between samples:
//! * the pump command is held by the controller (zero-order hold, exact);
//! * measured smooth signals are reconstructed by the cubic through the
//!   four nearest samples. A first-order hold would not do: its gain error
//!   sinc^2(omega Ts / 2) ~ 1 - (omega Ts)^2 / 12 (1.3e-3 at 20 Hz and 1 kHz)
//!   hits the velocity regressors and not the held input, and 1e-3 of the
//!   a2 x2 term is as large as the whole a12 and a13 friction terms (found
//!   on noise-free logs: a13 came out at 60 % of the truth);
//! * sgn(v) is a step at the crossing instant, located by linear
//!   interpolation of v between the samples of opposite sign.

use nalgebra::{Matrix3, Matrix4, Vector3};

/// How a signal behaves between its samples.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Hold {
    /// Held constant over [t_k, t_k+1): the pump command.
    Zero,
    /// The cubic through samples k-1 .. k+2: measured smooth signals.
    Cubic,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Svf {
    pub lambda: f64,
    pub ts: f64,
    a: Matrix3<f64>,
    ad: Matrix3<f64>,
    /// gamma[j] = int_0^Ts e^{A (Ts - tau)} B (tau / Ts)^j dtau, j = 0..3
    gamma: [Vector3<f64>; 4],
}

/// Filtered signal: out[k] = (L w, s L w, s^2 L w) at t_k.
pub type Filtered = Vec<[f64; 3]>;

/// Power-basis coefficients in s = (t - t_k) / Ts of the cubic through
/// (-1, w[k-1]), (0, w[k]), (1, w[k+1]), (2, w[k+2]) (indices clamped).
fn cubic(w: &[f64], k: usize) -> [f64; 4] {
    let n = w.len();
    let at = |i: isize| w[i.clamp(0, n as isize - 1) as usize];
    let k = k as isize;
    let (m, z, p, q) = (at(k - 1), at(k), at(k + 1), at(k + 2));
    [
        z,
        -m / 3.0 - z / 2.0 + p - q / 6.0,
        m / 2.0 - z + p / 2.0,
        -m / 6.0 + z / 2.0 - p / 2.0 + q / 6.0,
    ]
}

impl Svf {
    /// Cut-off `lambda` (rad/s), period `ts`.
    pub fn new(lambda: f64, ts: f64) -> Svf {
        // Companion form of (s + lambda)^3 = s^3 + 3 l s^2 + 3 l^2 s + l^3;
        // state (L w, s L w, s^2 L w), input lambda^3 w.
        let l = lambda;
        let a = Matrix3::new(
            0.0,
            1.0,
            0.0, //
            0.0,
            0.0,
            1.0, //
            -l * l * l,
            -3.0 * l * l,
            -3.0 * l,
        );
        let ad = (a * ts).exp();
        // 10-point Gauss-Legendre on [0, Ts]: the integrands are smooth
        // (lambda Ts < 2) and of low degree in tau; exact to rounding.
        const X: [f64; 5] = [
            0.148_874_338_981_631_2,
            0.433_395_394_129_247_2,
            0.679_409_568_299_024_4,
            0.865_063_366_688_984_5,
            0.973_906_528_517_171_7,
        ];
        const W: [f64; 5] = [
            0.295_524_224_714_752_9,
            0.269_266_719_309_996_4,
            0.219_086_362_515_982,
            0.149_451_349_150_580_6,
            0.066_671_344_308_688_1,
        ];
        let b = Vector3::new(0.0, 0.0, l * l * l);
        let mut gamma = [Vector3::zeros(); 4];
        for (x, w) in X.iter().zip(W) {
            for sx in [-x, *x] {
                let s = 0.5 * (1.0 + sx); // tau / Ts
                let e = (a * (ts * (1.0 - s))).exp() * b;
                for (j, g) in gamma.iter_mut().enumerate() {
                    *g += e * (0.5 * ts * w * s.powi(j as i32));
                }
            }
        }
        Svf {
            lambda,
            ts,
            a,
            ad,
            gamma,
        }
    }

    /// Filter a whole signal from a zero initial state.
    pub fn filter(&self, w: &[f64], hold: Hold) -> Filtered {
        let mut x = Vector3::zeros();
        let mut out = Vec::with_capacity(w.len());
        for k in 0..w.len() {
            out.push([x[0], x[1], x[2]]);
            x = self.ad * x
                + match hold {
                    Hold::Zero => self.gamma[0] * w[k],
                    Hold::Cubic => {
                        let c = cubic(w, k);
                        (0..4).map(|j| self.gamma[j] * c[j]).sum::<Vector3<f64>>()
                    }
                };
        }
        out
    }

    /// Filter sgn(v(t)) for the sampled velocity v: between samples of the
    /// same sign the sign is constant; between samples of opposite sign it
    /// switches at the zero of the linear interpolant.
    pub fn filter_sign(&self, v: &[f64]) -> Filtered {
        let sg = |x: f64| crate::models::sgn(x);
        let mut x = Vector3::zeros();
        let mut out = Vec::with_capacity(v.len());
        for k in 0..v.len() {
            out.push([x[0], x[1], x[2]]);
            let (s0, s1) = (sg(v[k]), sg(v.get(k + 1).copied().unwrap_or(v[k])));
            x = self.ad * x
                + if s0 == s1 || s0 == 0.0 || s1 == 0.0 {
                    self.gamma[0] * if s0 != 0.0 { s0 } else { s1 }
                } else {
                    // s0 over [0, theta Ts), s1 over [theta Ts, Ts).
                    let theta = v[k] / (v[k] - v[k + 1]);
                    let late = self.step_response((1.0 - theta) * self.ts);
                    self.gamma[0] * s0 + late * (s1 - s0)
                };
        }
        out
    }

    /// int_0^h e^{A sigma} B dsigma (the response to a unit step applied h
    /// before the end of the sample).
    fn step_response(&self, h: f64) -> Vector3<f64> {
        let mut m = Matrix4::zeros();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.a);
        m[(2, 3)] = self.lambda.powi(3);
        let e = (m * h).exp();
        e.fixed_view::<3, 1>(0, 3).into_owned()
    }

    /// Samples after which a disturbance of the filter state has decayed
    /// to 1e-4: (lambda t)^2 e^{-lambda t} / 2 < 1e-4 for lambda t > 15.
    pub fn settle_samples(&self) -> usize {
        (15.0 / (self.lambda * self.ts)).ceil() as usize
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn filtered_derivatives_of_a_sine_match_the_transfer_function() {
        // w = sin(omega t): in steady state L w = |L| sin(omega t + arg L)
        // and s L w its exact derivative (cubic reconstruction: error O((omega Ts)^4)).
        let (lambda, ts, omega) = (300.0, 1e-3, 60.0);
        let f = Svf::new(lambda, ts);
        let n = 4000;
        let w: Vec<f64> = (0..n).map(|k| (omega * k as f64 * ts).sin()).collect();
        let y = f.filter(&w, Hold::Cubic);
        // L(j omega) = lambda^3 / (j omega + lambda)^3
        let (re, im) = (lambda, omega);
        let mag = (lambda / (re * re + im * im).sqrt()).powi(3);
        let arg = -3.0 * im.atan2(re);
        for k in [3000, 3500, 3999] {
            let t = k as f64 * ts;
            let l = mag * (omega * t + arg).sin();
            let sl = mag * omega * (omega * t + arg).cos();
            let s2l = -mag * omega * omega * (omega * t + arg).sin();
            assert!((y[k][0] - l).abs() < 1e-7, "{} vs {l}", y[k][0]);
            assert!((y[k][1] - sl).abs() < 1e-7 * omega, "{} vs {sl}", y[k][1]);
            assert!(
                (y[k][2] - s2l).abs() < 1e-7 * omega * omega,
                "{} vs {s2l}",
                y[k][2]
            );
        }
    }

    #[test]
    fn zero_hold_is_exact_for_a_held_step() {
        // A unit step held from t = 0: L w = 1 - e^{-l t}(1 + l t + (l t)^2 / 2).
        let (lambda, ts) = (200.0, 1e-3);
        let y = Svf::new(lambda, ts).filter(&[1.0; 50], Hold::Zero);
        for (k, yk) in y.iter().enumerate() {
            let lt = lambda * k as f64 * ts;
            let exact = 1.0 - (-lt).exp() * (1.0 + lt + lt * lt / 2.0);
            assert!((yk[0] - exact).abs() < 1e-12, "k={k}: {} vs {exact}", yk[0]);
        }
    }
}

#[cfg(test)]
mod sign_tests {
    use super::*;

    #[test]
    fn sign_step_at_the_interpolated_crossing() {
        // v crosses zero at t = 10.25 Ts: L[sgn v] equals the response of a
        // unit step of height 2 applied at 10.25 Ts to a start at -1.
        let (lambda, ts) = (250.0, 1e-3);
        let f = Svf::new(lambda, ts);
        let v: Vec<f64> = (0..60).map(|k| (k as f64 - 10.25) * 1e-3).collect();
        let y = f.filter_sign(&v);
        let u = |t: f64| {
            if t <= 0.0 {
                0.0
            } else {
                let lt = lambda * t;
                1.0 - (-lt).exp() * (1.0 + lt + lt * lt / 2.0)
            }
        };
        for (k, yk) in y.iter().enumerate() {
            let t = k as f64 * ts;
            let exact = -u(t) + 2.0 * u(t - 10.25 * ts);
            assert!((yk[0] - exact).abs() < 1e-12, "k={k}: {} vs {exact}", yk[0]);
        }
    }
}
