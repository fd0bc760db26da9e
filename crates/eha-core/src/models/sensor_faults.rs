//! Sensor faults injected into the plant's measurement (beyond the seed),
//! so that any controller, ours or a user's, can be tried against them
//! from any tool: each fault acts on the sample instants t_k (simulation
//! time) in [start, start + duration), on the channels it names.
//!
//! At a sample instant the sensors are read as always (noise and encoder,
//! drawn from the plant's generator whether a fault acts or not, so a fault
//! changes nothing outside its window), then, in this order:
//!   bias   z += (b_pos, b_vel)
//!   burst  z += uniform noise in +-(n_pos, n_vel), from a generator of its own
//!   spike  z += (s_pos, s_vel) at the one sample instant at or after t_spike
//!   freeze z = the value output just before the window (the sensor sticks)
//!   dropout z = NaN and z_*_valid = false (the sensor says it has no value)

use crate::prelude::*;

use super::noise::Prng;
use crate::params::ConfigError;
use serde::{Deserialize, Serialize};

/// The channels a fault acts on: bit 0 position, bit 1 velocity.
pub const POS: i32 = 1;
pub const VEL: i32 = 2;

/// [start, start + duration) in simulation time; duration 0: never.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Window {
    pub start: f64,
    pub duration: f64,
}

impl Window {
    /// Whether sample instant `t` lies in the window; `tol` absorbs the
    /// round-off of t = k Ts (a window that starts at 2.5 s contains the
    /// sample instant computed as 2.4999999999999996).
    fn contains(&self, t: f64, tol: f64) -> bool {
        self.duration > 0.0 && t >= self.start - tol && t < self.start + self.duration - tol
    }
}

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SensorFaults {
    pub dropout: Window,
    pub dropout_channels: i32,
    pub freeze: Window,
    pub freeze_channels: i32,
    /// The spike's sample instant is the first at or after `spike_time`.
    pub spike_time: f64,
    pub spike: [f64; 2],
    pub bias: Window,
    pub bias_size: [f64; 2],
    pub burst: Window,
    pub burst_size: [f64; 2],
}

/// The faults' dynamic state: the value a freeze holds, and the burst's
/// generator.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FaultState {
    frozen: Option<[f64; 2]>,
    rng: Prng,
}

impl FaultState {
    pub fn new(seed: u64) -> FaultState {
        // A stream of its own (the golden ratio's bits), so that a burst
        // leaves the process and sensor noise as they were.
        FaultState {
            frozen: None,
            rng: Prng::new(seed ^ 0x9e37_79b9_7f4a_7c15),
        }
    }

    pub fn is_valid(&self) -> bool {
        self.rng.is_valid()
            && self
                .frozen
                .is_none_or(|f| f.iter().all(|v| !v.is_infinite()))
    }
}

fn channels(name: &'static str, c: i32) -> Result<i32, ConfigError> {
    if (1..=3).contains(&c) {
        Ok(c)
    } else {
        Err(ConfigError::new(
            name,
            format!("{c} is not 1 (position), 2 (velocity) or 3 (both)"),
        ))
    }
}

fn window(names: [&'static str; 2], w: [f64; 2]) -> Result<Window, ConfigError> {
    if !w[0].is_finite() {
        return Err(ConfigError::new(
            names[0],
            format!("{} must be finite", w[0]),
        ));
    }
    if !(w[1] >= 0.0 && w[1].is_finite()) {
        return Err(ConfigError::new(
            names[1],
            format!(
                "{} s must be >= 0 (0: off; a long one, e.g. 1e9, for good)",
                w[1]
            ),
        ));
    }
    Ok(Window {
        start: w[0],
        duration: w[1],
    })
}

fn sizes(names: [&'static str; 2], v: [f64; 2]) -> Result<[f64; 2], ConfigError> {
    for (n, x) in names.into_iter().zip(v) {
        if !x.is_finite() {
            return Err(ConfigError::new(n, format!("{x} must be finite")));
        }
    }
    Ok(v)
}

impl SensorFaults {
    /// From the plant's parameters (plant_config.rs), each checked by name.
    pub fn build(
        dropout: ([f64; 2], i32),
        freeze: ([f64; 2], i32),
        spike: [f64; 3],
        bias: [f64; 4],
        burst: [f64; 4],
    ) -> Result<SensorFaults, ConfigError> {
        if !spike[0].is_finite() {
            return Err(ConfigError::new(
                "fault_spike_time",
                format!("{} must be finite", spike[0]),
            ));
        }
        let burst_size = sizes(["fault_burst_pos", "fault_burst_vel"], [burst[2], burst[3]])?;
        if burst_size.iter().any(|v| *v < 0.0) {
            return Err(ConfigError::new(
                "fault_burst_pos",
                format!("noise bounds {burst_size:?} must be >= 0"),
            ));
        }
        Ok(SensorFaults {
            dropout: window(["fault_dropout_start", "fault_dropout_duration"], dropout.0)?,
            dropout_channels: channels("fault_dropout_channels", dropout.1)?,
            freeze: window(["fault_freeze_start", "fault_freeze_duration"], freeze.0)?,
            freeze_channels: channels("fault_freeze_channels", freeze.1)?,
            spike_time: spike[0],
            spike: sizes(["fault_spike_pos", "fault_spike_vel"], [spike[1], spike[2]])?,
            bias: window(
                ["fault_bias_start", "fault_bias_duration"],
                [bias[0], bias[1]],
            )?,
            bias_size: sizes(["fault_bias_pos", "fault_bias_vel"], [bias[2], bias[3]])?,
            burst: window(
                ["fault_burst_start", "fault_burst_duration"],
                [burst[0], burst[1]],
            )?,
            burst_size,
        })
    }

    /// Apply the faults due at sample instant `t` (period `ts`) to the
    /// fresh reading `z`; `held` is the value output at the last instant.
    /// Returns the validity of each channel.
    pub fn apply(
        &self,
        t: f64,
        ts: f64,
        z: &mut [f64; 2],
        held: [f64; 2],
        state: &mut FaultState,
    ) -> [bool; 2] {
        let tol = 1e-6 * ts;
        if self.bias.contains(t, tol) {
            for (zi, b) in z.iter_mut().zip(self.bias_size) {
                *zi += b;
            }
        }
        if self.burst.contains(t, tol) {
            for (zi, n) in z.iter_mut().zip(self.burst_size) {
                *zi += n * (2.0 * state.rng.uniform() - 1.0);
            }
        }
        let spike = Window {
            start: self.spike_time,
            duration: ts,
        };
        if self.spike != [0.0; 2] && spike.contains(t, tol) {
            for (zi, s) in z.iter_mut().zip(self.spike) {
                *zi += s;
            }
        }
        if self.freeze.contains(t, tol) {
            let f = *state.frozen.get_or_insert(held);
            for c in 0..2 {
                if self.freeze_channels & (1 << c) != 0 {
                    z[c] = f[c];
                }
            }
        } else {
            state.frozen = None;
        }
        let mut valid = [true; 2];
        if self.dropout.contains(t, tol) {
            for c in 0..2 {
                if self.dropout_channels & (1 << c) != 0 {
                    z[c] = f64::NAN;
                    valid[c] = false;
                }
            }
        }
        valid
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn faults() -> SensorFaults {
        SensorFaults::build(
            ([0.010, 0.003], POS),
            ([0.020, 0.002], POS | VEL),
            [0.0305, 1e-3, 0.1],
            [0.040, 0.001, 1e-4, 0.0],
            [0.0, 0.0, 0.0, 0.0],
        )
        .unwrap()
    }

    #[test]
    fn each_fault_acts_in_its_window_only() {
        let f = faults();
        let mut st = FaultState::new(1);
        let ts = 1e-3;
        let mut held = [0.0; 2];
        let mut log = Vec::new();
        for k in 0..50 {
            let t = k as f64 * ts;
            let mut z = [k as f64, -(k as f64)];
            let v = f.apply(t, ts, &mut z, held, &mut st);
            log.push((z, v));
            held = z;
        }
        // dropout of the position at samples 10, 11, 12
        for (k, (z, v)) in log.iter().enumerate() {
            let out = (10..13).contains(&k);
            assert_eq!(v[0], !out, "sample {k}");
            assert!(v[1]);
            assert_eq!(z[0].is_nan(), out, "sample {k}");
        }
        // freeze at 20, 21: both channels hold sample 19's output
        assert_eq!(log[20].0, [19.0, -19.0]);
        assert_eq!(log[21].0, [19.0, -19.0]);
        assert_eq!(log[22].0, [22.0, -22.0]);
        // the spike at the first instant at or after 30.5 ms: sample 31
        assert_eq!(log[31].0, [31.001, -31.0 + 0.1]);
        assert_eq!(log[30].0, [30.0, -30.0]);
        // a bias at 40 ms for 1 ms
        assert_eq!(log[40].0, [40.0001, -40.0]);
        assert_eq!(log[41].0, [41.0, -41.0]);
    }

    #[test]
    fn bad_parameters_are_named() {
        let e = SensorFaults::build(
            ([0.0, -1.0], 3),
            ([0.0, 0.0], 3),
            [0.0; 3],
            [0.0; 4],
            [0.0; 4],
        )
        .unwrap_err();
        assert_eq!(e.param, "fault_dropout_duration");
        let e = SensorFaults::build(
            ([0.0, 0.0], 4),
            ([0.0, 0.0], 3),
            [0.0; 3],
            [0.0; 4],
            [0.0; 4],
        )
        .unwrap_err();
        assert_eq!(e.param, "fault_dropout_channels");
    }
}
