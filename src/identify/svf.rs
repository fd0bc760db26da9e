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
use std::collections::HashMap;

/// How a signal behaves between its samples.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Hold {
    /// Held constant over [t_k, t_k+1): the pump command.
    Zero,
    /// The cubic through samples k-1 .. k+2: measured smooth signals.
    Cubic,
}

/// 10-point Gauss-Legendre nodes (+-X) and weights on [-1, 1].
const GL_X: [f64; 5] = [
    0.148_874_338_981_631_2,
    0.433_395_394_129_247_2,
    0.679_409_568_299_024_4,
    0.865_063_366_688_984_5,
    0.973_906_528_517_171_7,
];
const GL_W: [f64; 5] = [
    0.295_524_224_714_752_9,
    0.269_266_719_309_996_4,
    0.219_086_362_515_982,
    0.149_451_349_150_580_6,
    0.066_671_344_308_688_1,
];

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
    cubic_through(at(k - 1), at(k), at(k + 1), at(k + 2))
}

/// The cubic through (-1, m), (0, z), (1, p), (2, q), power basis.
pub fn cubic_through(m: f64, z: f64, p: f64, q: f64) -> [f64; 4] {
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
        // Companion form of (s + lambda)^3 = s^3 + 3 l s^2 + 3 l^2 s + l^3
        // in the scaled state (L w, s L w / l, s^2 L w / l^2), input l w:
        // every entry of A is O(l), so e^{A Ts} is computed to rounding (the
        // unscaled form has l^3 Ts = 3e4 next to 1 and loses digits).
        let l = lambda;
        #[rustfmt::skip]
        let a = Matrix3::new(
            0.0, l, 0.0,
            0.0, 0.0, l,
            -l, -3.0 * l, -3.0 * l,
        );
        let ad = (a * ts).exp();
        // 10-point Gauss-Legendre on [0, Ts]: the integrands are smooth
        // (lambda Ts < 2) and of low degree in tau; exact to rounding.
        let b = Vector3::new(0.0, 0.0, l);
        let mut gamma = [Vector3::zeros(); 4];
        for (x, w) in GL_X.iter().zip(GL_W) {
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
            out.push(self.unscale(&x));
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
        self.filter_sign_with(v, &HashMap::new())
    }

    /// `filter` with the input over some samples given explicitly: `special`
    /// maps a sample k to the state increment of [t_k, t_k+1] (from
    /// `input_on`), used instead of the hold's.
    pub fn filter_with(
        &self,
        w: &[f64],
        hold: Hold,
        special: &HashMap<usize, Vector3<f64>>,
    ) -> Filtered {
        let mut x = Vector3::zeros();
        let mut out = Vec::with_capacity(w.len());
        for k in 0..w.len() {
            out.push(self.unscale(&x));
            x = self.ad * x
                + match (special.get(&k), hold) {
                    (Some(g), _) => *g,
                    (None, Hold::Zero) => self.gamma[0] * w[k],
                    (None, Hold::Cubic) => {
                        let c = cubic(w, k);
                        (0..4).map(|j| self.gamma[j] * c[j]).sum::<Vector3<f64>>()
                    }
                };
        }
        out
    }

    /// e^{A t}: the characteristic polynomial of A is (s + lambda)^3, so
    /// N = A + lambda I is nilpotent (N^3 = 0) and
    /// e^{A t} = e^{-lambda t} (I + N t + (N t)^2 / 2) exactly.
    fn exp_at(&self, t: f64) -> Matrix3<f64> {
        let nt = (self.a + Matrix3::identity() * self.lambda) * t;
        (Matrix3::identity() + nt + nt * nt * 0.5) * libm::exp(-self.lambda * t)
    }

    /// The state increment over one sample from the input f(sigma), sigma =
    /// (t - t_k) / Ts, applied on sigma in [s0, s1] (0 <= s0 <= s1 <= 1):
    /// int e^{A (Ts - t)} B f(t / Ts) dt over [s0 Ts, s1 Ts], by 10-point
    /// Gauss-Legendre (f smooth on [s0, s1]: exact to rounding for
    /// polynomials of low degree, as the gammas).
    pub fn input_on(&self, f: impl Fn(f64) -> f64, s0: f64, s1: f64) -> Vector3<f64> {
        let b = Vector3::new(0.0, 0.0, self.lambda);
        let (mid, half) = (0.5 * (s0 + s1), 0.5 * (s1 - s0));
        let mut g = Vector3::zeros();
        if half <= 0.0 {
            return g;
        }
        for (x, w) in GL_X.iter().zip(GL_W) {
            for sx in [-x, *x] {
                let s = mid + half * sx;
                g += self.exp_at(self.ts * (1.0 - s)) * b * (f(s) * w * half * self.ts);
            }
        }
        g
    }

    /// `filter_sign` with the crossing instants of some samples given:
    /// `crossing` maps k to theta, the switch at t_k + theta Ts, used
    /// instead of the linear interpolation.
    pub fn filter_sign_with(&self, v: &[f64], crossing: &HashMap<usize, f64>) -> Filtered {
        let sg = |x: f64| crate::models::sgn(x);
        let mut x = Vector3::zeros();
        let mut out = Vec::with_capacity(v.len());
        for k in 0..v.len() {
            out.push(self.unscale(&x));
            let (s0, s1) = (sg(v[k]), sg(v.get(k + 1).copied().unwrap_or(v[k])));
            x = self.ad * x
                + if s0 == s1 || s0 == 0.0 || s1 == 0.0 {
                    self.gamma[0] * if s0 != 0.0 { s0 } else { s1 }
                } else {
                    // s0 over [0, theta Ts), s1 over [theta Ts, Ts).
                    let theta = crossing
                        .get(&k)
                        .copied()
                        .unwrap_or(v[k] / (v[k] - v[k + 1]));
                    let late = self.step_response((1.0 - theta) * self.ts);
                    self.gamma[0] * s0 + late * (s1 - s0)
                };
        }
        out
    }

    fn unscale(&self, x: &Vector3<f64>) -> [f64; 3] {
        [x[0], x[1] * self.lambda, x[2] * self.lambda * self.lambda]
    }

    /// int_0^h e^{A sigma} B dsigma (the response to a unit step applied h
    /// before the end of the sample).
    fn step_response(&self, h: f64) -> Vector3<f64> {
        let mut m = Matrix4::zeros();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.a);
        m[(2, 3)] = self.lambda;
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
        let w: Vec<f64> = (0..n).map(|k| libm::sin(omega * k as f64 * ts)).collect();
        let y = f.filter(&w, Hold::Cubic);
        // L(j omega) = lambda^3 / (j omega + lambda)^3
        let (re, im) = (lambda, omega);
        let mag = (lambda / (re * re + im * im).sqrt()).powi(3);
        let arg = -3.0 * libm::atan2(im, re);
        // (not the last two samples: the cubic clamps at the end)
        for k in [3000, 3500, 3990] {
            let t = k as f64 * ts;
            let l = mag * libm::sin(omega * t + arg);
            let sl = mag * omega * libm::cos(omega * t + arg);
            let s2l = -mag * omega * omega * libm::sin(omega * t + arg);
            // Measured relative errors with the cubic reconstruction: 5e-6
            // on L w (a first-order hold: (omega Ts)^2 / 12 = 3e-4), 2e-4 on
            // the derivative channels (the piecewise cubic's slope is
            // O((omega Ts)^3) accurate).
            assert!((y[k][0] - l).abs() < 2e-5, "{} vs {l}", y[k][0]);
            assert!((y[k][1] - sl).abs() < 5e-4 * omega, "{} vs {sl}", y[k][1]);
            assert!(
                (y[k][2] - s2l).abs() < 5e-4 * omega * omega,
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
            let exact = 1.0 - libm::exp(-lt) * (1.0 + lt + lt * lt / 2.0);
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
                1.0 - libm::exp(-lt) * (1.0 + lt + lt * lt / 2.0)
            }
        };
        for (k, yk) in y.iter().enumerate() {
            let t = k as f64 * ts;
            let exact = -u(t) + 2.0 * u(t - 10.25 * ts);
            assert!((yk[0] - exact).abs() < 1e-12, "k={k}: {} vs {exact}", yk[0]);
        }
    }
}

#[cfg(test)]
mod piece_tests {
    use super::*;

    #[test]
    fn input_on_a_cubic_is_the_cubic_hold() {
        let f = Svf::new(2.0 * std::f64::consts::PI * 60.0, 1e-3);
        let q = [0.3, -1.2, 0.7, 2.1];
        let p = |x: f64| q[0] + x * (q[1] + x * (q[2] + x * q[3]));
        let hold: Vector3<f64> = (0..4).map(|j| f.gamma[j] * q[j]).sum();
        let whole = f.input_on(p, 0.0, 1.0);
        let split = f.input_on(p, 0.0, 0.37) + f.input_on(p, 0.37, 1.0);
        eprintln!("{hold:?} {whole:?} {split:?}");
        assert!((whole - hold).norm() < 1e-12 * hold.norm());
        assert!((split - hold).norm() < 1e-12 * hold.norm());
        let e = f.exp_at(f.ts);
        assert!((e - f.ad).norm() < 1e-12, "{e} {}", f.ad);
    }
}

#[cfg(test)]
mod g_tests {
    use super::*;

    #[test]
    fn g_reconstructions() {
        let ts = 1e-3;
        let f = Svf::new(2.0 * std::f64::consts::PI * 60.0, ts);
        let amp: f64 = std::env::var("AMP")
            .map(|x| x.parse().unwrap())
            .unwrap_or(0.01);
        let (om, ph) = (2.0 * std::f64::consts::PI * 10.0, 0.3);
        let vt = |t: f64| amp * libm::sin(om * t + ph);
        let n = 400;
        let v: Vec<f64> = (0..n).map(|k| vt(k as f64 * ts)).collect();
        let g: Vec<f64> = v.iter().map(|x| 0.5 * x * x.abs()).collect();
        let kc = (200..n).find(|&k| v[k] * v[k + 1] < 0.0).unwrap();
        eprintln!("crossing at {kc} {} {}", v[kc], v[kc + 1]);
        let std = f.filter(&g, Hold::Cubic);
        let mut exact = HashMap::new();
        let mut rec = HashMap::new();
        for k in 1..n - 2 {
            let mut e = Vector3::zeros();
            for i in 0..64 {
                let (a, b) = (i as f64 / 64.0, (i + 1) as f64 / 64.0);
                e += f.input_on(
                    |x| {
                        let y = vt((k as f64 + x) * ts);
                        0.5 * y * y.abs()
                    },
                    a,
                    b,
                );
            }
            exact.insert(k, e);
            let q = cubic(&v, k);
            let p = move |x: f64| q[0] + x * (q[1] + x * (q[2] + x * q[3]));
            let mut r = Vector3::zeros();
            for i in 0..64 {
                let (a, b) = (i as f64 / 64.0, (i + 1) as f64 / 64.0);
                r += f.input_on(|x| 0.5 * p(x) * p(x).abs(), a, b);
            }
            if std::env::var("MIXALL").is_ok() || (k as i64 - kc as i64).abs() <= 1 {
                rec.insert(k, r);
            }
        }
        let ex = f.filter_with(&g, Hold::Cubic, &exact);
        let re = f.filter_with(&g, Hold::Cubic, &rec);
        let mut e_std = [0.0; 3];
        let mut e_rec = [0.0; 3];
        for k in kc - 2..kc + 25 {
            for c in 0..3 {
                e_std[c] = f64::max(e_std[c], (std[k][c] - ex[k][c]).abs());
                e_rec[c] = f64::max(e_rec[c], (re[k][c] - ex[k][c]).abs());
            }
        }
        eprintln!("std {e_std:?}\nrec {e_rec:?}\nscale {:?}", ex[200]);
    }
}
