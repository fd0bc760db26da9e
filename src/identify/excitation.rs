//! The excitation experiment: a random-phase multisine position reference
//! tracked by a stabilising loop (the EHA is open-loop unstable near zero
//! velocity, a3 < 0, SPEC 2.2, so it cannot be excited open loop).
//!
//! x_d(t) = w(t) sum_i A_i sin(2 pi f_i t + phi_i): `lines` frequencies
//! log-spaced in [f_min, f_max], each rounded to a multiple of 1/duration
//! (the signal is periodic over the record, no leakage), equal velocity
//! amplitude per line (A_i proportional to 1 / f_i: the low lines give slow
//! motion and many slow velocity reversals, where friction shows, the high
//! lines excite the hydraulic resonance), seeded random phases, scaled so
//! |x_d| <= stroke on the sample grid. w is a raised-cosine fade over
//! `fade` seconds at both ends so the actuator starts and ends at rest.
//! Velocity and acceleration references are the exact derivatives.
//!
//! A design file is a scenario (the loop: `[controller]`, `[plant]`) with an
//! `[excitation]` table; see scenarios/identify/excitation.toml.

use crate::models::noise::Prng;
use crate::simulation::scenario::Scenario;
use std::f64::consts::PI;

#[derive(Clone, Debug, PartialEq)]
pub struct Excitation {
    pub duration: f64,
    pub stroke: f64,
    pub f_min: f64,
    pub f_max: f64,
    pub lines: usize,
    pub seed: u64,
    pub fade: f64,
    /// Abort the run when |x| exceeds this (the rig's end stops), m.
    pub stroke_limit: f64,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Design {
    pub excitation: Excitation,
    /// The stabilising loop (controller with `reference = 0`) and the plant
    /// it runs on when simulated.
    pub scenario: Scenario,
}

const KEYS: [&str; 8] = [
    "duration",
    "stroke",
    "f_min",
    "f_max",
    "lines",
    "seed",
    "fade",
    "stroke_limit",
];

impl Design {
    pub fn parse(text: &str) -> Result<Design, String> {
        let mut doc: toml::Table = text
            .parse()
            .map_err(|e| format!("design is not valid TOML: {e}"))?;
        let ex = doc
            .remove("excitation")
            .ok_or("missing [excitation] table")?;
        let ex = ex.as_table().ok_or("[excitation] must be a table")?;
        for k in ex.keys() {
            if !KEYS.contains(&k.as_str()) {
                return Err(format!(
                    "[excitation] unknown key '{k}' (known: {})",
                    KEYS.join(", ")
                ));
            }
        }
        let num = |k: &str| -> Result<f64, String> {
            let v = ex.get(k).ok_or(format!("[excitation] missing '{k}'"))?;
            v.as_float()
                .or_else(|| v.as_integer().map(|i| i as f64))
                .ok_or(format!("[excitation] {k} must be a number"))
        };
        let int = |k: &str| -> Result<i64, String> {
            ex.get(k)
                .ok_or(format!("[excitation] missing '{k}'"))?
                .as_integer()
                .ok_or(format!("[excitation] {k} must be an integer"))
        };
        let e = Excitation {
            duration: num("duration")?,
            stroke: num("stroke")?,
            f_min: num("f_min")?,
            f_max: num("f_max")?,
            lines: usize::try_from(int("lines")?).map_err(|_| "[excitation] lines must be >= 1")?,
            seed: u64::try_from(int("seed")?).map_err(|_| "[excitation] seed must be >= 0")?,
            fade: num("fade")?,
            stroke_limit: num("stroke_limit")?,
        };
        let scenario = Scenario::parse(&toml::to_string(&doc).map_err(|e| e.to_string())?)?;
        let d = Design {
            excitation: e,
            scenario,
        };
        d.check()?;
        Ok(d)
    }

    pub fn load(path: &std::path::Path) -> Result<Design, String> {
        let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
        Design::parse(&text).map_err(|e| format!("{}: {e}", path.display()))
    }

    fn check(&self) -> Result<(), String> {
        let e = &self.excitation;
        let ts = self.scenario.controller.ts;
        let pos = |k: &str, v: f64| {
            if v > 0.0 && v.is_finite() {
                Ok(())
            } else {
                Err(format!("[excitation] {k} = {v} must be > 0"))
            }
        };
        pos("duration", e.duration)?;
        pos("stroke", e.stroke)?;
        pos("f_min", e.f_min)?;
        pos("stroke_limit", e.stroke_limit)?;
        if !(e.f_max > e.f_min && e.f_max < 0.1 / ts) {
            return Err(format!(
                "[excitation] f_max = {} must lie in (f_min, {}) (a tenth of the sample rate)",
                e.f_max,
                0.1 / ts
            ));
        }
        if e.f_min < 1.0 / e.duration {
            return Err(format!(
                "[excitation] f_min = {} is below 1 / duration = {}",
                e.f_min,
                1.0 / e.duration
            ));
        }
        if e.lines == 0 {
            return Err("[excitation] lines must be >= 1".into());
        }
        if !(e.fade >= 0.0 && 2.0 * e.fade < e.duration) {
            return Err(format!(
                "[excitation] fade = {} must lie in [0, duration / 2)",
                e.fade
            ));
        }
        if e.stroke_limit < e.stroke {
            return Err(format!(
                "[excitation] stroke_limit = {} is below stroke = {}",
                e.stroke_limit, e.stroke
            ));
        }
        if self.scenario.controller.reference != 0 {
            return Err(
                "[controller] reference must be 0: the loop tracks the excitation as an external reference"
                    .into(),
            );
        }
        Ok(())
    }

    /// Frequency lines (Hz, distinct multiples of 1/duration), amplitudes
    /// (m, before the stroke scaling) and phases.
    pub fn lines(&self) -> Vec<(f64, f64, f64)> {
        let e = &self.excitation;
        let df = 1.0 / e.duration;
        let mut rng = Prng::new(e.seed);
        let mut out: Vec<(f64, f64, f64)> = Vec::new();
        for i in 0..e.lines {
            let frac = if e.lines == 1 {
                0.0
            } else {
                i as f64 / (e.lines - 1) as f64
            };
            let f = e.f_min * libm::pow(e.f_max / e.f_min, frac);
            let f = (f / df).round().max(1.0) * df;
            let phase = 2.0 * PI * rng.uniform();
            if out.iter().all(|(g, _, _)| (g - f).abs() > 0.5 * df) {
                out.push((f, 1.0 / (2.0 * PI * f), phase));
            }
        }
        out
    }

    /// The reference (x_d, v_d, a_d) at the samples k Ts, k < duration / Ts.
    pub fn reference(&self) -> Vec<[f64; 3]> {
        let e = &self.excitation;
        let ts = self.scenario.controller.ts;
        let n = (e.duration / ts).round() as usize;
        let lines = self.lines();
        let raw = |t: f64| {
            let mut m = [0.0; 3];
            for &(f, a, ph) in &lines {
                let w = 2.0 * PI * f;
                let (s, c) = libm::sincos(w * t + ph);
                m[0] += a * s;
                m[1] += a * w * c;
                m[2] -= a * w * w * s;
            }
            m
        };
        let window = |t: f64| -> [f64; 3] {
            let tf = e.fade;
            let edge = |tau: f64, sign: f64| {
                let q = PI / tf;
                let (s, c) = libm::sincos(q * tau);
                [0.5 * (1.0 - c), sign * 0.5 * q * s, 0.5 * q * q * c]
            };
            if tf == 0.0 {
                [1.0, 0.0, 0.0]
            } else if t < tf {
                edge(t, 1.0)
            } else if t > e.duration - tf {
                edge(e.duration - t, -1.0)
            } else {
                [1.0, 0.0, 0.0]
            }
        };
        let mut out: Vec<[f64; 3]> = (0..n)
            .map(|k| {
                let t = k as f64 * ts;
                let (m, w) = (raw(t), window(t));
                [
                    w[0] * m[0],
                    w[1] * m[0] + w[0] * m[1],
                    w[2] * m[0] + 2.0 * w[1] * m[1] + w[0] * m[2],
                ]
            })
            .collect();
        let peak = out.iter().fold(0.0f64, |p, x| p.max(x[0].abs()));
        let scale = if peak > 0.0 { e.stroke / peak } else { 0.0 };
        for x in &mut out {
            for v in x.iter_mut() {
                *v *= scale;
            }
        }
        out
    }
}

/// Run the experiment natively (the same loop as the FMUs' co-simulation
/// with h = Ts): the controller tracks the reference, the plant's measured
/// z_pos, z_vel and the applied input are logged. Refuses a run that leaves
/// the stroke limit or saturates the pump.
pub fn run(design: &Design) -> Result<super::log::Log, String> {
    use crate::controller_filter::ControllerInputs;
    use crate::simulation::closed_loop::{inputs_of, Loop};
    let r = design.reference();
    let mut lp = Loop::new(&design.scenario).map_err(|e| e.to_string())?;
    let ts = lp.core.ts;
    let u_max = design.scenario.plant.u_max;
    let n = r.len();
    let (mut time, mut u, mut zp, mut zv) = (
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
    );
    for (k, xd) in r.iter().enumerate() {
        let x = lp.core.plant.true_state();
        if x[0].abs() > design.excitation.stroke_limit {
            return Err(format!(
                "t = {:.4} s: |x| = {:.3e} m left the stroke limit {:.3e} m: lower the stroke or make the loop stiffer",
                k as f64 * ts,
                x[0].abs(),
                design.excitation.stroke_limit
            ));
        }
        let z = lp.core.plant.measurement();
        let inputs = ControllerInputs {
            xd: nalgebra::Vector3::from(*xd),
            ..inputs_of(&lp.core.plant)
        };
        let uk = lp
            .core
            .controller
            .step_with(&inputs)
            .map_err(|e| format!("controller at sample {k}: {e:?}"))?
            .u;
        if uk.abs() >= u_max {
            return Err(format!(
                "t = {:.4} s: |u| = {:.3e} rad/s reaches the pump limit {u_max:e}: lower the stroke or f_max",
                k as f64 * ts,
                uk.abs()
            ));
        }
        if !lp.core.plant.advance(uk, ts) {
            return Err(format!("plant diverged at sample {k}"));
        }
        time.push(k as f64 * ts);
        u.push(uk);
        zp.push(z[0]);
        zv.push(z[1]);
    }
    Ok(super::log::Log {
        ts,
        time,
        u,
        z_pos: zp,
        z_vel: Some(zv),
        unused_columns: Vec::new(),
    })
}
