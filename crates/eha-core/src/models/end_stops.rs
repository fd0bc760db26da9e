//! Stroke end stops of the physical model (beyond the seed): the piston
//! meets a stiff spring and damper at each end of its stroke, a
//! unilateral Kelvin-Voigt contact. With penetration d = x - x_max > 0
//! (upper stop) or d = x_min - x > 0 (lower stop), the stop's force on
//! the load is
//!
//!   upper: F_stop = min(0, -(k d + c v))
//!   lower: F_stop = max(0,   k d - c v )
//!
//! and 0 inside [x_min, x_max]. The clamp keeps the stop from pulling: a
//! piston leaving the stop faster than the spring relaxes separates, as
//! it does from a real stop (a plain spring-damper would hold it back
//! by its damper). The pump keeps pumping against the stop, so the
//! chamber pressure builds as the physics says (B(1)-(12)'s pressure
//! equation is unchanged; the stop only adds a force to M v').
//!
//! The contact is stiff: the defaults k = 1e8 N/m, c = 2e4 N s/m with the
//! thesis' M = 20 kg give omega = sqrt(k / M) = 2236 rad/s and a damping
//! ratio c / (2 sqrt(k M)) = 0.22. RK4 needs omega dt well inside its
//! stability bound (2.8): the default substep Ts / 4 = 0.25 ms gives
//! omega dt = 0.56 (tests/loads.rs measures the impact against 40 and
//! 400 substeps).

use crate::prelude::*;

use crate::params::ConfigError;
use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct EndStops {
    /// Off: no stop acts wherever the piston goes (the default).
    pub enabled: bool,
    /// Stroke limits, m (x_min < x_max).
    pub x_min: f64,
    pub x_max: f64,
    /// Contact stiffness k, N/m, and damping c, N s/m.
    pub stiffness: f64,
    pub damping: f64,
}

impl EndStops {
    /// No stops (the defaults of the parameters, `end_stops` = false).
    pub const OFF: EndStops = EndStops {
        enabled: false,
        x_min: -0.05,
        x_max: 0.05,
        stiffness: 1e8,
        damping: 2e4,
    };

    /// The checked stops; errors name the parameter.
    pub fn build(
        enabled: bool,
        x_min: f64,
        x_max: f64,
        stiffness: f64,
        damping: f64,
    ) -> Result<EndStops, ConfigError> {
        if !(x_min < x_max) {
            return Err(ConfigError::new(
                "x_max",
                format!("{x_max} must be > x_min = {x_min}"),
            ));
        }
        if !(stiffness > 0.0) {
            return Err(ConfigError::new(
                "stop_stiffness",
                format!("{stiffness} must be > 0"),
            ));
        }
        if !(damping >= 0.0) {
            return Err(ConfigError::new(
                "stop_damping",
                format!("{damping} must be >= 0"),
            ));
        }
        Ok(EndStops {
            enabled,
            x_min,
            x_max,
            stiffness,
            damping,
        })
    }

    /// The stops' force on the load at position x, velocity v (N, positive
    /// in +x): the equations of the module comment. Exactly 0 off the stops.
    #[inline]
    pub fn force(&self, x: f64, v: f64) -> f64 {
        if !self.enabled {
            0.0
        } else if x > self.x_max {
            (-(self.stiffness * (x - self.x_max) + self.damping * v)).min(0.0)
        } else if x < self.x_min {
            (self.stiffness * (self.x_min - x) - self.damping * v).max(0.0)
        } else {
            0.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hand_computed_contact_forces() {
        let s = EndStops::build(true, -0.01, 0.02, 1e7, 1e4).unwrap();
        // 10 um into the upper stop moving in at 1 cm/s: -(100 + 100) N.
        assert_eq!(
            s.force(0.02 + 1e-5, 0.01),
            -(1e7 * (0.02 + 1e-5 - 0.02) + 100.0)
        );
        assert!((s.force(0.02 + 1e-5, 0.01) + 200.0).abs() < 1e-6);
        // Leaving faster than the spring relaxes: no pull.
        assert_eq!(s.force(0.02 + 1e-5, -0.02), 0.0);
        // Lower stop, 20 um in, moving in at 1 cm/s: 200 + 100 N.
        assert!((s.force(-0.01 - 2e-5, -0.01) - 300.0).abs() < 1e-6);
        assert_eq!(s.force(0.0, 1.0), 0.0);
        assert_eq!(EndStops::OFF.force(1.0, 1.0), 0.0);
    }

    #[test]
    fn bad_stops_name_the_parameter() {
        assert_eq!(
            EndStops::build(true, 0.1, 0.1, 1e8, 0.0).unwrap_err().param,
            "x_max"
        );
        assert_eq!(
            EndStops::build(true, 0.0, 0.1, 0.0, 0.0).unwrap_err().param,
            "stop_stiffness"
        );
        assert_eq!(
            EndStops::build(true, 0.0, 0.1, 1.0, -1.0)
                .unwrap_err()
                .param,
            "stop_damping"
        );
    }
}
