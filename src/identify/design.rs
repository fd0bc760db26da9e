//! Controller design from an identified model: the sliding surface by the
//! discrete Riccati equation (B(20)-(35), `crate::surface`), Misawa's DSMC
//! gains (B(36)-(40), E(24)-(28)) from the identified coefficients and their
//! confidence intervals, the filter bounds from the measured noise, and the
//! checks the seed requires.
//!
//! Choices (the seed gives rules, not a procedure):
//! * Surface weights from a sliding bandwidth: for the double integrator of
//!   the regular form, Q = diag(w^4, 2 w^2 (2 zeta^2 - 1), 1) places the
//!   continuous LQ sliding poles at s^2 + 2 zeta w s + w^2 (zeta = 1: both
//!   at -w); the DARE then gives their discrete counterparts at Ts.
//! * beta, E(3): b lies in [b^ / beta, beta b^]; the interval of b is the
//!   larger of its 95 % confidence half-width and the `uncertainty`
//!   fraction the user asks to be robust to.
//! * Sigma, E(26)-(27), bounds |C (f - f^)| = |delta f3| (C = [c1, c2, 1])
//!   over the reference's envelope (|x2| <= v_max, |x3| <= a_max):
//!   sum_i |delta theta_i| max |regressor_i| for a3, a2, a11, a12, a13, with
//!   the same per-coefficient interval as beta. The reversal impulse
//!   (2 a3f / M once per reversal) is a transient, not a persistent bound:
//!   it is reported, not put into Sigma (which it would inflate to 2 c / Ts).
//!   That bound ignores the estimation noise in S = C e, which moves S
//!   every step; Sigma is therefore chosen by simulating the designed loop
//!   on the identified model (and the corners of the b and a2 intervals)
//!   over a grid from the bound up (see `design`).
//! * eps = `eps_fraction` Sigma, Kc = Sigma + 2 eps (E(26) at equality):
//!   inside the layer, on the model, S_{k+1} = -eps / (Sigma + eps) S_k.
//! * Layer stability factor: with b in [b^ / beta, beta b^] the inside-layer
//!   map is S_{k+1} = (1 - g) S_k with g = (b / b^) beta Ts Kc / phi_0,
//!   phi_0 = Ts/2 ((1 + beta^2) Sigma + 2 beta^2 eps) the smallest layer of
//!   B(40); both ends of the range of 1 - g must lie in (-1, 1).
//! * SVSF boundary layers C(32): twice the measurement-noise bound, the
//!   bound taken as sqrt(3) sigma (uniform noise) of the estimated sigma.

use super::fit::Identification;
use crate::controller_filter::config::ControllerConfig;
use crate::models::plant_config::PUMP_SPEED_LIMIT;
use crate::params::{ParamTable, ParamValue};
use crate::reference::{Reference, ReferenceKind};
use crate::simulation::closed_loop::run;
use crate::simulation::metrics::Metrics;
use crate::simulation::scenario::Scenario;
use serde::{Deserialize, Serialize};

/// What the pump limit is when neither `--u-max` nor the log's scenario
/// gives one.
pub const DEFAULT_PUMP_LIMIT_SOURCE: &str =
    "EhaPlant's default (neither --u-max nor a scenario beside the log)";

/// The pump limit the design uses and where it comes from: `--u-max` if
/// given, else the one `eha identify` read from the log's scenario (in the
/// report), else EhaPlant's default 3000 rpm.
pub fn pump_limit(cli: Option<f64>, id: &Identification) -> (f64, String) {
    match (cli, id.pump_limit) {
        (Some(u), _) => (u, "--u-max".into()),
        (None, Some(u)) => (u, id.pump_limit_source.clone()),
        (None, None) => (PUMP_SPEED_LIMIT, DEFAULT_PUMP_LIMIT_SOURCE.into()),
    }
}

/// The thesis EHA's reversal term a3f / M = 46 N / 20 kg = 2.3 m/s^2
/// (SPEC 2.2), the plant the algorithms' default friction_comp was chosen
/// on (`ControllerConfig::friction_comp_in_use`).
pub const THESIS_REVERSAL: f64 = 46.0 / 20.0;

/// friction_comp from the identified reversal term c, and why.
///
/// friction_comp is in the reversal term's own unit: the controller feeds
/// the pressure step of an acceleration jump of 2 friction_comp forward at
/// the reference's reversals (crates/eha-core/src/control/friction.rs), and the plant's
/// jump is 2 a3f / M = 2 c (SPEC 5.2; the term B(8) drops). The designed
/// SSMCF also runs its disturbance estimate (dob_gain), which rebuilds part
/// of that step by feedback: its default friction_comp, 0.4, was chosen
/// with it on the thesis EHA, whose c is 2.3, so the feedforward carries the
/// share 0.4 / 2.3 of the jump. The design keeps that share for the
/// identified c: friction_comp = c 0.4 / 2.3 (the default on the thesis
/// EHA; measured in docs/identify.md against the full c and against the
/// default). A reversal term the log does not determine (its interval
/// contains 0: with stiction most reversals stick and are left out of the
/// fit; the reduced plant has none) leaves the algorithm's default (-1),
/// measured better than 0 on four of the five physical logs where that happened
/// (friction_comp_choices in tests/identify.rs, docs/identify.md).
pub fn friction_comp(id: &Identification, algorithm: i32) -> (f64, String) {
    let default = ControllerConfig {
        algorithm,
        friction_comp: -1.0,
        ..ControllerConfig::default()
    }
    .friction_comp_in_use();
    match id.coefficient("reversal") {
        Some(r) if r.identifiable && r.estimate > 0.0 => (
            r.estimate * default / THESIS_REVERSAL,
            format!(
                "identified reversal term {:.4} m/s2 x {default} / {THESIS_REVERSAL} (the algorithm's default share on the thesis EHA)",
                r.estimate
            ),
        ),
        Some(r) if r.identifiable => (
            0.0,
            format!(
                "off: the identified reversal term {:.4e} m/s2 is not positive (Coulomb friction opposes the motion)",
                r.estimate
            ),
        ),
        Some(_) => (
            -1.0,
            format!(
                "-1, the algorithm's default ({default}): the reversal term is not identifiable from the log"
            ),
        ),
        None => (0.0, "off: the report has no reversal term".into()),
    }
}

/// The algorithm designed: the SSMCF (DSMC + SVSF), E.
pub const ALGORITHM: i32 = 2;

#[derive(Clone, Debug, PartialEq)]
pub struct Requirements {
    pub ts: f64,
    /// Pump limit, rad/s, and where it came from (`--u-max`, the log's
    /// scenario or EhaPlant's default: `pump_limit`).
    pub u_max: f64,
    pub u_max_source: String,
    /// Sliding bandwidth (Hz) and damping, or explicit LQ weights.
    pub bandwidth_hz: f64,
    pub damping: f64,
    pub q: Option<[f64; 3]>,
    /// Relative coefficient error to be robust to on top of the intervals.
    pub uncertainty: f64,
    pub eps_fraction: f64,
    pub mu: f64,
    /// The reference the loop will track (controller's `reference` codes
    /// 1 periodic, 2 sine, 3 quasi-step, 4 constant) for the envelope.
    pub reference: i32,
    pub ref_amplitude: f64,
    pub ref_period: f64,
}

impl Default for Requirements {
    fn default() -> Self {
        Requirements {
            ts: 1e-3,
            u_max: PUMP_SPEED_LIMIT,
            u_max_source: DEFAULT_PUMP_LIMIT_SOURCE.into(),
            bandwidth_hz: 16.0,
            damping: 1.0,
            q: None,
            uncertainty: 0.0,
            eps_fraction: 0.125,
            mu: 0.5,
            reference: 1,
            ref_amplitude: 0.01,
            ref_period: 4.0,
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ControllerDesign {
    pub ts: f64,
    pub coefficients: [f64; 6],
    pub q: [f64; 3],
    pub c: [f64; 3],
    /// Discrete sliding poles (re, im), their modulus, and the continuous
    /// equivalents ln(z) / Ts as natural frequency (Hz) and damping.
    pub sliding_poles: Vec<[f64; 2]>,
    pub sliding_pole_modulus: Vec<f64>,
    pub sliding_hz: Vec<f64>,
    pub sliding_damping: Vec<f64>,
    pub beta: f64,
    pub sigma: f64,
    pub eps: f64,
    pub kc: f64,
    pub mu: f64,
    pub phi_min: f64,
    /// E(26): Kc >= Sigma + 2 eps.
    pub e26_ok: bool,
    /// Inside-layer factor range over the b interval; stable if in (-1, 1).
    pub layer_factor_min: f64,
    pub layer_factor_max: f64,
    pub layer_stable: bool,
    pub envelope_vel: f64,
    pub envelope_acc: f64,
    /// |u| the equivalent control needs at the envelope, rad/s.
    pub u_needed: f64,
    pub u_max: f64,
    #[serde(default)]
    pub u_max_source: String,
    /// The reversal feedforward written (`friction_comp`) and why.
    #[serde(default)]
    pub friction_comp: f64,
    #[serde(default)]
    pub friction_comp_source: String,
    /// Acceleration jump at a reversal, 2 c (not covered by Sigma).
    pub reversal_jump: f64,
    pub svsf_psi_pos: f64,
    pub svsf_psi_vel: f64,
    pub reference: i32,
    pub ref_amplitude: f64,
    pub ref_period: f64,
    /// Sigma from the coefficient intervals alone (the analytic bound).
    pub sigma_model: f64,
    /// The Sigma candidates simulated and the worst max |e_pos| of each
    /// over the identified model and the corners of the b and a2 intervals.
    pub sigma_candidates: Vec<f64>,
    pub sigma_worst_error: Vec<f64>,
    /// Predicted worst max |e_pos| of the chosen design, m.
    pub predicted_max_error: f64,
    pub ekf_r_pos: f64,
    pub ekf_r_vel: f64,
    pub warnings: Vec<String>,
}

fn envelope(req: &Requirements) -> Result<(f64, f64), String> {
    let (a, p) = (req.ref_amplitude, req.ref_period);
    let kind = match req.reference {
        1 => ReferenceKind::Periodic {
            amplitude: a,
            period: p,
        },
        2 => ReferenceKind::Sine {
            amplitude: a,
            period: p,
        },
        3 => ReferenceKind::QuasiStep {
            amplitude: a,
            rise: p,
        },
        4 => ReferenceKind::Constant { value: a },
        r => return Err(format!("--reference {r} is not 1..4")),
    };
    let mut r = Reference::new(kind, req.ts);
    let n = ((2.0 * p / req.ts) as usize).clamp(10, 10_000_000);
    let (mut v, mut acc) = (0.0f64, 0.0f64);
    for _ in 0..n {
        let x = r.current();
        v = v.max(x[1].abs());
        acc = acc.max(x[2].abs());
        r.advance();
    }
    Ok((v, acc))
}

pub fn design(id: &Identification, req: &Requirements) -> Result<ControllerDesign, String> {
    let pos = |k: &str, v: f64| {
        if v > 0.0 && v.is_finite() {
            Ok(())
        } else {
            Err(format!("{k} = {v} must be > 0"))
        }
    };
    pos("--ts", req.ts)?;
    pos("--u-max", req.u_max)?;
    pos("--eps-fraction", req.eps_fraction)?;
    if !(req.uncertainty >= 0.0 && req.uncertainty < 1.0) {
        return Err(format!(
            "--uncertainty {} must lie in [0, 1)",
            req.uncertainty
        ));
    }
    if !(req.mu > 0.0 && req.mu < 1.0) {
        return Err(format!("--mu {} must lie in (0, 1), E(27)", req.mu));
    }
    let q = match req.q {
        Some(q) => q,
        None => {
            pos("--bandwidth-hz", req.bandwidth_hz)?;
            if !(req.damping > std::f64::consts::FRAC_1_SQRT_2) {
                return Err(format!(
                    "--damping {} must exceed 1/sqrt(2) (the velocity weight 2 w^2 (2 zeta^2 - 1) must be positive)",
                    req.damping
                ));
            }
            let w = 2.0 * std::f64::consts::PI * req.bandwidth_hz;
            [
                w.powi(4),
                2.0 * w * w * (2.0 * req.damping * req.damping - 1.0),
                1.0,
            ]
        }
    };
    let qm = nalgebra::Matrix3::from_diagonal(&nalgebra::Vector3::from(q));
    let surf = crate::surface::design(req.ts, &qm)
        .map_err(|e| format!("surface design for Q = diag{q:?}: {e:?}"))?;
    let mut warnings = Vec::new();
    let model = id.model();
    let c = surf.c;
    if model.b * c[2] == 0.0 {
        return Err("identified b = 0: C b^ = 0, the actuator cannot be controlled".into());
    }
    if model.b < 0.0 {
        warnings.push(format!(
            "identified b = {} is negative: check the sign convention of u and z_pos",
            model.b
        ));
    }
    let half = |name: &str| -> f64 {
        let c = id.coefficient(name).expect("identified coefficient");
        (1.96 * c.std_error).max(req.uncertainty * c.estimate.abs())
    };
    let (bh, db) = (model.b.abs(), half("b"));
    let _ = db;
    if db >= bh {
        return Err(format!(
            "the interval of b ({bh:e} +- {db:e}) includes 0: the input gain is not identified well enough to design a sliding-mode law"
        ));
    }
    let beta = ((bh + db) / bh).max(bh / (bh - db)).max(1.0);
    let (v, a) = envelope(req)?;
    let db = half("b");
    let sigma =
        half("a3") * a + half("a2") * v + half("a11") * v * a + half("a12") * v * v + half("a13");
    // A floor keeps the layer away from zero when the intervals are tiny:
    // the velocity-noise level seen through the a2 and a3 rows.
    let noise_floor =
        model.a2.abs() * id.vel_noise_sigma * req.ts + model.a3.abs() * id.vel_noise_sigma;
    let sigma_model = sigma.max(noise_floor);
    // Equivalent control at the envelope: b u must cover the drift f3 (2.3)
    // at |x2| = v, |x3| = a (the triangle inequality bound).
    let u_needed = (model.a3.abs() * a
        + model.a2.abs() * v
        + model.a11.abs() * v * a
        + model.a12.abs() * v * v
        + model.a13.abs())
        / bh;
    if u_needed > req.u_max {
        warnings.push(format!(
            "the equivalent control at the envelope needs |u| ~ {u_needed:.3e} rad/s above the pump limit {:.3e}",
            req.u_max
        ));
    }
    let mut poles = Vec::new();
    let (mut modulus, mut hz, mut damping) = (Vec::new(), Vec::new(), Vec::new());
    for (re, im) in surf.sliding_eigenvalues {
        poles.push([re, im]);
        let m = (re * re + im * im).sqrt();
        modulus.push(m);
        // s = ln z / Ts
        let (sr, si) = (libm::log(m) / req.ts, libm::atan2(im, re) / req.ts);
        let wn = (sr * sr + si * si).sqrt();
        hz.push(wn / (2.0 * std::f64::consts::PI));
        damping.push(if wn > 0.0 { -sr / wn } else { 1.0 });
        if m >= 1.0 {
            return Err(format!(
                "sliding pole {re} + {im} i is not inside the unit circle"
            ));
        }
    }
    let pos_bound = 3f64.sqrt() * id.pos_noise_sigma;
    let vel_bound = 3f64.sqrt() * id.vel_noise_sigma;
    let b2 = beta * beta;
    let fc = friction_comp(id, ALGORITHM);
    let with_sigma = |sigma: f64| -> ControllerDesign {
        let eps = req.eps_fraction * sigma;
        let kc = sigma + 2.0 * eps; // E(26)
        let phi_min = 0.5 * req.ts * ((1.0 + b2) * sigma + 2.0 * b2 * eps); // B(40), p^ = 0
        let g_lo = req.ts * kc / phi_min; // b = b^ / beta
        let g_hi = b2 * req.ts * kc / phi_min; // b = beta b^
        let (f_min, f_max) = (1.0 - g_hi, 1.0 - g_lo);
        ControllerDesign {
            ts: req.ts,
            coefficients: model.coefficients(),
            q,
            c,
            sliding_poles: poles.clone(),
            sliding_pole_modulus: modulus.clone(),
            sliding_hz: hz.clone(),
            sliding_damping: damping.clone(),
            beta,
            sigma,
            eps,
            kc,
            mu: req.mu,
            phi_min,
            e26_ok: kc >= sigma + 2.0 * eps,
            layer_factor_min: f_min,
            layer_factor_max: f_max,
            layer_stable: f_min > -1.0 && f_max < 1.0,
            envelope_vel: v,
            envelope_acc: a,
            u_needed,
            u_max: req.u_max,
            u_max_source: req.u_max_source.clone(),
            friction_comp: fc.0,
            friction_comp_source: fc.1.clone(),
            reversal_jump: 2.0 * id.value("reversal"),
            svsf_psi_pos: 2.0 * pos_bound.max(1e-12),
            svsf_psi_vel: 2.0 * vel_bound.max(1e-12),
            ekf_r_pos: id.pos_noise_sigma.powi(2).max(1e-20),
            ekf_r_vel: id.vel_noise_sigma.powi(2).max(1e-20),
            reference: req.reference,
            ref_amplitude: req.ref_amplitude,
            ref_period: req.ref_period,
            sigma_model,
            sigma_candidates: Vec::new(),
            sigma_worst_error: Vec::new(),
            predicted_max_error: f64::NAN,
            warnings: warnings.clone(),
        }
    };
    // Sigma by simulation on the identified model: the analytic bound
    // covers the model error only; the estimation noise in S = C e also
    // moves S every step (c_vel times the velocity noise is already
    // 191 x 1e-4 on the thesis EHA), which the bound does not see. The
    // candidates are sigma_model and a log grid 1 .. 1e3 above it; each is
    // run on the identified plant and at the corners of the b and a2
    // intervals with the log's noise; the smallest Sigma within 2 % of the
    // lowest worst-case max |e_pos| wins (a larger one only widens the layer).
    let coeffs = model.coefficients();
    let (da2, dbb) = (half("a2"), db);
    let mut corners = vec![coeffs];
    for (sa, sb) in [(-1.0, -1.0), (-1.0, 1.0), (1.0, -1.0), (1.0, 1.0)] {
        let mut c = coeffs;
        c[1] += sa * da2;
        c[5] += sb * dbb * model.b.signum();
        corners.push(c);
    }
    let mut candidates = vec![sigma_model];
    for i in 0..=12 {
        let s = libm::pow(10.0, i as f64 / 4.0);
        if s > sigma_model * 1.01 {
            candidates.push(s);
        }
    }
    let worst: Vec<f64> = candidates
        .iter()
        .map(|&sg| {
            let d = with_sigma(sg);
            corners
                .iter()
                .map(|c| simulate(&d, *c, id))
                .fold(0.0, f64::max)
        })
        .collect();
    let lowest = worst.iter().copied().fold(f64::INFINITY, f64::min);
    let best = (0..candidates.len())
        .find(|&i| worst[i] <= 1.02 * lowest)
        .unwrap_or(0);
    if !worst[best].is_finite() {
        return Err(format!(
            "no Sigma in {:?} gives a stable loop on the identified model: lower the bandwidth",
            candidates
        ));
    }
    let mut d = with_sigma(candidates[best]);
    d.sigma_candidates = candidates;
    d.sigma_worst_error = worst.clone();
    d.predicted_max_error = worst[best];
    Ok(d)
}

impl ControllerDesign {
    /// The `[controller]` parameters, by their FMU names, in table order.
    pub fn controller_params(&self) -> Vec<(&'static str, ParamValue)> {
        let [a3, a2, a11, a12, a13, b] = self.coefficients;
        use ParamValue::{Integer as I, Real as R};
        vec![
            ("Ts", R(self.ts)),
            ("algorithm", I(ALGORITHM)),
            ("param_set", I(0)),
            ("a3", R(a3)),
            ("a2", R(a2)),
            ("a11", R(a11)),
            ("a12", R(a12)),
            ("a13", R(a13)),
            ("b", R(b)),
            ("surface", I(0)),
            ("c_pos", R(self.c[0])),
            ("c_vel", R(self.c[1])),
            ("c_acc", R(self.c[2])),
            ("beta", R(self.beta)),
            ("mu", R(self.mu)),
            ("dsmc_kc", R(self.kc)),
            ("phi_sigma", R(self.sigma)),
            ("phi_eps", R(self.eps)),
            ("svsf_psi_pos", R(self.svsf_psi_pos)),
            ("svsf_psi_vel", R(self.svsf_psi_vel)),
            ("ekf_r_pos", R(self.ekf_r_pos)),
            ("ekf_r_vel", R(self.ekf_r_vel)),
            ("u_max", R(self.u_max)),
            ("friction_comp", R(self.friction_comp)),
            ("reference", I(self.reference)),
            ("ref_amplitude", R(self.ref_amplitude)),
            ("ref_period", R(self.ref_period)),
        ]
    }

    /// Apply the designed parameters to a controller configuration.
    pub fn apply(&self, cfg: &mut ControllerConfig) -> Result<(), String> {
        for (k, v) in self.controller_params() {
            cfg.set_by_name(k, v)?;
        }
        Ok(())
    }
}

/// Max |e_pos| of the designed loop (8 s of the reference, or two periods)
/// on the reduced plant with the given coefficients and the log's noise.
fn simulate(d: &ControllerDesign, coeffs: [f64; 6], id: &Identification) -> f64 {
    let mut s = Scenario::default();
    if d.apply(&mut s.controller).is_err() {
        return f64::INFINITY;
    }
    // The designed friction_comp stays in: on the reduced model (no
    // reversal jump) its feedforward is a disturbance at each reversal,
    // which Sigma then covers. Measured (friction_comp_choices in
    // tests/identify.rs, thesis EHA with stiction, seed 7001): 4.6e-6 m on
    // the plant, against 2.3e-5 m when Sigma was chosen without it.
    s.stop_time = (2.0 * d.ref_period).clamp(1.0, 16.0);
    let p = &mut s.plant;
    p.ts = d.ts;
    p.model = 2;
    p.param_set = 0;
    p.coeffs = coeffs;
    p.friction = 0;
    // The measured noise as uniform bounds (the quantisation is inside it).
    p.v_max = [
        3f64.sqrt() * id.pos_noise_sigma,
        3f64.sqrt() * id.vel_noise_sigma,
    ];
    p.quantum = 0.0;
    match run(&s, |_| {}) {
        Ok(t) => {
            let m = Metrics::of(&t).tracking_max[0];
            if m.is_finite() {
                m
            } else {
                f64::INFINITY
            }
        }
        Err(_) => f64::INFINITY,
    }
}
