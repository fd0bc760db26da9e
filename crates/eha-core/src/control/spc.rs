//! Scheduled proportional control of Sampson et al., B Fig. 3: the gain is
//! switched on the size of the measured position error,
//!   u = P_far e  if |e| > threshold, else P_near e,
//! case I: P_far = 6980, P_near = 42800, threshold = 5e-4 m (case II: x4).

use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Spc {
    pub p_far: f64,
    pub p_near: f64,
    pub threshold: f64,
}

impl Spc {
    pub const CASE_I: Spc = Spc {
        p_far: 6980.0,
        p_near: 42800.0,
        threshold: 5e-4,
    };
    pub const CASE_II: Spc = Spc {
        p_far: 27920.0,
        p_near: 171200.0,
        threshold: 5e-4,
    };

    pub fn control(&self, e: f64) -> f64 {
        let p = if e.abs() > self.threshold {
            self.p_far
        } else {
            self.p_near
        };
        p * e
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gain_switches_at_the_threshold() {
        let s = Spc::CASE_I;
        assert_eq!(s.control(1e-3), 6.98);
        assert_eq!(s.control(-1e-4), -4.28);
        assert_eq!(s.control(5e-4), 42800.0 * 5e-4);
    }
}
