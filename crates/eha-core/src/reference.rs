//! Reference trajectories x_d = (position, velocity, acceleration), SPEC 4.
//!
//! Every generated reference satisfies the model's own kinematic Euler rows
//! x_{d,k+1} = x_{d,k} + Ts v_{d,k}, v_{d,k+1} = v_{d,k} + Ts a_{d,k}, so that a
//! noise-free model-based SMC cancels to rounding error (SPEC 4 checked fact:
//! analytic references leave an error floor of about 1e-5 m).
//! * acceleration-defined references (periodic, quasi-step) integrate a_d
//!   with those rows;
//! * position-defined references (sine) take x_d at the samples and form v_d
//!   and a_d as forward differences, which satisfies the rows exactly.
//!
//! With an external reference the next sample is extrapolated one step by the
//! same rows: x_{d,k+1} ~ (x + Ts v, v + Ts a, a).

use crate::prelude::*;

use crate::models::State;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum ReferenceKind {
    /// The seed's periodic input: square-wave acceleration, triangle
    /// velocity, zero velocity at t = 0, T/2, T, ...; peak position `amplitude`.
    Periodic {
        amplitude: f64,
        period: f64,
    },
    /// amplitude sin(2 pi t / period).
    Sine {
        amplitude: f64,
        period: f64,
    },
    /// Smooth step to `amplitude` from bang-bang acceleration over `rise`.
    QuasiStep {
        amplitude: f64,
        rise: f64,
    },
    Constant {
        value: f64,
    },
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Reference {
    kind: ReferenceKind,
    ts: f64,
    k: u64,
    current: State,
    next: State,
    /// x_{d,k+2} .. x_{d,k+1+LATER}: the look-ahead of a law that acts on
    /// the state its input will meet (controller_filter::delay), kept
    /// current by `advance` at the cost of one successor per sample.
    later: [State; LATER],
}

/// Samples beyond x_{d,k+1} kept ahead (the largest input delay + 1).
const LATER: usize = crate::controller_filter::delay::MAX_DELAY;

impl Reference {
    pub fn new(kind: ReferenceKind, ts: f64) -> Reference {
        let mut r = Reference {
            kind,
            ts,
            k: 0,
            current: State::zeros(),
            next: State::zeros(),
            later: [State::zeros(); LATER],
        };
        r.restart();
        r
    }

    pub fn restart(&mut self) {
        self.k = 0;
        self.current = match self.kind {
            ReferenceKind::Sine { .. } => self.sampled(0),
            ReferenceKind::Constant { value } => Vector3::new(value, 0.0, 0.0),
            _ => Vector3::new(0.0, 0.0, self.acceleration(0)),
        };
        self.fill_ahead();
    }

    /// next and later from current, in order (each the successor of the one before).
    fn fill_ahead(&mut self) {
        self.next = self.successor_of(&self.current, self.k);
        let mut x = self.next;
        for j in 0..LATER {
            x = self.successor_of(&x, self.k + 1 + j as u64);
            self.later[j] = x;
        }
    }

    /// Take the position in the trajectory of `from`, a deserialized copy
    /// of this reference (crate::restore). A position-defined or constant
    /// reference is recomputed from the sample index; an integrated one
    /// keeps its finite integrated state and recomputes the successor.
    pub fn adopt(&mut self, from: &Self) -> Result<(), String> {
        self.k = from.k;
        match self.kind {
            ReferenceKind::Sine { .. } => self.current = self.sampled(self.k),
            ReferenceKind::Constant { .. } => {}
            _ => {
                crate::restore::finite("reference state", from.current.as_slice())?;
                self.current = from.current;
            }
        }
        self.fill_ahead();
        Ok(())
    }

    /// x_{d,k}
    pub fn current(&self) -> State {
        self.current
    }

    /// x_{d,k+1}
    pub fn next(&self) -> State {
        self.next
    }

    /// (x_{d,k+d}, x_{d,k+d+1}): the reference d samples ahead, for a law
    /// that acts on the state its input will meet (controller_filter::delay).
    pub fn ahead(&self, d: usize) -> (State, State) {
        match d {
            0 => (self.current, self.next),
            1 => (self.next, self.later[0]),
            _ => {
                let d = d.min(LATER);
                (self.later[d - 2], self.later[d - 1])
            }
        }
    }

    pub fn advance(&mut self) {
        self.k += 1;
        self.current = self.next;
        self.next = self.later[0];
        self.later.copy_within(1.., 0);
        self.later[LATER - 1] = self.successor_of(&self.later[LATER - 2], self.k + LATER as u64);
    }

    /// x_{d,j+1} from x = x_{d,j}.
    fn successor_of(&self, x: &State, j: u64) -> State {
        let k = j + 1;
        match self.kind {
            ReferenceKind::Sine { .. } => self.sampled(k),
            ReferenceKind::Constant { .. } => *x,
            _ => {
                let c = *x;
                Vector3::new(
                    c[0] + self.ts * c[1],
                    c[1] + self.ts * c[2],
                    self.acceleration(k),
                )
            }
        }
    }

    /// Desired acceleration at sample k for acceleration-defined references.
    /// Sample counting is done in integers so the wave never drifts.
    fn acceleration(&self, k: u64) -> f64 {
        match self.kind {
            ReferenceKind::Periodic { amplitude, period } => {
                let n = libm::round(period / self.ts).max(4.0) as u64;
                let quarter = n / 4;
                let tq = quarter as f64 * self.ts;
                let a = amplitude / (tq * tq); // powi(2) is x * x exactly
                let phase = k % (4 * quarter);
                if phase < quarter || phase >= 3 * quarter {
                    a
                } else {
                    -a
                }
            }
            ReferenceKind::QuasiStep { amplitude, rise } => {
                let half = (libm::round(rise / self.ts) as u64 / 2).max(1);
                let th = half as f64 * self.ts;
                let a = amplitude / (th * th);
                if k < half {
                    a
                } else if k < 2 * half {
                    -a
                } else {
                    0.0
                }
            }
            _ => 0.0,
        }
    }

    fn position(&self, k: u64) -> f64 {
        match self.kind {
            ReferenceKind::Sine { amplitude, period } => {
                amplitude * libm::sin(2.0 * core::f64::consts::PI * k as f64 * self.ts / period)
            }
            _ => 0.0,
        }
    }

    /// (x_k, forward-difference velocity, second forward difference).
    fn sampled(&self, k: u64) -> State {
        let (p0, p1, p2) = (self.position(k), self.position(k + 1), self.position(k + 2));
        let v0 = (p1 - p0) / self.ts;
        let v1 = (p2 - p1) / self.ts;
        Vector3::new(p0, v0, (v1 - v0) / self.ts)
    }
}

/// One-step extrapolation of an external reference by the Euler rows.
pub fn extrapolate(xd: &State, ts: f64) -> State {
    Vector3::new(xd[0] + ts * xd[1], xd[1] + ts * xd[2], xd[2])
}

/// An external reference d samples ahead and the sample after it, by the
/// same rows (the documented one-step approximation, applied d + 1 times).
pub fn extrapolate_ahead(xd: &State, ts: f64, d: usize) -> (State, State) {
    let mut a = *xd;
    for _ in 0..d {
        a = extrapolate(&a, ts);
    }
    (a, extrapolate(&a, ts))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rows_hold(r: &mut Reference, n: usize) {
        for _ in 0..n {
            let (c, x) = (r.current(), r.next());
            assert!((x[0] - (c[0] + r.ts * c[1])).abs() <= 1e-15 * (1.0 + c[0].abs()));
            assert!((x[1] - (c[1] + r.ts * c[2])).abs() <= 1e-12 * (1.0 + c[1].abs()));
            r.advance();
        }
    }

    #[test]
    fn periodic_matches_the_seed_shape() {
        let mut r = Reference::new(
            ReferenceKind::Periodic {
                amplitude: 0.01,
                period: 4.0,
            },
            1e-3,
        );
        let mut samples = vec![];
        for _ in 0..=8000 {
            samples.push(r.current());
            r.advance();
        }
        // zero velocity at t = 0, 2, 4, 6 s; peak position 0.01 m at t = 2 s
        for t in [0usize, 2000, 4000, 6000] {
            assert!(samples[t][1].abs() < 1e-12, "v({t}) = {}", samples[t][1]);
        }
        assert!((samples[2000][0] - 0.01).abs() < 1e-5);
        assert!(samples[4000][0].abs() < 1e-5);
        assert!(samples[1000][2] < 0.0 && samples[999][2] > 0.0);
        rows_hold(
            &mut Reference::new(
                ReferenceKind::Periodic {
                    amplitude: 0.01,
                    period: 4.0,
                },
                1e-3,
            ),
            9000,
        );
    }

    #[test]
    fn sine_satisfies_the_rows_and_hits_the_samples() {
        let mut r = Reference::new(
            ReferenceKind::Sine {
                amplitude: 1e-3,
                period: 0.5,
            },
            1e-3,
        );
        rows_hold(&mut r, 3000);
        let r = Reference::new(
            ReferenceKind::Sine {
                amplitude: 1e-3,
                period: 0.5,
            },
            1e-3,
        );
        assert_eq!(r.current()[0], 0.0);
        assert!((r.current()[1] - 1e-3 * 2.0 * core::f64::consts::PI / 0.5).abs() < 1e-4);
    }

    #[test]
    fn the_look_ahead_is_the_reference_of_later_samples() {
        let kind = ReferenceKind::Periodic {
            amplitude: 0.01,
            period: 0.05,
        };
        let mut r = Reference::new(kind, 1e-3);
        let mut later = Reference::new(kind, 1e-3);
        for _ in 0..3 {
            later.advance();
        }
        for _ in 0..200 {
            assert_eq!(r.ahead(3), (later.current(), later.next()));
            r.advance();
            later.advance();
        }
    }

    #[test]
    fn quasi_step_settles_at_the_amplitude() {
        let mut r = Reference::new(
            ReferenceKind::QuasiStep {
                amplitude: 0.02,
                rise: 0.2,
            },
            1e-3,
        );
        for _ in 0..1000 {
            r.advance();
        }
        assert!((r.current()[0] - 0.02).abs() < 1e-6 && r.current()[1].abs() < 1e-12);
    }
}
