//! Delay-aware control (beyond the seed; SPEC 5, "most tools are Jacobi").
//!
//! The seed's loops apply u_k over [t_k, t_k+1). A co-simulation master of
//! the Jacobi kind (OMSimulator, fmpy's SSP runner and container FMU) steps
//! every FMU with the inputs of the previous communication point, so the
//! plant integrates [t_k, t_k+1) with u_{k-d}, d = 1; a real-time target may
//! add more. With d known, two steps of every model-based pipeline change
//! (a discrete Smith predictor, O. J. M. Smith 1957, in the state-predictor
//! form of Astrom and Wittenmark, Computer-Controlled Systems, 3rd ed.,
//! section 7.7 "prediction of the state over the delay"):
//!
//! * the filter's prior runs on the input the plant applied, A(40)-(41),
//!   E(8), D(22) with u_{k-1-d} in place of u_{k-1}:
//!   x^_{k|k-1} = F(x^_{k-1|k-1}, u_{k-1-d});
//! * the law acts on the state the plant will have when u_k reaches it,
//!   predicted through the internal model with the inputs in flight,
//!   x^_{k+d|k} = F(..F(F(x^_{k|k}, u_{k-d}), u_{k-d+1}).., u_{k-1}),
//!   and on the reference of that sample: A(34)/(38) and E(15)/(25) with
//!   x^_{k+d|k}, x_{d,k+d}, x_{d,k+d+1} in place of x^_{k|k}, x_{d,k}, x_{d,k+1}.
//!
//! d = 0 is the seed's loop, unchanged to the bit.
//!
//! A user who drops the FMUs into a tool does not know its master order, so
//! by default d is estimated online (`DelayBank`): one steady-state Kalman
//! predictor of the measured outputs per candidate delay 0..=MAX_AUTO, each
//! on the controller's own linear model (the Euler map of its linear part)
//! driven by the same input history, shifted by its candidate. The
//! candidate whose normalised innovations are smallest explains the data
//! best: prediction-error identification of the delay, which stays
//! consistent under feedback (the innovations of the right model are
//! orthogonal to all past data; L. Ljung, System Identification, 2nd ed.,
//! 13.4), where a correlation of u with the output would be biased by the
//! loop's own reaction to noise. A switch needs the winner's score below
//! (1 - HYSTERESIS) times the current candidate's for DWELL consecutive
//! samples (hysteresis; nothing flips on one noisy stretch).

use crate::prelude::*;

use crate::models::{DiscreteModel, State};
use serde::{Deserialize, Serialize};

/// The largest delay (samples) a user can set.
pub const MAX_DELAY: usize = 3;
/// Candidates of the online estimate: 0 (Gauss-Seidel) ..= MAX_AUTO.
pub const MAX_AUTO: usize = 1;
const CANDIDATES: usize = MAX_AUTO + 1;
/// The bank's state: position, velocity, acceleration, input disturbance.
const N: usize = 4;
/// Forgetting factor of the innovation scores (time constant 1 / (1 - LAMBDA)
/// = 200 samples).
const LAMBDA: f64 = 1.0 - 1.0 / 200.0;
/// A challenger must score below (1 - HYSTERESIS) of the delay in use ...
const HYSTERESIS: f64 = 0.15;
/// ... for this many consecutive samples.
const DWELL: u32 = 50;
/// Samples before the first decision (the scores need a time constant of data).
const WARMUP: u64 = 200;
/// The delay assumed until the data say otherwise: 1, the safe side.
/// Over-compensating a loop without delay costs little, leaving a delay
/// uncompensated costs much (measured at the defaults, max |e_pos| on the
/// nominal physical / reduced / linear plants: d = 1 under Gauss-Seidel
/// 9.8e-6 / 2.1e-5 / 1.8e-5 m against 6.2e-6 / 1.3e-5 / 1.1e-5 with d = 0;
/// d = 0 under Jacobi 1.4e-4 / 2.5e-4 / 1.7e-4 m against 1.0e-5 / 2.6e-5 /
/// 2.1e-5 with d = 1), and most masters are Jacobi.
const START: usize = 1;

/// The model's inputs of the last samples, newest first: `get(j)` = u_{k-1-j}
/// at sample k (before `push(u_k)`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct InputHistory {
    u: [f64; MAX_DELAY + 1],
}

impl Default for InputHistory {
    fn default() -> Self {
        InputHistory {
            u: [0.0; MAX_DELAY + 1],
        }
    }
}

impl InputHistory {
    #[inline]
    pub fn get(&self, j: usize) -> f64 {
        self.u[j]
    }

    #[inline]
    pub fn push(&mut self, u: f64) {
        self.u.copy_within(0..MAX_DELAY, 1);
        self.u[0] = u;
    }

    pub fn values(&self) -> &[f64] {
        &self.u
    }

    /// Take the history of a restored state (checked: finite).
    pub fn adopt(&mut self, from: &InputHistory) -> Result<(), String> {
        crate::restore::finite("input history", &from.u)?;
        self.u = from.u;
        Ok(())
    }
}

/// x^_{k+d|k}: `x` (= x^_{k|k}) carried through `model` over the d inputs in
/// flight, u_{k-d} first, u_{k-1} last.
#[inline]
pub fn predict_ahead<M: DiscreteModel>(
    model: &M,
    x: &State,
    history: &InputHistory,
    d: usize,
) -> State {
    predict_ahead_keeping(model, x, history, d, &mut None)
}

/// `predict_ahead`, keeping its first step F(x^_{k|k}, u_{k-d}) (with d) in
/// `keep`: it is the next sample's prior when d stays.
#[inline]
pub fn predict_ahead_keeping<M: DiscreteModel>(
    model: &M,
    x: &State,
    history: &InputHistory,
    d: usize,
    keep: &mut Option<(usize, State)>,
) -> State {
    if d == 0 {
        *keep = None;
        return *x;
    }
    let first = model.step(x, history.get(d - 1));
    *keep = Some((d, first));
    let mut xp = first;
    for j in (0..d - 1).rev() {
        xp = model.step(&xp, history.get(j));
    }
    xp
}

/// The linear part of the controller's model as the bank uses it, with an
/// input-disturbance state w that absorbs what a linear model of the
/// nonlinear plant leaves out (friction, the pressure dynamics; slow, as the
/// controller's own disturbance estimate assumes, estimators/disturbance.rs):
/// x1' = x1 + Ts x2, x2' = x2 + Ts x3, x3' = p32 x2 + p33 x3 + g3 (u + w), w' = w.
/// What is left for the innovations is fast: the input's timing.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct BankModel {
    pub ts: f64,
    pub p32: f64,
    pub p33: f64,
    pub g3: f64,
}

impl BankModel {
    /// The Euler map of x''' = -a2 x' - a3 x'' + b u (the linear part of 2.2,
    /// or 2.1 with a2 = omega_n^2, a3 = 2 zeta omega_n, b = gain).
    pub fn new(ts: f64, a2: f64, a3: f64, b: f64) -> BankModel {
        BankModel {
            ts,
            p32: -ts * a2,
            p33: 1.0 - ts * a3,
            g3: ts * b,
        }
    }

    #[inline]
    fn step(&self, x: &[f64; N], u: f64) -> [f64; N] {
        [
            x[0] + self.ts * x[1],
            x[1] + self.ts * x[2],
            self.p32 * x[1] + self.p33 * x[2] + self.g3 * (u + x[3]),
            x[3],
        ]
    }

    /// The transition matrix of `step`.
    fn phi(&self) -> [[f64; N]; N] {
        [
            [1.0, self.ts, 0.0, 0.0],
            [0.0, 1.0, self.ts, 0.0],
            [0.0, self.p32, self.p33, self.g3],
            [0.0, 0.0, 0.0, 1.0],
        ]
    }
}

/// Online estimate of the input delay (module doc).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DelayBank {
    model: BankModel,
    /// Measured channels: 1 (position) or 2 (position and velocity).
    channels: usize,
    /// Steady-state gains K (one N-vector per channel, for the sequential
    /// scalar updates) and the inverse innovation variance of each.
    gain: [[f64; N]; 2],
    s_inv: [f64; 2],
    x: [[f64; N]; CANDIDATES],
    score: [f64; CANDIDATES],
    current: usize,
    challenger_samples: u32,
    samples: u64,
    /// Samples still to go after a gap in the measurements before the
    /// innovations are scored again: the predictors coasted through the
    /// gap, and the first innovations after it measure the gap, not the
    /// delay (a 50 ms dropout under Gauss-Seidel switched the estimate to
    /// d = 1 without this).
    settle: u32,
}

/// Samples the predictors re-converge for after a gap (`DelayBank::settle`).
const SETTLE: u32 = 100;

/// Noise model of the bank's predictors: process noise on the acceleration
/// row and on the disturbance (its random walk, rad/s per step),
/// measurement noise of the "low" sensors (SPEC 2.4: position 1e-7 m plus
/// 50 nm quantisation, velocity 1e-4 m/s bounds).
const Q_ACC: f64 = 1e-3 * 1e-3;
const Q_W: f64 = 0.3;
const R_POS: f64 = 1e-7 * 1e-7;
const R_VEL: f64 = 1e-4 * 1e-4;

impl DelayBank {
    /// `channels` = 2 when the velocity is measured, else 1. The gains come
    /// from iterating the Riccati recursion to its fixed point (done once).
    pub fn new(model: BankModel, channels: usize) -> DelayBank {
        let channels = channels.clamp(1, 2);
        let (gain, s_inv) = steady_state_gain(&model, channels);
        DelayBank {
            model,
            channels,
            gain,
            s_inv,
            x: [[0.0; N]; CANDIDATES],
            score: [0.0; CANDIDATES],
            current: START,
            challenger_samples: 0,
            samples: 0,
            settle: 0,
        }
    }

    /// The delay in use.
    pub fn current(&self) -> usize {
        self.current
    }

    /// The innovation scores, one per candidate (smaller fits better).
    pub fn scores(&self) -> &[f64; CANDIDATES] {
        &self.score
    }

    /// Fold in sample k: measurement z_k (position, velocity; non-finite =
    /// missing, nothing learnt) with the input history before u_k is pushed.
    /// Returns Some((old, new)) when the delay in use changes.
    pub fn update(&mut self, z: [f64; 2], history: &InputHistory) -> Option<(usize, usize)> {
        let m = self.model;
        let valid = z[0].is_finite() && (self.channels == 1 || z[1].is_finite());
        if !valid {
            // The predictors hold through a gap (the model's acceleration
            // row may be unstable, a3 < 0: open loop they would run away)
            // and restart from the first measurement after it.
            self.settle = SETTLE;
            return None;
        }
        if self.settle == SETTLE {
            for x in &mut self.x {
                x[..self.channels].copy_from_slice(&z[..self.channels]);
            }
        }
        for d in 0..CANDIDATES {
            let prior = m.step(&self.x[d], history.get(d));
            let mut x = prior;
            let mut j = 0.0;
            for c in 0..self.channels {
                // sequential scalar updates: channel c sees the state
                // already corrected by the channels before it
                let nu = z[c] - x[c];
                for (xi, gi) in x.iter_mut().zip(self.gain[c]) {
                    *xi += gi * nu;
                }
                j += nu * nu * self.s_inv[c];
            }
            self.x[d] = x;
            if self.settle == 0 {
                self.score[d] = LAMBDA * self.score[d] + (1.0 - LAMBDA) * j;
            }
        }
        if self.settle > 0 {
            self.settle -= 1;
            return None;
        }
        // A loop far outside any physical range (a diverging plant, an
        // edited FMU state) can overflow the scores: learn afresh.
        // (a non-finite state makes its score non-finite at once)
        if !self.score.iter().all(|v| v.is_finite()) {
            self.x = [[0.0; N]; CANDIDATES];
            self.score = [0.0; CANDIDATES];
            self.challenger_samples = 0;
            self.samples = 0;
            return None;
        }
        self.samples += 1;
        if self.samples < WARMUP {
            return None;
        }
        let best = (0..CANDIDATES)
            .min_by(|&a, &b| self.score[a].total_cmp(&self.score[b]))
            .unwrap_or(self.current);
        if best != self.current && self.score[best] < (1.0 - HYSTERESIS) * self.score[self.current]
        {
            self.challenger_samples += 1;
            if self.challenger_samples >= DWELL {
                let old = core::mem::replace(&mut self.current, best);
                self.challenger_samples = 0;
                return Some((old, best));
            }
        } else {
            self.challenger_samples = 0;
        }
        None
    }

    /// Take the dynamic state of a restored bank (checked).
    pub fn adopt(&mut self, from: &DelayBank) -> Result<(), String> {
        for x in &from.x {
            crate::restore::finite("delay-bank state", x)?;
        }
        crate::restore::finite("delay-bank scores", &from.score)?;
        if from.score.iter().any(|s| *s < 0.0) || from.current > MAX_AUTO {
            return Err(format!(
                "delay bank: delay {} or scores {:?} out of range",
                from.current, from.score
            ));
        }
        if from.challenger_samples > DWELL {
            return Err(format!(
                "delay bank: {} challenger samples, more than {DWELL}",
                from.challenger_samples
            ));
        }
        self.x = from.x;
        self.score = from.score;
        self.current = from.current;
        self.challenger_samples = from.challenger_samples;
        self.samples = from.samples;
        self.settle = from.settle.min(SETTLE);
        Ok(())
    }
}

/// Steady-state Kalman gain of the bank's model for H = the first
/// `channels` rows of I, by the Riccati recursion (sequential scalar
/// updates, so no matrix inverse), from P = Q until it settles.
fn steady_state_gain(m: &BankModel, channels: usize) -> ([[f64; N]; 2], [f64; 2]) {
    let r = [R_POS, R_VEL];
    let q = [0.0, 0.0, Q_ACC, Q_W];
    let phi = m.phi();
    let mut p = [[0.0; N]; N];
    for i in 0..N {
        p[i][i] = q[i];
    }
    let mut gain = [[0.0; N]; 2];
    let mut s_inv = [0.0; 2];
    for _ in 0..100_000 {
        // Measurement update, one channel at a time.
        let mut post = p;
        for c in 0..channels {
            let s = post[c][c] + r[c];
            let k: [f64; N] = core::array::from_fn(|i| post[i][c] / s);
            let row_c = post[c];
            for i in 0..N {
                for j in 0..N {
                    post[i][j] -= k[i] * row_c[j];
                }
            }
            gain[c] = k;
            s_inv[c] = 1.0 / s;
        }
        // Time update P = Phi P Phi^T + Q.
        let mut next = [[0.0; N]; N];
        for i in 0..N {
            for j in 0..N {
                let mut acc = 0.0;
                for a in 0..N {
                    for b in 0..N {
                        acc += phi[i][a] * post[a][b] * phi[j][b];
                    }
                }
                next[i][j] = acc + if i == j { q[i] } else { 0.0 };
            }
        }
        let settled = (0..N).all(|i| (next[i][i] - p[i][i]).abs() <= 1e-13 * p[i][i]);
        p = next;
        if settled {
            break;
        }
    }
    (gain, s_inv)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::models::noise::Prng;

    #[test]
    fn history_shifts_newest_first() {
        let mut h = InputHistory::default();
        for u in [1.0, 2.0, 3.0, 4.0, 5.0] {
            h.push(u);
        }
        assert_eq!(h.values(), &[5.0, 4.0, 3.0, 2.0]);
        assert_eq!(h.get(1), 4.0);
    }

    /// A plant that is the bank's own model, with a known delay and a
    /// random input: the bank finds the delay, for each candidate.
    #[test]
    fn the_bank_finds_the_delay_of_its_own_model() {
        let m = BankModel::new(1e-3, 39165.0, 39.53, 13.1);
        for truth in 0..=MAX_AUTO {
            let mut bank = DelayBank::new(m, 2);
            let mut rng = Prng::new(3);
            let mut x = [0.0; N];
            let mut h = InputHistory::default();
            for _ in 0..3000 {
                let z = [
                    x[0] + 5e-8 * (2.0 * rng.uniform() - 1.0),
                    x[1] + 1e-4 * (2.0 * rng.uniform() - 1.0),
                ];
                bank.update(z, &h);
                let u = 20.0 * (2.0 * rng.uniform() - 1.0);
                // the plant applies u_{k-truth} over [t_k, t_k+1)
                let applied = if truth == 0 { u } else { h.get(truth - 1) };
                x = m.step(&x, applied);
                h.push(u);
            }
            assert_eq!(bank.current(), truth, "scores {:?}", bank.scores());
        }
    }

    #[test]
    fn prediction_runs_the_inputs_in_flight_oldest_first() {
        use crate::models::linear::{LinearEha, LinearEuler};
        let m = LinearEuler::new(LinearEha::SEED, 1e-3);
        let mut h = InputHistory::default();
        h.push(1.0); // u_{k-2}
        h.push(2.0); // u_{k-1}
        let x = State::new(0.0, 0.0, 1.0);
        let by_hand = m.step(&m.step(&x, 1.0), 2.0);
        assert_eq!(predict_ahead(&m, &x, &h, 2), by_hand);
        assert_eq!(predict_ahead(&m, &x, &h, 0), x);
    }
}
