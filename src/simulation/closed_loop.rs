//! The native closed loop, in the master order of SPEC 5 with h = Ts:
//! at t_k the plant's held measurement z_k goes to the controller, which
//! executes sample k and outputs u_k; the plant integrates [t_k, t_k+1) with
//! u_k held (Gauss-Seidel) or with u_{k-1} held (Jacobi: both units step
//! from the values available at t_k, so the plant sees the command one
//! sample late). An FMU co-simulation in the same order must match this to
//! the last bit. Row k of the trace holds the plant outputs at t_k and the
//! controller outputs of sample k; `u_applied` is what the plant applied.

use super::external_reference::ExternalReference;
use super::scenario::Scenario;
use crate::controller_filter::{ControllerFilter, ControllerInputs};
use crate::models::plant::Plant;
pub use eha_core::closed_loop::{inputs_of, LoopFault, COLUMNS};

#[derive(Clone, Debug, Default, PartialEq)]
pub struct Trace {
    /// Row-major, COLUMNS.len() values per row.
    pub data: Vec<f64>,
}

impl Trace {
    pub fn rows(&self) -> usize {
        self.data.len() / COLUMNS.len()
    }
    pub fn row(&self, k: usize) -> &[f64] {
        &self.data[k * COLUMNS.len()..(k + 1) * COLUMNS.len()]
    }
    /// The values of one of `COLUMNS`; empty for any other name.
    pub fn column(&self, name: &str) -> Vec<f64> {
        match COLUMNS.iter().position(|n| *n == name) {
            Some(c) => self
                .data
                .iter()
                .skip(c)
                .step_by(COLUMNS.len())
                .copied()
                .collect(),
            None => Vec::new(),
        }
    }

    pub fn write_csv(&self, path: &std::path::Path) -> std::io::Result<()> {
        use std::io::Write;
        let mut w = std::io::BufWriter::new(std::fs::File::create(path)?);
        writeln!(w, "{}", COLUMNS.join(","))?;
        for k in 0..self.rows() {
            let line: Vec<String> = self.row(k).iter().map(|v| format!("{v:e}")).collect();
            writeln!(w, "{}", line.join(","))?;
        }
        w.flush()
    }
}

#[derive(Clone, Debug, PartialEq)]
pub enum RunError {
    Config(String),
    /// The loop diverged at this sample; the trace up to it is kept.
    Diverged {
        sample: usize,
        message: String,
        trace: Trace,
    },
}

impl std::fmt::Display for RunError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RunError::Config(e) => write!(f, "{e}"),
            RunError::Diverged {
                sample, message, ..
            } => write!(f, "closed loop diverged at sample {sample}: {message}"),
        }
    }
}

/// A scenario's loop: the core's loop of SPEC 5 (eha_core::closed_loop),
/// built and validated from the scenario, and its external reference.
pub struct Loop {
    pub core: eha_core::closed_loop::Loop,
    /// The scenario's external reference, fed to xd_* at each sample.
    reference: Option<ExternalReference>,
}

impl Loop {
    pub fn new(s: &Scenario) -> Result<Loop, RunError> {
        let controller = ControllerFilter::new(&s.controller)
            .map_err(|e| RunError::Config(format!("controller {e}")))?;
        let plant = Plant::new(
            s.plant
                .build()
                .map_err(|e| RunError::Config(format!("plant {e}")))?,
        );
        Ok(Loop {
            core: eha_core::closed_loop::Loop::new(controller, plant, s.controller.ts, s.master),
            reference: s.external_reference.clone(),
        })
    }

    /// The controller's inputs at this sample: the plant's outputs (SPEC 5
    /// wiring) and, with an external reference, x_{d,k}.
    #[inline]
    fn inputs(&self) -> ControllerInputs {
        let mut i = self.core.inputs();
        if let Some(r) = &self.reference {
            i.xd = r.at(self.core.controller.samples() as f64 * self.core.ts);
        }
        i
    }

    /// One closed-loop sample (the native master of benches/fmi_master.rs).
    #[inline]
    pub fn step(&mut self) -> Result<(), String> {
        let inputs = self.inputs();
        self.core
            .sample(&inputs)
            .map(|_| ())
            .map_err(|e| e.to_string())
    }
}

/// Run a scenario natively; `progress` is called with the fraction done.
pub fn run(s: &Scenario, mut progress: impl FnMut(f64)) -> Result<Trace, RunError> {
    let mut lp = Loop::new(s)?;
    let n = s.samples();
    let mut trace = Trace {
        data: Vec::with_capacity(n * COLUMNS.len()),
    };
    let every = (n / 20).max(1);
    for k in 0..n {
        let inputs = lp.inputs();
        let sample = match lp.core.sample(&inputs) {
            Ok(x) => x,
            Err(e) => {
                return Err(RunError::Diverged {
                    sample: k,
                    message: e.to_string(),
                    trace,
                })
            }
        };
        trace.data.extend_from_slice(&sample.row(k, lp.core.ts));
        if k % every == 0 {
            progress(k as f64 / n as f64);
        }
    }
    progress(1.0);
    Ok(trace)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::simulation::scenario::MasterOrder;

    fn col(t: &Trace, name: &str) -> Vec<f64> {
        t.column(name)
    }

    #[test]
    fn jacobi_applies_the_previous_command() {
        let mut s = Scenario {
            stop_time: 0.3,
            master: MasterOrder::Jacobi,
            ..Scenario::default()
        };
        let j = run(&s, |_| {}).unwrap();
        s.master = MasterOrder::GaussSeidel;
        let g = run(&s, |_| {}).unwrap();
        let (ju, ja) = (col(&j, "u"), col(&j, "u_applied"));
        // u_{-1}: the controller's output before its first sample
        assert_eq!(ja[0], 0.0);
        for k in 1..ju.len() {
            let limit = s.plant.u_max;
            assert_eq!(ja[k], ju[k - 1].clamp(-limit, limit), "sample {k}");
        }
        // Gauss-Seidel applies u_k itself, and the two loops differ from
        // the first sample the delay reaches the plant's output on
        let (gu, ga) = (col(&g, "u"), col(&g, "u_applied"));
        assert!(gu.iter().zip(&ga).all(|(u, a)| u == a));
        assert_eq!(col(&j, "x_pos")[0], col(&g, "x_pos")[0]);
        assert_ne!(col(&j, "x_pos"), col(&g, "x_pos"));
        // the controller's first sample sees the same measurement in both
        assert_eq!(ju[0], gu[0]);
    }
}
