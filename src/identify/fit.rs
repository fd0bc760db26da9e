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
//! statistical covariance is the Newey-West (Bartlett kernel) sandwich with
//! a lag of the filter's settling time. It takes (2.3) as exact, which the
//! physical plant is not near v = 0 (stick-slip, the reversal
//! reconstruction): the structural part comes from refits that are each
//! consistent if (2.3) holds (`sensitivity_variants`, `structural_error`),
//! and the 95 % interval is +-1.96 sqrt(statistical^2 + structural^2).
//! Measured coverage: docs/identify.md (tests/identify_coverage.rs). An
//! interval containing 0 is reported `not identifiable`. The conditioning
//! is that of the regressor matrix with unit-norm columns.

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
    /// sqrt(statistical^2 + structural^2): what the interval is made of.
    pub std_error: f64,
    /// Newey-West standard error of the main fit (the model taken as exact).
    #[serde(default)]
    pub statistical_std_error: f64,
    /// The model's structural error, from the refits of `sensitivity`.
    #[serde(default)]
    pub structural_std_error: f64,
    /// 95 % interval (normal, +-1.96 standard errors).
    pub ci95_low: f64,
    pub ci95_high: f64,
    /// False when the interval contains zero: the log does not determine
    /// the coefficient (not even its sign); printed `not identifiable`.
    #[serde(default = "yes")]
    pub identifiable: bool,
    /// "identified", or "not identifiable" (then the interval is only
    /// what it is: it does not determine the coefficient).
    #[serde(default)]
    pub status: String,
}

fn yes() -> bool {
    true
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
pub struct SensitivityFit {
    pub name: String,
    /// Variants of one group probe the same choice (see `identify`).
    pub group: usize,
    pub estimates: Vec<f64>,
    pub std_errors: Vec<f64>,
    /// Statistical standard error of the difference to the main fit.
    #[serde(default)]
    pub difference_std_errors: Vec<f64>,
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
    /// The pump limit of the experiment, rad/s, and where it came from
    /// (`eha identify --u-max` or the scenario beside the log; None: not
    /// known). `eha design` uses it unless given `--u-max`.
    #[serde(default)]
    pub pump_limit: Option<f64>,
    #[serde(default)]
    pub pump_limit_source: String,
    /// The refits of the structural term: each variant's estimates and
    /// statistical standard errors in `PARAMS` order (empty: not fitted).
    #[serde(default)]
    pub sensitivity: Vec<SensitivityFit>,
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

/// Velocity reversals between samples k and k + 1 (opposite non-zero
/// signs): (clean, crowded). A clean one has the same sign on the four
/// samples before and the four after, so the stencils of the reconstruction
/// around it (`regressors`) see this reversal only; a crowded one does not
/// (left out of the fit).
fn clean_reversals(v: &[f64]) -> (Vec<usize>, Vec<usize>) {
    let n = v.len();
    let (mut clean, mut crowded) = (Vec::new(), Vec::new());
    for k in 0..n.saturating_sub(1) {
        let (a, b) = (sgn(v[k]), sgn(v[k + 1]));
        if a == 0.0 || b == 0.0 || a == b {
            continue;
        }
        let ok = k >= 3
            && k + 4 < n
            && (k - 3..=k).all(|i| sgn(v[i]) == a)
            && (k + 1..=k + 4).all(|i| sgn(v[i]) == b);
        if ok {
            clean.push(k);
        } else {
            crowded.push(k);
        }
    }
    (clean, crowded)
}

/// Per sample, the regressors and the left side of the filtered equation
/// (module notes): phi = (-s L[v], -L[v], -s L[v|v|/2], -L[v|v|], -L[sgn v],
/// L[u], -s L[sgn v]), y = s^2 L[v].
struct Rows {
    phi: Vec<[f64; 7]>,
    y: Vec<f64>,
}

/// The velocity at a reversal is not smooth: the Coulomb force flips with
/// sgn v, so v' jumps by -c (s1 - s0) when the sign goes from s0 to s1
/// (c = a3f / M, the reversal term; SPEC 5.2). The cubic through four
/// samples rounds that kink off, and the error is filtered into every
/// velocity regressor: with c = 2.5 m/s^2 it left residuals of 4 % of the
/// reversal impulse at each fast reversal of the physical plant, enough to
/// move a13 by ten times its value and a2 by 3 % (noise-free logs; the
/// error grows as lambda^2, so the estimates drifted with --filter-hz).
///
/// So around each clean reversal at t_k + theta Ts the velocity is
/// reconstructed as v(t) = w(t) + K(t), K(t) = (J / 2) |t - t_k - theta Ts|
/// with the slope jump J = -c (s1 - s0): w = v - K is smooth (its cubic
/// through four samples is accurate) and K carries the kink exactly. theta
/// is where that reconstruction crosses zero (bisection: the cubic of w at
/// theta, a function of theta through K, is v_k at 0 and v_k+1 at 1). On
/// the three sample intervals whose stencils straddle the reversal the
/// filter input is integrated from this reconstruction (`Svf::input_on`),
/// for v and for v|v|/2 and v|v| computed from it (they are smooth on each
/// side of the reversal only), and the sign switches at theta. With c = 0
/// (the reduced model) the reconstruction is the plain cubic, and theta
/// the cubic's zero instead of the linear interpolation's.
fn regressors(svf: &Svf, v: &[f64], u: &[f64], clean: &[usize], c: f64) -> Rows {
    use std::collections::HashMap;
    let ts = svf.ts;
    let mut sv = HashMap::new();
    let mut cross = HashMap::new();
    for &k in clean {
        let d = sgn(v[k + 1]) - sgn(v[k]);
        let jump = -c * d;
        // K at sample i (index) for a kink at k + theta.
        let kink = |i: f64, theta: f64| 0.5 * jump * ts * (i - (k as f64 + theta)).abs();
        let w = |i: usize, theta: f64| v[i] - kink(i as f64, theta);
        let cubic_at = |j: usize, theta: f64| {
            super::svf::cubic_through(
                w(j - 1, theta),
                w(j, theta),
                w(j + 1, theta),
                w(j + 2, theta),
            )
        };
        let eval = |q: &[f64; 4], x: f64| q[0] + x * (q[1] + x * (q[2] + x * q[3]));
        let h = |theta: f64| eval(&cubic_at(k, theta), theta);
        let (mut lo, mut hi) = (0.0, 1.0);
        let (mut flo, _) = (h(lo), h(hi));
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            let fm = h(mid);
            if (fm < 0.0) == (flo < 0.0) {
                lo = mid;
                flo = fm;
            } else {
                hi = mid;
            }
        }
        let theta = 0.5 * (lo + hi);
        cross.insert(k, theta);
        for j in k - 1..=k + 1 {
            let q = cubic_at(j, theta);
            let rec = move |x: f64| eval(&q, x) + kink(j as f64 + x, theta);
            // The pieces on which the reconstruction is smooth.
            let pieces: &[(f64, f64)] = if j == k {
                &[(0.0, theta), (theta, 1.0)]
            } else {
                &[(0.0, 1.0)]
            };
            let mut gv = nalgebra::Vector3::zeros();
            for &(a, b) in pieces {
                gv += svf.input_on(rec, a, b);
            }
            sv.insert(j, gv);
        }
    }
    let abs_v: Vec<f64> = v.iter().map(|x| x * x.abs()).collect();
    let half_abs: Vec<f64> = abs_v.iter().map(|x| 0.5 * x).collect();
    let fv = svf.filter_with(v, Hold::Cubic, &sv);
    let fg = svf.filter(&half_abs, Hold::Cubic);
    let fh = svf.filter(&abs_v, Hold::Cubic);
    let fs = svf.filter_sign_with(v, &cross);
    let fu = svf.filter(u, Hold::Zero);
    let phi = (0..v.len())
        .map(|k| {
            [
                -fv[k][1], -fv[k][0], -fg[k][1], -fh[k][0], -fs[k][0], fu[k][0], -fs[k][1],
            ]
        })
        .collect();
    Rows {
        phi,
        y: fv.iter().map(|f| f[2]).collect(),
    }
}

/// The least-squares solution on the rows `idx` with unit-norm columns;
/// `fixed_c`: the reversal term held at that value (its column moved to
/// the left side).
struct Ls {
    theta: Vec<f64>,
    norms: Vec<f64>,
    /// The columns estimated (all, or all but the reversal term).
    free: Vec<usize>,
    /// (X^T X)^-1 of the scaled free columns.
    xtx_inv: DMatrix<f64>,
    condition: f64,
}

fn least_squares(
    rows: &Rows,
    idx: &[usize],
    max_condition: f64,
    fixed_c: Option<f64>,
) -> Result<Ls, FitError> {
    const P: usize = 7;
    let free: Vec<usize> = match fixed_c {
        Some(_) => (0..P - 1).collect(),
        None => (0..P).collect(),
    };
    let q = free.len();
    // Normal equations of the columns scaled to unit norm: their condition
    // number is the square of the regressor matrix's, at most 1e8 under
    // the default limit, so f64 loses at most 8 of its 16 digits (a fit
    // that passes the check has a condition number of 20 to 100).
    let mut g = [[0.0; P]; P];
    let mut r = [0.0; P];
    for &k in idx {
        let phi = &rows.phi[k];
        let yk = rows.y[k] - fixed_c.map_or(0.0, |c| c * phi[P - 1]);
        for (a, &ja) in free.iter().enumerate() {
            r[a] += phi[ja] * yk;
            for (b, &jb) in free.iter().enumerate().skip(a) {
                g[a][b] += phi[ja] * phi[jb];
            }
        }
    }
    let mut norms = vec![1.0; P];
    for (a, &j) in free.iter().enumerate() {
        norms[j] = g[a][a].sqrt();
        if !(norms[j] > 0.0) {
            return Err(FitError::Excitation(format!(
                "the regressor of {} is identically zero",
                PARAMS[j].0
            )));
        }
    }
    let gram = DMatrix::from_fn(q, q, |a, b| {
        let (a, b) = (a.min(b), a.max(b));
        g[a][b] / (norms[free[a]] * norms[free[b]])
    });
    let rhs = DVector::from_fn(q, |a, _| r[a] / norms[free[a]]);
    // Singular values of the scaled regressor matrix: the square roots of
    // the Gram matrix's eigenvalues.
    let eig = gram.clone().symmetric_eigen();
    let (imin, lmin) = eig.eigenvalues.argmin();
    let lmax = eig.eigenvalues.max();
    let condition = (lmax / lmin.max(0.0)).sqrt();
    if !(condition <= max_condition) {
        let dir = eig.eigenvectors.column(imin);
        let mut order: Vec<usize> = (0..q).collect();
        order.sort_by(|&i, &j| dir[j].abs().total_cmp(&dir[i].abs()));
        let weakest = order[..2]
            .iter()
            .map(|&c| PARAMS[free[c]].0)
            .collect::<Vec<_>>()
            .join(" against ");
        return Err(FitError::IllConditioned {
            condition,
            limit: max_condition,
            weakest,
        });
    }
    let chol = gram
        .cholesky()
        .ok_or_else(|| FitError::Excitation("singular regressor matrix".into()))?;
    let beta = chol.solve(&rhs);
    let xtx_inv = chol.inverse();
    let mut theta = vec![fixed_c.unwrap_or(0.0); P];
    for (c, &j) in free.iter().enumerate() {
        theta[j] = beta[c] / norms[j];
    }
    Ok(Ls {
        theta,
        norms,
        free,
        xtx_inv,
        condition,
    })
}

/// One equation-error fit among those the method leaves open: each is
/// consistent if the reduced model holds, so their spread measures how far
/// it does not (see `identify`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Variant {
    /// SVF cut-off as a multiple of `Options::filter_hz`.
    pub bandwidth: f64,
    /// Rows left out after each excluded run, as a multiple of the filter's
    /// settling time.
    pub settle: f64,
    /// Also leave out the rows within the settling time after each clean
    /// reversal, with the reversal term held at this value (those rows carry
    /// all of its information).
    pub without_reversals: Option<f64>,
    /// With `without_reversals`: the rows left out after each, lambda t.
    pub reversal_window: f64,
    /// Also leave out the rows where |v| is below this quantile of |v| over
    /// the log (0: none), with the settling time after each.
    pub slow_quantile: f64,
}

impl Variant {
    pub const MAIN: Variant = Variant {
        bandwidth: 1.0,
        settle: 1.0,
        without_reversals: None,
        reversal_window: 0.0,
        slow_quantile: 0.0,
    };
}

/// What every variant shares: the velocity and the noise levels.
struct Prepared {
    v: Vec<f64>,
    source: &'static str,
    pos_sigma: f64,
    vel_sigma: f64,
    band: f64,
    split: usize,
}

/// One variant's fit.
struct VariantFit {
    theta: Vec<f64>,
    /// Influence per sample (`influence`) and the Newey-West lag.
    psi: Vec<[f64; 7]>,
    lag: usize,
    rows: Rows,
    est: Vec<usize>,
    hold: Vec<usize>,
    excluded: Vec<bool>,
    condition: f64,
    reversals: usize,
}

fn prepare(log: &Log, opt: &Options) -> Result<Prepared, FitError> {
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
    Ok(Prepared {
        v,
        source,
        pos_sigma,
        vel_sigma,
        band: (3.0 * vel_sigma).max(1e-6),
        split: ((1.0 - opt.holdout) * n as f64) as usize,
    })
}

/// `c_start`: the reversal term the kink reconstruction starts from (0,
/// or the main fit's for a variant).
fn fit_variant(
    log: &Log,
    prep: &Prepared,
    opt: &Options,
    var: &Variant,
    c_start: f64,
) -> Result<VariantFit, FitError> {
    let n = log.len();
    let ts = log.ts;
    let v = &prep.v;
    let band = if var.slow_quantile > 0.0 {
        let mut a: Vec<f64> = v.iter().map(|x| x.abs()).collect();
        a.sort_by(f64::total_cmp);
        prep.band
            .max(a[((a.len() - 1) as f64 * var.slow_quantile) as usize])
    } else {
        prep.band
    };
    let split = prep.split;
    let hz = opt.filter_hz * var.bandwidth;
    if !(hz > 0.0 && hz < 0.25 / ts) {
        return Err(FitError::BadOption(format!(
            "filter cut-off {hz} Hz outside (0, {})",
            0.25 / ts
        )));
    }
    let svf = Svf::new(2.0 * std::f64::consts::PI * hz, ts);
    let settle = (svf.settle_samples() as f64 * var.settle).ceil() as usize;

    // Rows where the equation does not hold: the actuator stuck or dwelling
    // (with Coulomb friction the physical EHA sticks at most reversals
    // until the pressure overcomes a3f, SPEC 2.3; there v = 0 and the
    // reduced equation's b u is not balanced). Evidence: over 3 samples
    // the position moves less than 4 noise bounds (sqrt(3) sigma each),
    // or |v| is within 3 noise sigma at a sample. Such runs and the
    // filter's settling time after each are left out.
    // A single sample in the band is enough: there the sign of v (the
    // regressors of a13 and the reversal term) is the noise's, and sticks
    // of a few milliseconds, too short for the position test, break the
    // force balance as much as long ones. Requiring 5 samples in a row (the
    // first rule) left them in: on the physical plant with stiction a3 came
    // out 1.3 % and a11 1.0 % off (16 seeds, z about 2.4), against 0.1 %
    // with the single-sample rule.
    let still = (4.0 * 3f64.sqrt() * prep.pos_sigma).max(1e-9);
    let mut flag = vec![false; n];
    for k in 0..n.saturating_sub(2) {
        let w = &log.z_pos[k..k + 3];
        let ptp =
            w.iter().fold(f64::MIN, |m, x| m.max(*x)) - w.iter().fold(f64::MAX, |m, x| m.min(*x));
        if ptp <= still {
            flag[k..k + 3].fill(true);
        }
    }
    for (f, x) in flag.iter_mut().zip(v) {
        if x.abs() <= band {
            *f = true;
        }
    }
    // Reversals through the band are flagged above; the others are the
    // clean ones the kink reconstruction handles (`regressors`), or, with
    // another reversal too close, flagged here.
    let (clean, crowded) = clean_reversals(v);
    for k in crowded {
        flag[k] = true;
        flag[k + 1] = true;
    }
    let clean: Vec<usize> = clean
        .into_iter()
        .filter(|&k| !flag[k] && !flag[k + 1])
        .collect();
    let mut excluded = vec![false; n];
    if var.reversal_window > 0.0 {
        let r = (var.reversal_window / svf.lambda / ts).ceil() as usize;
        for &k in &clean {
            excluded[k - 1..(k + 1 + r).min(n)].fill(true);
        }
    }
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

    let est: Vec<usize> = (0..split).filter(|&k| !excluded[k]).collect();
    let hold: Vec<usize> = (split..n).filter(|&k| !excluded[k]).collect();
    let variant = *var != Variant::MAIN;
    if est.len() < 200 || (hold.len() < 100 && !variant) {
        return Err(FitError::Excitation(format!(
            "only {} estimation and {} held-out rows remain after leaving out the filter start and {} rows where the actuator dwells or sticks at |v| <= {band:.2e} m/s: the actuator must keep moving",
            est.len(),
            hold.len(),
            excluded.iter().filter(|e| **e).count()
        )));
    }
    let rev = reversals(&v[..split], prep.band);
    if rev < opt.min_reversals {
        return Err(FitError::Excitation(format!(
            "{rev} velocity reversals in the estimation part (rows 2..{}, column '{}'); the friction terms a11, a12, a13 and the reversal term need at least {}",
            split + 1,
            if log.z_vel.is_some() { "z_vel" } else { "z_pos" },
            opt.min_reversals
        )));
    }

    // The reversal kinks need c, the fit gives it: start from c = 0 (the
    // reduced model's), refit with the kinks of the latest c until it
    // settles (two or three passes: the kinks move the regressors of a few
    // rows near each reversal only). Without the reversal rows c is held.
    let (rows, ls) = match var.without_reversals {
        Some(c) => {
            let rows = regressors(&svf, v, &log.u, &clean, c);
            let ls = least_squares(&rows, &est, opt.max_condition, Some(c))?;
            (rows, ls)
        }
        None => {
            let mut c_kink = c_start;
            let mut rows = regressors(&svf, v, &log.u, &clean, c_kink);
            let mut ls = least_squares(&rows, &est, opt.max_condition, None)?;
            for _ in 0..4 {
                let c = ls.theta[6];
                if !c.is_finite() || (c - c_kink).abs() <= 1e-4 * c.abs().max(1e-3) {
                    break;
                }
                c_kink = c;
                rows = regressors(&svf, v, &log.u, &clean, c_kink);
                ls = least_squares(&rows, &est, opt.max_condition, None)?;
            }
            (rows, ls)
        }
    };
    let psi = influence(&rows, &est, &ls);
    Ok(VariantFit {
        theta: ls.theta,
        psi,
        lag: settle,
        rows,
        est,
        hold,
        excluded,
        condition: ls.condition,
        reversals: rev,
    })
}

/// The fit's influence per sample: theta - theta_ls is, to first order,
/// the sum over the estimation rows of psi_k = (X^T X)^-1 x_k e_k (in
/// theta's units; zero on the rows not used). The covariance of a fit, and
/// that of the difference of two fits on the same log, are the Newey-West
/// covariances of these sums (`newey_west`).
fn influence(rows: &Rows, idx: &[usize], ls: &Ls) -> Vec<[f64; 7]> {
    const P: usize = 7;
    let free = &ls.free;
    let mut psi = vec![[0.0; P]; rows.y.len()];
    for &k in idx {
        let phi = &rows.phi[k];
        let e = rows.y[k] - (0..P).map(|j| phi[j] * ls.theta[j]).sum::<f64>();
        let g: Vec<f64> = free.iter().map(|&j| phi[j] / ls.norms[j] * e).collect();
        for (a, &ja) in free.iter().enumerate() {
            let d: f64 = (0..free.len()).map(|b| ls.xtx_inv[(a, b)] * g[b]).sum();
            psi[k][ja] = d / ls.norms[ja];
        }
    }
    psi
}

/// Newey-West (Bartlett kernel, lag L samples) covariance of sum_k psi_k:
/// the filtered residuals are coloured (the filter has memory), so the
/// ordinary (X^T X)^-1 s^2 would be too narrow. The lag is in time (the
/// rows used are not contiguous: psi is zero on the others). The Bartlett
/// weights 1 - |i - j| / (L + 1) are those of the sums over sliding windows
/// of L + 1 samples, sum_w S_w S_w^T / (L + 1), which costs O(n).
fn newey_west(psi: &[[f64; 7]], lag: usize) -> [[f64; 7]; 7] {
    const P: usize = 7;
    let n = psi.len() as isize;
    let l = lag as isize;
    let mut sum = [0.0; P];
    let mut v = [[0.0; P]; P];
    // Window [t, t + L] for t = -L .. n - 1.
    for t in -l..n {
        let add = t + l;
        if add < n {
            for j in 0..P {
                sum[j] += psi[add as usize][j];
            }
        }
        if t > 0 {
            for j in 0..P {
                sum[j] -= psi[(t - 1) as usize][j];
            }
        }
        for a in 0..P {
            for b in a..P {
                v[a][b] += sum[a] * sum[b];
            }
        }
    }
    // Only the upper triangle was summed.
    let w = (lag + 1) as f64;
    std::array::from_fn(|a| std::array::from_fn(|b| v[a.min(b)][a.max(b)] / w))
}

pub fn identify(log: &Log, opt: &Options) -> Result<Identification, FitError> {
    let prep = prepare(log, opt)?;
    let main = fit_variant(log, &prep, opt, &Variant::MAIN, 0.0)?;
    let main_cov = newey_west(&main.psi, main.lag);
    let n = log.len();
    let ts = log.ts;
    let v = &prep.v;
    let split = prep.split;
    let (source, pos_sigma, vel_sigma) = (prep.source, prep.pos_sigma, prep.vel_sigma);
    let p = PARAMS.len();
    let theta = main.theta.clone();
    let (est, hold, excluded) = (&main.est, &main.hold, &main.excluded);
    let condition = main.condition;
    let rev = main.reversals;
    let rows = &main.rows;
    let row = |k: usize| -> ([f64; 7], f64) { (rows.phi[k], rows.y[k]) };
    let mut sensitivity = Vec::new();
    for (name, group, var) in sensitivity_variants(theta[6]) {
        match fit_variant(log, &prep, opt, &var, theta[6]) {
            Ok(f) => {
                // The difference to the main fit and its statistical
                // covariance (the influences on the same samples).
                let d: Vec<[f64; 7]> = f
                    .psi
                    .iter()
                    .zip(&main.psi)
                    .map(|(a, b)| std::array::from_fn(|j| a[j] - b[j]))
                    .collect();
                let vd = newey_west(&d, f.lag.max(main.lag));
                let vm = newey_west(&f.psi, f.lag);
                sensitivity.push(SensitivityFit {
                    name: name.into(),
                    group,
                    estimates: f.theta,
                    std_errors: (0..p).map(|j| vm[j][j].max(0.0).sqrt()).collect(),
                    difference_std_errors: (0..p).map(|j| vd[j][j].max(0.0).sqrt()).collect(),
                })
            }
            Err(e) => sensitivity.push(SensitivityFit {
                name: format!("{name} (not fitted: {e})"),
                group,
                estimates: Vec::new(),
                std_errors: Vec::new(),
                difference_std_errors: Vec::new(),
            }),
        }
    }
    let coefficients = (0..p)
        .map(|j| {
            let statistical = main_cov[j][j].max(0.0).sqrt();
            let structural = structural_error(&sensitivity, j, theta[j]);
            let se = libm::hypot(statistical, structural);
            let half = 1.96 * se;
            Coefficient {
                name: PARAMS[j].0.into(),
                unit: PARAMS[j].1.into(),
                estimate: theta[j],
                std_error: se,
                statistical_std_error: statistical,
                structural_std_error: structural,
                ci95_low: theta[j] - half,
                ci95_high: theta[j] + half,
                identifiable: half < theta[j].abs(),
                status: if half < theta[j].abs() {
                    "identified"
                } else {
                    "not identifiable"
                }
                .into(),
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
        let (v0, a0) = local_cubic(v, k0, 6, ts);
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
        one_step_nrmse_estimation: nrmse(est),
        one_step_nrmse_holdout: nrmse(hold),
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
        pump_limit: opt.u_max,
        pump_limit_source: if opt.u_max.is_some() {
            "--u-max".into()
        } else {
            String::new()
        },
        sensitivity,
        free_run_trace: trace,
    })
}

/// The structural standard error of coefficient j. Each variant is
/// consistent if the reduced model holds, so its difference d to the main
/// fit then has mean zero and the statistical variance s_d^2 of the
/// influences on the same samples (`difference_std_errors`); what d^2
/// exceeds s_d^2 by estimates the squared bias the choice it probes
/// causes (a Hausman-type comparison). Per group the largest excess,
/// summed over the groups (variants that could not be fitted left out).
fn structural_error(sensitivity: &[SensitivityFit], j: usize, main: f64) -> f64 {
    let mut groups: Vec<(usize, f64)> = Vec::new();
    for f in sensitivity.iter().filter(|f| f.estimates.len() > j) {
        let d2 = (f.estimates[j] - main).powi(2);
        let excess = (d2 - f.difference_std_errors[j].powi(2)).max(0.0);
        match groups.iter_mut().find(|(g, _)| *g == f.group) {
            Some((_, m)) => *m = m.max(excess),
            None => groups.push((f.group, excess)),
        }
    }
    groups.iter().map(|(_, m)| m).sum::<f64>().sqrt()
}

/// The variants refitted for the structural term (see `identify`), in
/// groups: the structural variance is the largest squared difference
/// within a group, summed over the groups.
fn sensitivity_variants(c: f64) -> Vec<(&'static str, usize, Variant)> {
    let m = Variant::MAIN;
    let bw = |b: f64| Variant { bandwidth: b, ..m };
    vec![
        (
            "filter cut-off / sqrt 2",
            0,
            bw(std::f64::consts::FRAC_1_SQRT_2),
        ),
        ("filter cut-off x sqrt 2", 0, bw(std::f64::consts::SQRT_2)),
        ("settling time x 1.6", 1, Variant { settle: 1.6, ..m }),
        (
            "without the rows after clean reversals (lambda t < 5), reversal term held",
            2,
            Variant {
                without_reversals: Some(c),
                reversal_window: 5.0,
                ..m
            },
        ),
        (
            "without the slowest quarter of the samples",
            4,
            Variant {
                slow_quantile: 0.25,
                ..m
            },
        ),
        (
            "without the first rows after clean reversals (lambda t < 1)",
            3,
            Variant {
                reversal_window: 1.0,
                ..m
            },
        ),
    ]
}
