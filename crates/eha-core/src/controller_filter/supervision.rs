//! What the controller does when its loop meets a fault (beyond the seed,
//! which assumes every measurement arrives and every command is applied):
//! measurements that are missing or implausible, a sensor that stays out,
//! and the actuator's limits. Three parts, run once per sample:
//!
//! 1. `Screen`, between the filter's prediction and its correction: a
//!    channel whose value is missing (NaN: the sensor said so, `z_*_valid`
//!    false) or whose innovation e_i = z_i - x^_{i,k|k-1} is implausible is
//!    not used; the estimate then runs on its prediction for that channel
//!    ("coasting"). Implausible is an innovation gate (the EKF's chi-square
//!    test in the form that holds for every filter here):
//!    |e_i| > G sigma_i (1 + n_i)^2,
//!    sigma_i the RMS of the channel's accepted innovations (exponentially
//!    weighted over `MEMORY` samples, after a `WARMUP`), n_i the samples the
//!    channel has gone unaccepted (halved at each accepted sample after
//!    them, so a filter has a few samples to converge again). Why the running RMS and not the filter's
//!    own bound: the SVSF/VSF existence bounds and the EKF's S assume the
//!    model is exact, and on the physical plant its innovations are several
//!    times what they predict (measured on the default loop: position
//!    innovations up to 4.8e-7 m with a median of 7.8e-8 m, 6x; the linear
//!    pipelines' up to 1.3e-5 m), so a gate from the design would reject
//!    healthy samples; the RMS of what the filter has actually seen measures
//!    noise and model error together. The widening (1 + n)^2 follows the
//!    prediction's error, which grows with the square of the coasting time
//!    under a constant acceleration error, so a channel that returns after
//!    a dropout is taken back; a one-sample spike meets n = 0. A value
//!    bitwise equal to the channel's previous one (a frozen sensor: no real
//!    sensor with noise repeats itself) gets no widening, so a freeze stays
//!    rejected once the plant has moved away from it.
//! 2. `Supervisor`: the fault status (bit mask below), the counters, and
//!    the safe state. A channel the filter needs that has gone unaccepted
//!    for more than `coast_max` seconds takes the loop to the safe state:
//!    the pump speed is ramped to zero, which on an EHA (a closed pump
//!    circuit with a stationary pump) holds the load where it is, instead of
//!    driving on a prediction that nothing corrects any more. The safe state
//!    is left when every channel has been accepted for `RECOVERY` samples.
//! 3. `Actuator`: the output is limited to |u| <= u_max and, when set, to a
//!    slew rate; the filter and the disturbance estimate are then told the
//!    input actually sent (controller_filter/mod.rs), which is their
//!    anti-windup: their model sees what the plant got.

use crate::prelude::*;

use crate::models::State;
use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

/// Fault status bits (the `fault` output): 0 is a healthy sample.
pub mod bits {
    /// The position measurement is missing (z_pos_valid false, or NaN).
    pub const POS_MISSING: i32 = 1;
    /// The velocity measurement is missing.
    pub const VEL_MISSING: i32 = 2;
    /// The position measurement was rejected by the innovation gate.
    pub const POS_REJECTED: i32 = 4;
    /// The velocity measurement was rejected.
    pub const VEL_REJECTED: i32 = 8;
    /// A channel the estimate needs was not used: it runs on its prediction.
    pub const COASTING: i32 = 16;
    /// A rejected value repeats its predecessor exactly: a frozen sensor.
    pub const FROZEN: i32 = 32;
    /// Coasting outlasted coast_max: the pump speed is brought to zero.
    pub const SAFE_STATE: i32 = 64;
    /// The command was clipped at u_max.
    pub const SATURATED: i32 = 128;
    /// The command was limited by the slew rate u_slew.
    pub const SLEW_LIMITED: i32 = 256;

    /// The names of the bits, for the log.
    pub const NAMES: [(i32, &str); 9] = [
        (POS_MISSING, "position missing"),
        (VEL_MISSING, "velocity missing"),
        (POS_REJECTED, "position rejected"),
        (VEL_REJECTED, "velocity rejected"),
        (COASTING, "coasting on the prediction"),
        (FROZEN, "frozen sensor"),
        (SAFE_STATE, "safe state"),
        (SATURATED, "saturated at u_max"),
        (SLEW_LIMITED, "slew-rate limited"),
    ];
}

/// Samples of accepted innovations before the gate is applied (the RMS
/// needs them; the filters' own transients are over by then).
pub const WARMUP: u64 = 200;
/// The RMS forgets with weight 1 - 1/MEMORY per sample (1 s at 1 ms).
pub const MEMORY: f64 = 1000.0;
/// Floors of sigma (m, m/s): far below any sensor's resolution, so that a
/// noise-free simulated loop does not gate at round-off.
pub const FLOOR: [f64; 2] = [1e-9, 1e-6];
/// Ceiling of a squared innovation as the RMS learns it: beyond 1e12 (m,
/// m/s) nothing is physical, and the mean square stays finite whatever
/// the loop does (a diverging run is reported by the controller's check).
const MS_MAX: f64 = 1e24;
/// Samples every channel must be accepted for to leave the safe state.
pub const RECOVERY: u64 = 200;
/// Without a slew limit, the safe state ramps the pump from u_max to zero
/// in this time (s): smoothly, yet far faster than the plant drifts.
pub const SAFE_RAMP: f64 = 0.1;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Screen {
    /// G; 0 switches the gate off (missing values are still not used).
    gate: f64,
    /// Channels the estimate reads (1: position, 2: and velocity).
    channels: usize,
    /// Whether the velocity channel is gated: not when it comes from the
    /// controller's own model (velocity_source = 2), which cannot fail.
    gate_vel: bool,
    /// Running mean square of accepted innovations, per channel.
    ms: [f64; 2],
    accepted: [u64; 2],
    /// The channel's previous value as received (NaN: none).
    last: [f64; 2],
    /// Consecutive samples the channel has not been accepted.
    unaccepted: [u64; 2],
    /// n of the gate's widening: the samples unaccepted, halved at every
    /// sample accepted after them, so that a filter taken back after a
    /// long coast has a few samples to converge before the gate is tight.
    widen: [u64; 2],
    /// The innovations summed over the current run of exactly repeated
    /// values: a frozen sensor's all share a sign (the prediction moves
    /// on, the correction pulls it back), a still one's do not.
    run_sum: [f64; 2],
    /// This sample's status bits of the screen.
    flags: i32,
    /// The values `check` let through at this sample (NaN: not used).
    used: [f64; 2],
}

impl Screen {
    pub fn new(gate: f64, channels: usize, gate_vel: bool) -> Screen {
        Screen {
            gate,
            channels,
            gate_vel,
            ms: [0.0; 2],
            accepted: [0; 2],
            last: [f64::NAN; 2],
            unaccepted: [0; 2],
            widen: [0; 2],
            run_sum: [0.0; 2],
            flags: 0,
            used: [f64::NAN; 2],
        }
    }

    /// The values the last `check` let through (NaN: not used).
    pub fn used(&self) -> [f64; 2] {
        self.used
    }

    pub fn channels(&self) -> usize {
        self.channels
    }

    /// The channels of `z` the estimate may use against its prediction
    /// `prior`; the others become NaN (the estimators' "not measured").
    /// `prior` None: nothing to compare with (no model), missing only.
    pub fn check(&mut self, z: &Vector2<f64>, prior: Option<&State>) -> Vector2<f64> {
        self.flags = 0;
        let mut out = *z;
        let n = self.channels.min(2);
        // Both channels repeating exactly: a frozen sensor head if either
        // disagrees with the prediction, and then the channel whose
        // innovation has not grown past its gate yet is frozen too.
        let head_frozen = n == 2
            && z[0] == self.last[0]
            && z[1] == self.last[1]
            && prior.is_some()
            && (0..2).any(|c| self.verdict(c, z[c], prior).is_none());
        for c in 0..n {
            let v = z[c];
            if !v.is_finite() {
                self.flags |= [bits::POS_MISSING, bits::VEL_MISSING][c];
                self.not_accepted(c);
                out[c] = f64::NAN;
                continue;
            }
            let repeated = v == self.last[c];
            let e = prior.map_or(0.0, |p| v - p[c]);
            let verdict = self.verdict(c, v, prior);
            self.last[c] = v;
            let sum = if repeated { self.run_sum[c] + e } else { e };
            self.run_sum[c] = sum.clamp(-1e12, 1e12);
            match verdict {
                Some(e2) if !head_frozen => {
                    let w = if self.accepted[c] + 1 < MEMORY as u64 {
                        1.0 / (self.accepted[c] as f64 + 1.0)
                    } else {
                        1.0 / MEMORY
                    };
                    self.ms[c] += w * (e2 - self.ms[c]);
                    self.accepted[c] += 1;
                    self.unaccepted[c] = 0;
                    self.widen[c] /= 2;
                }
                _ => self.reject(c, repeated || head_frozen, &mut out),
            }
        }
        self.used = [out[0], out[1]];
        out
    }

    /// The gate on channel c's finite value v: Some(the squared innovation
    /// the RMS learns) if it passes, None if it is rejected. In squares
    /// (no square root per sample): |stat| against G sigma (1 + n)^2, a
    /// repeated value answering for the whole run it belongs to.
    #[inline]
    fn verdict(&self, c: usize, v: f64, prior: Option<&State>) -> Option<f64> {
        let Some(p) = prior else {
            return Some(0.0);
        };
        let e = v - p[c];
        let e2 = e * e;
        let armed = self.gate > 0.0 && self.accepted[c] >= WARMUP && (c == 0 || self.gate_vel);
        if !armed {
            return Some(e2.min(MS_MAX));
        }
        let repeated = v == self.last[c];
        let stat2 = if repeated {
            let run = self.run_sum[c] + e;
            e2.max(run * run)
        } else {
            e2
        };
        let base2 = self.gate * self.gate * self.ms[c].max(FLOOR[c] * FLOOR[c]);
        let widen2 = if repeated || self.widen[c] == 0 {
            1.0
        } else {
            let n = (self.widen[c] as f64).min(1e3);
            let w = (1.0 + n) * (1.0 + n);
            w * w
        };
        // a sample taken back after a coast teaches the RMS at most a
        // gate's worth
        (stat2 <= base2 * widen2).then(|| e2.min(base2).min(MS_MAX))
    }

    #[cold]
    #[inline(never)]
    fn reject(&mut self, c: usize, repeated: bool, out: &mut Vector2<f64>) {
        self.flags |= [bits::POS_REJECTED, bits::VEL_REJECTED][c];
        if repeated {
            self.flags |= bits::FROZEN;
        }
        self.not_accepted(c);
        out[c] = f64::NAN;
    }

    fn not_accepted(&mut self, c: usize) {
        self.unaccepted[c] = self.unaccepted[c].saturating_add(1);
        self.widen[c] = self.widen[c].saturating_add(1);
    }

    /// The status bits of the last `check`.
    pub fn flags(&self) -> i32 {
        self.flags
    }

    /// The longest run of samples a channel has gone unaccepted.
    pub fn unaccepted(&self) -> u64 {
        self.unaccepted[..self.channels]
            .iter()
            .copied()
            .max()
            .unwrap_or(0)
    }

    /// Take the dynamic state of a restored copy (checked: finite, >= 0).
    pub fn adopt(&mut self, from: &Screen) -> Result<(), String> {
        if !from.ms.iter().all(|m| (0.0..=MS_MAX).contains(m))
            || !from.run_sum.iter().all(|r| r.is_finite())
        {
            return Err(format!(
                "innovation mean squares {:?} are not in [0, {MS_MAX:e}]",
                from.ms
            ));
        }
        self.ms = from.ms;
        self.accepted = from.accepted;
        self.last = from.last;
        self.unaccepted = from.unaccepted;
        self.widen = from.widen;
        self.run_sum = from.run_sum;
        self.flags = from.flags;
        self.used = from.used;
        Ok(())
    }
}

/// |u| <= u_max, a slew rate, and the safe state's ramp to zero.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Actuator {
    pub u_max: f64,
    /// rad/s per s; 0: no limit.
    pub slew: f64,
    ts: f64,
    /// The last command sent.
    last: f64,
}

impl Actuator {
    pub fn new(u_max: f64, slew: f64, ts: f64) -> Actuator {
        Actuator {
            u_max,
            slew,
            ts,
            last: 0.0,
        }
    }

    /// The command sent for the wanted `u` (`safe`: ramp to zero instead),
    /// and the status bits of the limits that acted.
    pub fn limit(&mut self, u: f64, safe: bool) -> (f64, i32) {
        let mut flags = 0;
        let want = if safe { 0.0 } else { u };
        let rate = if self.slew > 0.0 {
            self.slew
        } else if safe {
            self.u_max / SAFE_RAMP
        } else {
            f64::INFINITY
        };
        let step = rate * self.ts;
        let mut sent = want;
        if (want - self.last).abs() > step {
            sent = self.last + step.copysign(want - self.last);
            if !safe {
                flags |= bits::SLEW_LIMITED;
            }
        }
        if sent.abs() > self.u_max {
            sent = self.u_max.copysign(sent);
            flags |= bits::SATURATED;
        }
        self.last = sent;
        (sent, flags)
    }

    pub fn adopt(&mut self, from: &Actuator) -> Result<(), String> {
        crate::restore::finite("last command", &[from.last])?;
        self.last = from.last;
        Ok(())
    }
}

/// The fault status, its counters and the safe state.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Supervisor {
    /// Samples of coasting after which the safe state is entered.
    coast_max: u64,
    safe: bool,
    /// Consecutive samples with every channel accepted (in the safe state).
    healthy: u64,
    pub rejected: u64,
    pub missing: u64,
    status: i32,
    /// A change of the status not yet reported (old, new).
    #[serde(skip)]
    change: Option<(i32, i32)>,
}

impl Supervisor {
    pub fn new(coast_max: u64) -> Supervisor {
        Supervisor {
            coast_max,
            safe: false,
            healthy: 0,
            rejected: 0,
            missing: 0,
            status: 0,
            change: None,
        }
    }

    /// Before the law: whether this sample is in the safe state, given the
    /// screen's verdict.
    pub fn observe(&mut self, screen: &Screen) -> bool {
        let f = screen.flags();
        if f & (bits::POS_MISSING | bits::VEL_MISSING) != 0 {
            self.missing += 1;
        }
        if f & (bits::POS_REJECTED | bits::VEL_REJECTED) != 0 {
            self.rejected += 1;
        }
        let out = screen.unaccepted();
        if out > self.coast_max {
            self.safe = true;
        }
        if self.safe {
            self.healthy = if out == 0 { self.healthy + 1 } else { 0 };
            if self.healthy >= RECOVERY {
                self.safe = false;
            }
        }
        self.safe
    }

    /// After the actuator: this sample's status.
    pub fn conclude(&mut self, screen: &Screen, actuator_flags: i32) -> i32 {
        let mut s = screen.flags() | actuator_flags;
        if screen.unaccepted() > 0 {
            s |= bits::COASTING;
        }
        if self.safe {
            s |= bits::SAFE_STATE;
        }
        if s != self.status {
            // Only the first unreported change and the latest status are
            // kept: no allocation, however often it flickers.
            let old = self.change.map_or(self.status, |(o, _)| o);
            self.change = Some((old, s));
            self.status = s;
        }
        s
    }

    pub fn take_change(&mut self) -> Option<(i32, i32)> {
        self.change.take()
    }

    pub fn adopt(&mut self, from: &Supervisor) -> Result<(), String> {
        self.safe = from.safe;
        self.healthy = from.healthy;
        self.rejected = from.rejected;
        self.missing = from.missing;
        self.status = from.status;
        Ok(())
    }
}

/// "saturated at u_max, coasting on the prediction" for a status.
pub fn describe(status: i32) -> String {
    if status == 0 {
        return "healthy".into();
    }
    bits::NAMES
        .iter()
        .filter(|(b, _)| status & b != 0)
        .map(|(_, n)| *n)
        .collect::<Vec<_>>()
        .join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn warm(screen: &mut Screen, prior: &State) {
        for k in 0..WARMUP {
            let noise = if k % 2 == 0 { 1e-7 } else { -1e-7 };
            let z = Vector2::new(prior[0] + noise, prior[1] + 1e3 * noise);
            screen.check(&z, Some(prior));
        }
    }

    #[test]
    fn a_spike_is_rejected_and_the_next_sample_taken() {
        let mut s = Screen::new(20.0, 2, true);
        let p = State::new(0.01, 0.001, 0.0);
        warm(&mut s, &p);
        // RMS 1e-7 m: the gate is 2e-6 m; 1 mm is far outside it.
        let z = s.check(&Vector2::new(p[0] + 1e-3, p[1] + 1e-5), Some(&p));
        assert!(z[0].is_nan() && z[1].is_finite());
        assert_eq!(s.flags(), bits::POS_REJECTED);
        let z = s.check(&Vector2::new(p[0] + 1.5e-7, p[1]), Some(&p));
        assert!(z[0].is_finite() && s.flags() == 0 && s.unaccepted() == 0);
    }

    #[test]
    fn a_frozen_value_stays_rejected_a_returning_one_is_taken_back() {
        let mut s = Screen::new(20.0, 1, true);
        let mut p = State::new(0.0, 0.01, 0.0);
        warm(&mut s, &p);
        let frozen = Vector2::new(p[0], p[1]);
        for k in 0..500 {
            // the prediction moves on at 10 mm/s, the sensor does not
            p[0] += 1e-5;
            let z = s.check(&frozen, Some(&p));
            if k > 0 {
                assert!(z[0].is_nan(), "sample {k}");
                assert!(s.flags() & bits::FROZEN != 0);
            }
        }
        // a sensor back after a 500-sample dropout, 1e-4 m from the
        // prediction: (1 + n)^2 widening takes it back at once
        let mut s = Screen::new(20.0, 1, true);
        warm(&mut s, &p);
        for _ in 0..500 {
            s.check(&Vector2::new(f64::NAN, 0.0), Some(&p));
        }
        assert_eq!(s.unaccepted(), 500);
        let z = s.check(&Vector2::new(p[0] + 1e-4, 0.0), Some(&p));
        assert!(z[0].is_finite());
        assert_eq!(s.unaccepted(), 0);
    }

    #[test]
    fn the_actuator_clips_slews_and_ramps_to_zero() {
        let mut a = Actuator::new(300.0, 0.0, 1e-3);
        assert_eq!(a.limit(500.0, false), (300.0, bits::SATURATED));
        assert_eq!(a.limit(-50.0, false), (-50.0, 0));
        // safe state: u_max / SAFE_RAMP per second, 3 rad/s per sample
        let (u, f) = a.limit(-50.0, true);
        assert_eq!((u, f), (-47.0, 0));
        let mut a = Actuator::new(300.0, 1e4, 1e-3);
        assert_eq!(a.limit(100.0, false), (10.0, bits::SLEW_LIMITED));
    }

    #[test]
    fn the_supervisor_enters_and_leaves_the_safe_state() {
        let mut s = Screen::new(20.0, 1, true);
        let p = State::zeros();
        warm(&mut s, &p);
        let mut sup = Supervisor::new(10);
        for k in 0..20 {
            s.check(&Vector2::new(f64::NAN, 0.0), Some(&p));
            let safe = sup.observe(&s);
            assert_eq!(safe, k >= 10, "sample {k}");
            let st = sup.conclude(&s, 0);
            assert!(st & bits::POS_MISSING != 0 && st & bits::COASTING != 0);
        }
        assert_eq!(sup.missing, 20);
        for k in 0..RECOVERY {
            s.check(&Vector2::new(0.0, 0.0), Some(&p));
            assert!(sup.observe(&s) == (k + 1 < RECOVERY));
        }
        let old_new = sup.take_change().unwrap();
        assert_eq!(old_new.0, 0);
        assert_eq!(
            describe(bits::COASTING | bits::SATURATED),
            "coasting on the prediction, saturated at u_max"
        );
    }
}
