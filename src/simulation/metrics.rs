//! The metrics table of a run, computed against the *true* plant state.
//!
//! * tracking error e_c = x_d - x (per state): max |.| and RMS;
//! * estimation error e_f = x^ - x (per state): max |.| and RMS;
//! * control effort: RMS u and max |u|;
//! * steps to converge: the first sample after which |e_f,pos| stays within
//!   the envelope (max |.|) of its second half, the steady-state level; the
//!   same for the acceleration estimate (D's "steps to converge").
//!
//! The Python master implements the same definitions; its tests compare.

use super::closed_loop::Trace;

#[derive(Clone, Debug, PartialEq)]
pub struct Metrics {
    pub tracking_max: [f64; 3],
    pub tracking_rms: [f64; 3],
    pub estimation_max: [f64; 3],
    pub estimation_rms: [f64; 3],
    pub u_rms: f64,
    pub u_max: f64,
    pub converge_steps_pos: usize,
    pub converge_steps_acc: usize,
}

fn max_rms(v: &[f64]) -> (f64, f64) {
    let max = v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let rms = (v.iter().map(|x| x * x).sum::<f64>() / v.len().max(1) as f64).sqrt();
    (max, rms)
}

/// First index after which |v| stays within the envelope of its second half.
pub fn converge_steps(v: &[f64]) -> usize {
    let (bound, _) = max_rms(&v[v.len() / 2..]);
    match v.iter().rposition(|x| x.abs() > bound) {
        Some(i) => i + 1,
        None => 0,
    }
}

impl Metrics {
    pub fn of(trace: &Trace) -> Metrics {
        let names = [("pos", 0), ("vel", 1), ("acc", 2)];
        let mut m = Metrics {
            tracking_max: [0.0; 3],
            tracking_rms: [0.0; 3],
            estimation_max: [0.0; 3],
            estimation_rms: [0.0; 3],
            u_rms: 0.0,
            u_max: 0.0,
            converge_steps_pos: 0,
            converge_steps_acc: 0,
        };
        let mut est = [vec![], vec![], vec![]];
        for (n, i) in names {
            let x = trace.column(&format!("x_{n}"));
            let r = trace.column(&format!("ref_{n}"));
            let h = trace.column(&format!("xhat_{n}"));
            let ec: Vec<f64> = r.iter().zip(&x).map(|(a, b)| a - b).collect();
            let ef: Vec<f64> = h.iter().zip(&x).map(|(a, b)| a - b).collect();
            (m.tracking_max[i], m.tracking_rms[i]) = max_rms(&ec);
            (m.estimation_max[i], m.estimation_rms[i]) = max_rms(&ef);
            est[i] = ef;
        }
        (m.u_max, m.u_rms) = max_rms(&trace.column("u"));
        m.converge_steps_pos = converge_steps(&est[0]);
        m.converge_steps_acc = converge_steps(&est[2]);
        m
    }

    pub fn table(&self, title: &str) -> String {
        let mut s = format!("{title}\n");
        s += &format!(
            "{:<22}{:>13}{:>13}{:>13}\n",
            "", "position m", "velocity m/s", "accel m/s2"
        );
        let row = |label: &str, v: &[f64; 3]| {
            format!("{label:<22}{:>13.3e}{:>13.3e}{:>13.3e}\n", v[0], v[1], v[2])
        };
        s += &row("tracking error max", &self.tracking_max);
        s += &row("tracking error RMS", &self.tracking_rms);
        s += &row("estimation error max", &self.estimation_max);
        s += &row("estimation error RMS", &self.estimation_rms);
        s += &format!(
            "{:<22}{:>13.3e}  (max |u| {:.3e})\n",
            "control effort RMS u", self.u_rms, self.u_max
        );
        s += &format!(
            "{:<22}{:>13}  (acceleration: {})\n",
            "steps to converge", self.converge_steps_pos, self.converge_steps_acc
        );
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn convergence_index_by_hand() {
        let v = [1.0, 0.5, 0.01, 0.01, -0.01, 0.01, 0.01, 0.01];
        assert_eq!(converge_steps(&v), 2);
        assert_eq!(max_rms(&[3.0, -4.0]), (4.0, (12.5f64).sqrt()));
    }
}
