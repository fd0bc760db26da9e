//! A built-in test load (beyond the seed): an external force on the load
//! that the plant adds to its f_ext input, so that the same load runs in
//! the native loop (which has no FMU input), through the FMUs and in
//! campaigns, like the injected sensor faults (sensor_faults.rs).
//!
//!   f(t) = F_step [t >= t_step]
//!        + r clamp(t - t_ramp, 0, T_ramp)
//!        + F_sine sin(2 pi f_sine (t - t_sine)) [t >= t_sine]
//!
//! in N, positive in +x, t in simulation time. The plant evaluates it at
//! the start of each integration substep and holds it over the substep
//! (as it holds u): a step acts from the first substep instant within half
//! a substep of t_step or after it. All terms 0 by default.

use crate::prelude::*;

use crate::params::ConfigError;
use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct LoadProfile {
    pub step_force: f64,
    pub step_time: f64,
    pub ramp_rate: f64,
    pub ramp_start: f64,
    pub ramp_duration: f64,
    pub sine_amplitude: f64,
    pub sine_freq: f64,
    pub sine_start: f64,
}

impl LoadProfile {
    /// [step force, step time], [ramp rate, start, duration],
    /// [sine amplitude, frequency, start]; errors name the parameter.
    pub fn build(
        step: [f64; 2],
        ramp: [f64; 3],
        sine: [f64; 3],
    ) -> Result<LoadProfile, ConfigError> {
        if !(ramp[2] >= 0.0) {
            return Err(ConfigError::new(
                "load_ramp_duration",
                format!("{} must be >= 0", ramp[2]),
            ));
        }
        if !(sine[1] >= 0.0) {
            return Err(ConfigError::new(
                "load_sine_freq",
                format!("{} must be >= 0", sine[1]),
            ));
        }
        Ok(LoadProfile {
            step_force: step[0],
            step_time: step[1],
            ramp_rate: ramp[0],
            ramp_start: ramp[1],
            ramp_duration: ramp[2],
            sine_amplitude: sine[0],
            sine_freq: sine[1],
            sine_start: sine[2],
        })
    }

    /// Whether any term can be non-zero.
    pub fn is_active(&self) -> bool {
        self.step_force != 0.0
            || (self.ramp_rate != 0.0 && self.ramp_duration > 0.0)
            || (self.sine_amplitude != 0.0 && self.sine_freq > 0.0)
    }

    /// The name of the first parameter that makes the profile active (for
    /// the refusal on models that cannot take a force).
    pub fn active_parameter(&self) -> Option<&'static str> {
        if self.step_force != 0.0 {
            Some("load_step_force")
        } else if self.ramp_rate != 0.0 && self.ramp_duration > 0.0 {
            Some("load_ramp_rate")
        } else if self.sine_amplitude != 0.0 && self.sine_freq > 0.0 {
            Some("load_sine_amplitude")
        } else {
            None
        }
    }

    /// f(t) of the module comment at substep start t; `half` is half a
    /// substep (the step's rounding tolerance). Exactly 0 when inactive.
    #[inline]
    pub fn force(&self, t: f64, half: f64) -> f64 {
        let mut f = 0.0;
        if self.step_force != 0.0 && t >= self.step_time - half {
            f += self.step_force;
        }
        if self.ramp_rate != 0.0 && t > self.ramp_start {
            f += self.ramp_rate * (t - self.ramp_start).min(self.ramp_duration);
        }
        if self.sine_amplitude != 0.0 && t >= self.sine_start {
            f += self.sine_amplitude
                * libm::sin(2.0 * core::f64::consts::PI * self.sine_freq * (t - self.sine_start));
        }
        f
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hand_computed_profile() {
        let p = LoadProfile::build([200.0, 1.0], [50.0, 2.0, 0.5], [100.0, 3.0, 4.0]).unwrap();
        assert_eq!(p.force(0.5, 1e-4), 0.0);
        assert_eq!(p.force(1.0 - 5e-5, 1e-4), 200.0);
        assert_eq!(p.force(2.2, 1e-4), 200.0 + 50.0 * (2.2f64 - 2.0));
        assert_eq!(p.force(3.0, 1e-4), 200.0 + 25.0);
        // A quarter period of 3 Hz after the start: + 100 N.
        let q = 4.0 + 1.0 / 12.0;
        assert!((p.force(q, 1e-4) - 325.0).abs() < 1e-9);
        assert!(!LoadProfile::default().is_active());
        assert_eq!(LoadProfile::default().force(5.0, 1e-4), 0.0);
        assert_eq!(p.active_parameter(), Some("load_step_force"));
    }
}
