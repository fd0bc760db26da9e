//! Equation-error least squares on state-variable-filtered signals for the
//! reduced EHA model (SPEC 2.2, (2.3)), with the friction sign terms and a
//! negative a3 estimated as they are.
//!
//! (2.3) in continuous time, written with the velocity v = x2 only:
//!   v'' = -a3 v' - a2 v - a11 d/dt(v|v|/2) - a12 v|v| - a13 sgn v
//!         - c d/dt(sgn v) + b u.
//! * a11 x2 x3 sgn(x2) = a11 |v| v' = a11 d/dt(v|v|/2): the product term is
//!   an exact derivative, so the filter takes it without an acceleration
//!   signal.
//! * c d/dt(sgn v) is the term B(8) drops: differentiating the physical
//!   model (SPEC 2.3) gives it with c = a3f / M, an impulse at each velocity
//!   reversal (the acceleration jumps by 2 c). On the reduced model c = 0.
//!   Keeping it makes the regression exact on both the reduced and the
//!   physical plant; leaving it out would let the reversal impulses bias a13
//!   and a3. It is estimated and reported ("reversal", m/s^2).
//!
//! Filtering both sides with L(s) (see `svf`) gives, per sample, one linear
//! equation y = phi^T theta in theta = (a3, a2, a11, a12, a13, b, c):
//!   y   = s^2 L[v]
//!   phi = (-s L[v], -L[v], -s L[v|v|/2], -L[v|v|], -L[sgn v], L[u], -s L[sgn v]).
//!
//! The sign of each coefficient is free: a3 < 0 (Stribeck slope, SPEC 2.2)
//! comes out negative when the data say so.
//!
//! Rows are left out of the fit where the equation does not hold: the
//! filter's start, and stuck or dwelling intervals (|v| within the velocity
//! noise for several samples: with stiction the force balance of SPEC 2.3
//! is replaced by static friction there) with the filter's settling time
//! after each.
//!
//! Confidence intervals: the filtered residuals are coloured (the filter has
//! memory), so the ordinary (Phi^T Phi)^-1 s^2 would be too narrow; the
//! covariance is the Newey-West (Bartlett kernel) sandwich with a lag of the
//! filter's settling time. The conditioning is that of the regressor matrix
//! with unit-norm columns.

use super::log::Log;
use super::svf::{Hold, Svf};
use crate::models::nonlinear::{Friction, NonlinearEha};
use crate::models::sgn;
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// theta, in regression order, with units.
pub const PARAMS: [(&str, &str, &str); 7] = [
    (
        "a3",
        "1/s",
        "damping coefficient of x3 (negative: Stribeck slope)",
    ),
    ("a2", "1/s2", "stiffness coefficient of x2"),
    ("a11", "1/m", "friction x2 x3 sgn(x2) coefficient"),
    ("a12", "1/m2", "friction x2^2 sgn(x2) coefficient"),
    ("a13", "m/s3", "Coulomb sgn(x2) coefficient"),
    ("b", "m/rad/s2", "input gain"),
    (
        "reversal",
        "m/s2",
        "half the acceleration jump at a velocity reversal, a3f / M (0 on the reduced model)",
    ),
];

#[derive(Clone, Debug, PartialEq)]
pub struct Options {
    /// SVF cut-off, Hz.
    pub filter_hz: f64,
    /// Fraction of the log (its end) held out for validation.
    pub holdout: f64,
    /// Pump limit: rows at or beyond it are refused (None: not checked).
    pub u_max: Option<f64>,
    /// Refuse fits whose scaled regressor matrix is worse conditioned.
    pub max_condition: f64,
    /// Minimum velocity reversals in the estimation part.
    pub min_reversals: usize,
    /// Free-run windows on the held-out part, samples.
    pub free_run_window: usize,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            filter_hz: 60.0,
            holdout: 0.25,
            u_max: None,
            max_condition: 1e4,
            min_reversals: 6,
            free_run_window: 50,
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Coefficient {
    pub name: String,
    pub unit: String,
    pub estimate: f64,
    pub std_error: f64,
    /// 95 % interval (normal, +-1.96 standard errors).
    pub ci95_low: f64,
    pub ci95_high: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FitQuality {
    /// Equation error ||y - Phi theta|| / ||y|| of the filtered equation
    /// (one-step prediction of s^2 L[v]), estimation and held-out rows.
    pub one_step_nrmse_estimation: f64,
    pub one_step_nrmse_holdout: f64,
    /// Free runs of the identified model over windows of the held-out part,
    /// each started from the measured state, driven by the logged u.
    pub free_run_windows: usize,
    pub free_run_window_s: f64,
    pub free_run_pos_rmse: f64,
    pub free_run_vel_rmse: f64,
    /// 100 (1 - ||error|| / ||signal - its start||), %.
    pub free_run_pos_fit_percent: f64,
    pub free_run_vel_fit_percent: f64,
}

/// The linearisation of the identified model at the log's RMS speed v0:
/// omega_n^2 = a2 + 2 a12 v0, 2 zeta omega_n = a3 + a11 v0, gain = b
/// (d x3'/d x2 and d x3'/d x3 of (2.3) at |x2| = v0, x3 = 0).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LinearModel {
    pub at_speed: f64,
    pub omega_n2: f64,
    pub two_zeta_omega_n: f64,
    pub gain: f64,
    pub omega_n: f64,
    pub zeta: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Identification {
    pub ts: f64,
    pub samples: usize,
    pub estimation_rows: usize,
    pub holdout_rows: usize,
    /// Rows left out (filter start-up, stuck or dwelling near zero speed).
    pub excluded_rows: usize,
    pub velocity_source: String,
    pub filter_hz: f64,
    pub condition_number: f64,
    pub reversals: usize,
    pub coefficients: Vec<Coefficient>,
    pub fit: FitQuality,
    pub linear: LinearModel,
    /// Noise estimates from sixth differences (white-noise sigma).
    pub pos_noise_sigma: f64,
    pub vel_noise_sigma: f64,
    pub max_abs_u: f64,
    pub max_abs_vel: f64,
    pub unused_columns: Vec<String>,
    /// The held-out free runs: (time, z_pos, predicted pos, velocity,
    /// predicted vel, window index) per sample (not in the report file).
    #[serde(skip, default)]
    pub free_run_trace: Vec<[f64; 6]>,
}

impl Identification {
    pub fn value(&self, name: &str) -> f64 {
        self.coefficients
            .iter()
            .find(|c| c.name == name)
            .map(|c| c.estimate)
            .unwrap_or(f64::NAN)
    }

    pub fn coefficient(&self, name: &str) -> Option<&Coefficient> {
        self.coefficients.iter().find(|c| c.name == name)
    }

    /// The identified reduced model (2.3) with the sign friction.
    pub fn model(&self) -> NonlinearEha {
        NonlinearEha {
            a3: self.value("a3"),
            a2: self.value("a2"),
            a11: self.value("a11"),
            a12: self.value("a12"),
            a13: self.value("a13"),
            b: self.value("b"),
            friction: Friction::Sign,
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub enum FitError {
    Log(super::log::LogError),
    /// Too little excitation of a named kind.
    Excitation(String),
    IllConditioned {
        condition: f64,
        limit: f64,
        weakest: String,
    },
    BadOption(String),
}

impl std::fmt::Display for FitError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            FitError::Log(e) => write!(f, "{e}"),
            FitError::Excitation(e) => write!(f, "too little excitation: {e}"),
            FitError::IllConditioned { condition, limit, weakest } => write!(
                f,
                "ill-conditioned fit: condition number {condition:.3e} of the scaled regressors exceeds {limit:.1e}; the least excited direction is mostly {weakest}: excite more (amplitude, bandwidth, reversals) or log longer"
            ),
            FitError::BadOption(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for FitError {}

impl From<super::log::LogError> for FitError {
    fn from(e: super::log::LogError) -> Self {
        FitError::Log(e)
    }
}

/// sigma of white noise on `y` from its sixth differences: a smooth
/// signal's sixth difference is (omega Ts)^6 of it (4e-6 at 20 Hz and
/// 1 kHz), white noise's has variance C(12, 6) sigma^2 = 924 sigma^2.
pub fn noise_sigma(y: &[f64]) -> f64 {
    const C6: [f64; 7] = [1.0, -6.0, 15.0, -20.0, 15.0, -6.0, 1.0];
    let n = y.len().saturating_sub(6);
    if n == 0 {
        return 0.0;
    }
    let ss: f64 = (0..n)
        .map(|k| {
            let d: f64 = C6.iter().enumerate().map(|(i, c)| c * y[k + i]).sum();
            d * d
        })
        .sum();
    (ss / n as f64 / 924.0).sqrt()
}

/// Value and first derivative at `center` of the least-squares cubic
/// through y[center - half ..= center + half] (clipped to the signal).
pub fn local_cubic(y: &[f64], center: usize, half: usize, ts: f64) -> (f64, f64) {
    let lo = center.saturating_sub(half);
    let hi = (center + half).min(y.len() - 1);
    let n = hi - lo + 1;
    let mut a = DMatrix::zeros(n, 4);
    let mut r = DVector::zeros(n);
    for (i, k) in (lo..=hi).enumerate() {
        // In samples, for conditioning; the slope is scaled back below.
        let t = k as f64 - center as f64;
        a[(i, 0)] = 1.0;
        a[(i, 1)] = t;
        a[(i, 2)] = t * t;
        a[(i, 3)] = t * t * t;
        r[i] = y[k];
    }
    match a.svd(true, true).solve(&r, 1e-14) {
        Ok(c) => (c[0], c[1] / ts),
        Err(_) => (y[center], 0.0),
    }
}

/// Count velocity reversals with a hysteresis of `band` (noise-proof).
pub fn reversals(v: &[f64], band: f64) -> usize {
    let mut side = 0.0;
    let mut n = 0;
    for &x in v {
        let s = if x > band {
            1.0
        } else if x < -band {
            -1.0
        } else {
            continue;
        };
        if side != 0.0 && s != side {
            n += 1;
        }
        side = s;
    }
    n
}

/// The model the regression fits, integrated like the plant (RK4 substeps,
/// u held), with the reversal jump of the acceleration: when v changes sign
/// within a substep, x3 steps by -c (sgn v_new - sgn v_old).
pub fn simulate_window(
    model: &NonlinearEha,
    reversal: f64,
    x0: [f64; 3],
    u: &[f64],
    ts: f64,
) -> Vec<[f64; 3]> {
    const SUB: usize = 4;
    let mut x = nalgebra::Vector3::from(x0);
    let mut out = Vec::with_capacity(u.len());
    for &uk in u {
        out.push([x[0], x[1], x[2]]);
        for _ in 0..SUB {
            let before = sgn(x[1]);
            x = model.rk4_step(&x, uk, ts / SUB as f64);
            let after = sgn(x[1]);
            if after != before {
                x[2] -= reversal * (after - before);
            }
        }
    }
    out
}

pub fn identify(log: &Log, opt: &Options) -> Result<Identification, FitError> {
    if !(opt.holdout > 0.0 && opt.holdout < 0.9) {
        return Err(FitError::BadOption(format!(
            "--holdout {} must lie in (0, 0.9)",
            opt.holdout
        )));
    }
    if !(opt.filter_hz > 0.0 && opt.filter_hz < 0.25 / log.ts) {
        return Err(FitError::BadOption(format!(
            "--filter-hz {} must lie in (0, {}) (a quarter of the sample rate)",
            opt.filter_hz,
            0.25 / log.ts
        )));
    }
    if let Some(u_max) = opt.u_max {
        log.check_saturation(u_max)?;
    }
    let n = log.len();
    let ts = log.ts;
    // Velocity: measured, or the fourth-order central difference of the
    // position, (-p[k+2] + 8 p[k+1] - 8 p[k-1] + p[k-2]) / (12 Ts): its gain
    // error (omega Ts)^4 / 30 is negligible, where the two-point difference's
    // (omega Ts)^2 / 6 (2.6e-3 at 20 Hz) biases the small friction terms
    // the way a first-order hold does (see `svf`). The ends repeat their
    // neighbours.
    let (v, source) = match &log.z_vel {
        Some(v) => (v.clone(), "z_vel (measured)"),
        None => {
            let p = &log.z_pos;
            let mut v = vec![0.0; n];
            for k in 2..n - 2 {
                v[k] = (-p[k + 2] + 8.0 * p[k + 1] - 8.0 * p[k - 1] + p[k - 2]) / (12.0 * ts);
            }
            (v[0], v[1]) = (v[2], v[2]);
            (v[n - 1], v[n - 2]) = (v[n - 3], v[n - 3]);
            (v, "fourth-order central difference of z_pos")
        }
    };
    let pos_sigma = noise_sigma(&log.z_pos);
    let vel_sigma = noise_sigma(&v);
    let u_std = {
        let m = log.u.iter().sum::<f64>() / n as f64;
        (log.u.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / n as f64).sqrt()
    };
    if !(u_std > 0.0) {
        return Err(FitError::Excitation(
            "column 'u' is constant over the whole log".into(),
        ));
    }
    let lambda = 2.0 * std::f64::consts::PI * opt.filter_hz;
    let svf = Svf::new(lambda, ts);
    let settle = svf.settle_samples();

    // Rows where the equation does not hold: the actuator stuck or dwelling
    // (with Coulomb friction the physical EHA sticks at most reversals
    // until the pressure overcomes a3f, SPEC 2.3; there v = 0 and the
    // reduced equation's b u is not balanced). Evidence: over 3 samples
    // the position moves less than 4 noise bounds (sqrt(3) sigma each),
    // or |v| stays within 3 noise sigma for 5 samples. Such runs and the
    // filter's settling time after each are left out.
    let band = (3.0 * vel_sigma).max(1e-6);
    let still = (4.0 * 3f64.sqrt() * pos_sigma).max(1e-9);
    let mut flag = vec![false; n];
    for k in 0..n.saturating_sub(2) {
        let w = &log.z_pos[k..k + 3];
        let ptp =
            w.iter().fold(f64::MIN, |m, x| m.max(*x)) - w.iter().fold(f64::MAX, |m, x| m.min(*x));
        if ptp <= still {
            flag[k..k + 3].fill(true);
        }
    }
    let mut k = 0;
    while k < n {
        if v[k].abs() <= band {
            let start = k;
            while k < n && v[k].abs() <= band {
                k += 1;
            }
            if k - start >= 5 {
                flag[start..k].fill(true);
            }
        } else {
            k += 1;
        }
    }
    let mut excluded = vec![false; n];
    excluded[..settle.min(n)].fill(true);
    // The cubic reconstruction clamps at the last two samples.
    excluded[n.saturating_sub(2)..].fill(true);
    let mut k = 0;
    while k < n {
        if flag[k] {
            let start = k;
            while k < n && flag[k] {
                k += 1;
            }
            excluded[start..(k + settle).min(n)].fill(true);
        } else {
            k += 1;
        }
    }

    let abs_v: Vec<f64> = v.iter().map(|x| x * x.abs()).collect();
    let half_abs: Vec<f64> = abs_v.iter().map(|x| 0.5 * x).collect();
    let fv = svf.filter(&v, Hold::Cubic);
    let fg = svf.filter(&half_abs, Hold::Cubic);
    let fh = svf.filter(&abs_v, Hold::Cubic);
    let fs = svf.filter_sign(&v);
    let fu = svf.filter(&log.u, Hold::Zero);
    let row = |k: usize| -> ([f64; 7], f64) {
        (
            [
                -fv[k][1], -fv[k][0], -fg[k][1], -fh[k][0], -fs[k][0], fu[k][0], -fs[k][1],
            ],
            fv[k][2],
        )
    };

    let split = ((1.0 - opt.holdout) * n as f64) as usize;
    let est: Vec<usize> = (0..split).filter(|&k| !excluded[k]).collect();
    let hold: Vec<usize> = (split..n).filter(|&k| !excluded[k]).collect();
    if est.len() < 200 || hold.len() < 100 {
        return Err(FitError::Excitation(format!(
            "only {} estimation and {} held-out rows remain after leaving out the filter start and {} rows where the actuator dwells or sticks at |v| <= {band:.2e} m/s: the actuator must keep moving",
            est.len(),
            hold.len(),
            excluded.iter().filter(|e| **e).count()
        )));
    }
    let rev = reversals(&v[..split], band);
    if rev < opt.min_reversals {
        return Err(FitError::Excitation(format!(
            "{rev} velocity reversals in the estimation part (rows 2..{}, column '{}'); the friction terms a11, a12, a13 and the reversal term need at least {}",
            split + 1,
            if log.z_vel.is_some() { "z_vel" } else { "z_pos" },
            opt.min_reversals
        )));
    }

    let p = PARAMS.len();
    let mut a = DMatrix::zeros(est.len(), p);
    let mut y = DVector::zeros(est.len());
    for (i, &k) in est.iter().enumerate() {
        let (phi, yk) = row(k);
        for j in 0..p {
            a[(i, j)] = phi[j];
        }
        y[i] = yk;
    }
    let norms: Vec<f64> = (0..p).map(|j| a.column(j).norm()).collect();
    for (j, nj) in norms.iter().enumerate() {
        if !(*nj > 0.0) {
            return Err(FitError::Excitation(format!(
                "the regressor of {} is identically zero",
                PARAMS[j].0
            )));
        }
    }
    let mut scaled = a.clone();
    for (j, nj) in norms.iter().enumerate() {
        scaled.column_mut(j).scale_mut(1.0 / nj);
    }
    let svd = scaled.clone().svd(true, true);
    let smax = svd.singular_values.max();
    let (imin, smin) = svd.singular_values.argmin();
    let condition = smax / smin;
    if !(condition <= opt.max_condition) {
        let vt = svd.v_t.as_ref().expect("V^T requested");
        let dir = vt.row(imin);
        let mut idx: Vec<usize> = (0..p).collect();
        idx.sort_by(|&i, &j| dir[j].abs().total_cmp(&dir[i].abs()));
        let weakest = idx[..2]
            .iter()
            .map(|&j| PARAMS[j].0)
            .collect::<Vec<_>>()
            .join(" against ");
        return Err(FitError::IllConditioned {
            condition,
            limit: opt.max_condition,
            weakest,
        });
    }
    let beta = svd
        .solve(&y, 0.0)
        .map_err(|e| FitError::BadOption(format!("least squares failed: {e}")))?;
    let theta: Vec<f64> = (0..p).map(|j| beta[j] / norms[j]).collect();

    // Newey-West covariance of beta, then back to theta's units.
    let resid = &y - &scaled * &beta;
    let lag = settle;
    let mut s = DMatrix::<f64>::zeros(p, p);
    for l in 0..=lag {
        let w = if l == 0 {
            1.0
        } else {
            1.0 - l as f64 / (lag + 1) as f64
        };
        let mut g = DMatrix::<f64>::zeros(p, p);
        for i in l..est.len() {
            let ri = scaled.row(i) * resid[i];
            let rj = scaled.row(i - l) * resid[i - l];
            g += ri.transpose() * rj;
        }
        if l == 0 {
            s += g;
        } else {
            s += (&g + g.transpose()) * w;
        }
    }
    let xtx_inv = (scaled.transpose() * &scaled)
        .try_inverse()
        .ok_or_else(|| FitError::Excitation("singular regressor matrix".into()))?;
    let cov = &xtx_inv * s * &xtx_inv;
    let coefficients = (0..p)
        .map(|j| {
            let se = cov[(j, j)].max(0.0).sqrt() / norms[j];
            Coefficient {
                name: PARAMS[j].0.into(),
                unit: PARAMS[j].1.into(),
                estimate: theta[j],
                std_error: se,
                ci95_low: theta[j] - 1.96 * se,
                ci95_high: theta[j] + 1.96 * se,
            }
        })
        .collect::<Vec<_>>();

    let nrmse = |rows: &[usize]| {
        let (mut e2, mut y2) = (0.0, 0.0);
        for &k in rows {
            let (phi, yk) = row(k);
            let pred: f64 = phi.iter().zip(&theta).map(|(a, b)| a * b).sum();
            e2 += (yk - pred) * (yk - pred);
            y2 += yk * yk;
        }
        (e2 / y2).sqrt()
    };

    let model = NonlinearEha {
        a3: theta[0],
        a2: theta[1],
        a11: theta[2],
        a12: theta[3],
        a13: theta[4],
        b: theta[5],
        friction: Friction::Sign,
    };
    // Free runs over held-out windows without excluded rows.
    let h = opt.free_run_window.max(2);
    let (mut ep2, mut sp2, mut ev2, mut sv2, mut windows) = (0.0, 0.0, 0.0, 0.0, 0usize);
    let mut trace = Vec::new();
    let mut k0 = split + 10;
    while k0 + h + 10 < n {
        if (k0..k0 + h).any(|k| excluded[k]) {
            k0 += h;
            continue;
        }
        let (v0, a0) = local_cubic(&v, k0, 6, ts);
        let sim = simulate_window(
            &model,
            theta[6],
            [log.z_pos[k0], v0, a0],
            &log.u[k0..k0 + h],
            ts,
        );
        let vmean = v[k0..k0 + h].iter().sum::<f64>() / h as f64;
        for (i, x) in sim.iter().enumerate() {
            let k = k0 + i;
            ep2 += (x[0] - log.z_pos[k]).powi(2);
            sp2 += (log.z_pos[k] - log.z_pos[k0]).powi(2);
            ev2 += (x[1] - v[k]).powi(2);
            trace.push([log.time[k], log.z_pos[k], x[0], v[k], x[1], windows as f64]);
            sv2 += (v[k] - vmean).powi(2);
        }
        windows += 1;
        k0 += h;
    }
    let count = (windows * h).max(1) as f64;
    let fit = FitQuality {
        one_step_nrmse_estimation: nrmse(&est),
        one_step_nrmse_holdout: nrmse(&hold),
        free_run_windows: windows,
        free_run_window_s: h as f64 * ts,
        free_run_pos_rmse: (ep2 / count).sqrt(),
        free_run_vel_rmse: (ev2 / count).sqrt(),
        free_run_pos_fit_percent: 100.0 * (1.0 - (ep2 / sp2).sqrt()),
        free_run_vel_fit_percent: 100.0 * (1.0 - (ev2 / sv2).sqrt()),
    };
    let v_rms = (v.iter().map(|x| x * x).sum::<f64>() / n as f64).sqrt();
    let omega_n2 = model.a2 + 2.0 * model.a12 * v_rms;
    let two_zeta_omega_n = model.a3 + model.a11 * v_rms;
    let omega_n = omega_n2.max(0.0).sqrt();
    let linear = LinearModel {
        at_speed: v_rms,
        omega_n2,
        two_zeta_omega_n,
        gain: model.b,
        omega_n,
        zeta: two_zeta_omega_n / (2.0 * omega_n),
    };
    Ok(Identification {
        ts,
        samples: n,
        estimation_rows: est.len(),
        holdout_rows: hold.len(),
        excluded_rows: excluded.iter().filter(|e| **e).count(),
        velocity_source: source.into(),
        filter_hz: opt.filter_hz,
        condition_number: condition,
        reversals: rev,
        coefficients,
        fit,
        linear,
        pos_noise_sigma: pos_sigma,
        vel_noise_sigma: vel_sigma,
        max_abs_u: log.u.iter().fold(0.0, |m: f64, x| m.max(x.abs())),
        max_abs_vel: v.iter().fold(0.0, |m: f64, x| m.max(x.abs())),
        unused_columns: log.unused_columns.clone(),
        free_run_trace: trace,
    })
}
