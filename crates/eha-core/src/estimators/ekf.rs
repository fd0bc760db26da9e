//! Extended Kalman filter, D(21)-(25), on any `DiscreteModel` (the
//! tanh-smoothed nonlinear model with its analytic Jacobian, or the linear
//! Euler model, where it is the ordinary Kalman filter). M measured outputs:
//! position (M = 1) or position and velocity (M = 2).
//!
//! D(24) prints [I - K H^T] P: a typo for [I - K H] P. The covariance update
//! uses the Joseph form (I - K H) P (I - K H)^T + K R K^T, which is the same
//! in exact arithmetic and stays symmetric positive definite in floating point.

use crate::prelude::*;

use super::{finite, Correction, Estimator};
use crate::models::{DiscreteModel, State};
use nalgebra::{Matrix3, SMatrix, SVector, Vector2};
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Ekf<Mo, const M: usize> {
    model: Mo,
    q: Matrix3<f64>,
    r: SMatrix<f64, M, M>,
    p0: Matrix3<f64>,
    p: Matrix3<f64>,
    x_prior: State,
    x_post: State,
    k: State,
}

/// (P + P^T) / 2: exactly symmetric (IEEE addition commutes). A P A^T + Q
/// and the Joseph form D(24) are symmetric in exact arithmetic only: their
/// floating-point triangles drift apart by ulps over a run, and a state
/// saved then (an FMU state, the C library's) was refused by restore.
fn symmetric(p: Matrix3<f64>) -> Matrix3<f64> {
    (p + p.transpose()) * 0.5
}

impl<Mo: DiscreteModel + Clone, const M: usize> Ekf<Mo, M> {
    /// Q = diag(q), R = diag(r), P0 = p0 I (D section 4: P0 = I,
    /// Q = diag(1e-4, 1e-7, 1e-11), R = 1e-9 I).
    pub fn new(model: Mo, p0: f64, q: [f64; 3], r: [f64; M], x0: State) -> Self {
        let p0 = Matrix3::identity() * p0;
        Ekf {
            model,
            q: Matrix3::from_diagonal(&q.into()),
            r: SMatrix::from_diagonal(&SVector::from(r)),
            p0,
            p: p0,
            x_prior: x0,
            x_post: x0,
            k: State::zeros(),
        }
    }

    fn h() -> SMatrix<f64, M, 3> {
        SMatrix::from_fn(|r, c| if r == c { 1.0 } else { 0.0 })
    }

    pub fn covariance(&self) -> Matrix3<f64> {
        self.p
    }

    /// D(23)-(25), Joseph form; `correct` checks the covariance after it.
    fn update(&mut self, z: &Vector2<f64>) -> Correction {
        if M == 2 && z[0].is_finite() != z[1].is_finite() {
            // One of two channels measured: the scalar update on it alone.
            return self.correct_one(z, if z[0].is_finite() { 0 } else { 1 });
        }
        if !finite(z, M) {
            self.k = State::zeros();
            self.x_post = self.x_prior;
            return Correction::MissingMeasurement;
        }
        let h = Self::h();
        let zm: SVector<f64, M> = SVector::from_fn(|i, _| z[i]);
        let innovation = zm - h * self.x_prior;
        let s = h * self.p * h.transpose() + self.r;
        let Some(s_inv) = s.try_inverse() else {
            self.k = State::zeros();
            self.x_post = self.x_prior;
            return Correction::MissingMeasurement;
        };
        let gain = self.p * h.transpose() * s_inv; // D(23)
        let i_kh = Matrix3::identity() - gain * h;
        self.p = symmetric(i_kh * self.p * i_kh.transpose() + gain * self.r * gain.transpose()); // D(24), Joseph form
        self.k = gain * innovation;
        self.x_post = self.x_prior + self.k; // D(25)
        Correction::Applied
    }

    /// D(23)-(25) with the one measured row c of H (the other channel is
    /// missing at this sample), Joseph form as in `correct`.
    fn correct_one(&mut self, z: &Vector2<f64>, c: usize) -> Correction {
        let mut h = nalgebra::RowVector3::zeros();
        h[c] = 1.0;
        let s = (h * self.p * h.transpose())[0] + self.r[(c, c)];
        if !(s > 0.0) {
            self.k = State::zeros();
            self.x_post = self.x_prior;
            return Correction::MissingMeasurement;
        }
        let gain = self.p * h.transpose() / s;
        let i_kh = Matrix3::identity() - gain * h;
        self.p =
            symmetric(i_kh * self.p * i_kh.transpose() + gain * self.r[(c, c)] * gain.transpose());
        self.k = gain * (z[c] - self.x_prior[c]);
        self.x_post = self.x_prior + self.k;
        Correction::Applied
    }
}

impl<Mo: DiscreteModel + Clone, const M: usize> Estimator for Ekf<Mo, M> {
    fn predict(&mut self, u_prev: f64) {
        let prior = self.model.step(&self.x_post, u_prev);
        self.predict_given(u_prev, &prior);
    }

    fn predict_given(&mut self, u_prev: f64, prior: &State) {
        // D(21): Jacobian at the previous posterior; D(22), the prior
        // F(x_post, u_prev) computed by `predict` or by the caller.
        let phi = self.model.jacobian(&self.x_post, u_prev);
        self.x_prior = *prior;
        self.p = symmetric(phi * self.p * phi.transpose() + self.q);
    }

    fn correct(&mut self, z: &Vector2<f64>) -> Correction {
        let c = self.update(z);
        // D(22)-(24) keep P a covariance; one that is no longer one (a
        // negative variance or an entry that is not finite: a diverged
        // filter, e.g. stepped on from a restored state far from any run)
        // leaves no estimate. NaN: the pipeline reports the divergence
        // (StepFault::Diverged, the FMU's fmi2Discard), and a state saved
        // after a step that did not diverge is one `adopt` accepts.
        let p = &self.p;
        if !(p.iter().all(|v| v.is_finite()) && p.diagonal().iter().all(|&v| v >= 0.0)) {
            self.x_post = State::from_element(f64::NAN);
        }
        c
    }

    fn prior(&self) -> State {
        self.x_prior
    }
    fn posterior(&self) -> State {
        self.x_post
    }
    fn gain(&self) -> State {
        self.k
    }
    fn restart(&mut self, x0: State) {
        self.p = self.p0;
        self.x_prior = x0;
        self.x_post = x0;
        self.k = State::zeros();
    }

    /// The covariance must also be one the updates keep: finite, exactly
    /// symmetric (every update ends in `symmetric`), with a non-negative
    /// diagonal (a step that breaks it diverges: `correct`).
    fn adopt(&mut self, from: &Self) -> Result<(), String> {
        use crate::restore::finite;
        finite("EKF covariance", from.p.as_slice())?;
        let p = &from.p;
        for i in 0..3 {
            if p[(i, i)] < 0.0 {
                return Err(format!(
                    "the EKF covariance's diagonal P[{i}][{i}] = {:e} is negative",
                    p[(i, i)]
                ));
            }
            for j in 0..i {
                if p[(i, j)] != p[(j, i)] {
                    return Err(format!(
                        "the EKF covariance is not symmetric: P[{i}][{j}] = {:e}, P[{j}][{i}] = {:e}",
                        p[(i, j)],
                        p[(j, i)]
                    ));
                }
            }
        }
        finite("EKF a priori estimate", from.x_prior.as_slice())?;
        finite("EKF estimate", from.x_post.as_slice())?;
        finite("EKF correction", from.k.as_slice())?;
        self.p = from.p;
        self.x_prior = from.x_prior;
        self.x_post = from.x_post;
        self.k = from.k;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::models::linear::{LinearEha, LinearEuler};
    use nalgebra::Vector3;

    #[test]
    fn the_covariance_stays_exactly_symmetric_and_restores() {
        // Over a long run, with both channels and with one missing, every
        // update leaves P exactly symmetric, so a state saved at any sample
        // restores; a covariance that is not symmetric, or has a negative
        // variance, does not.
        let m = LinearEuler::new(LinearEha::SEED, 1e-3);
        let mut f: Ekf<_, 2> = Ekf::new(m, 1.0, [1e-4, 1e-7, 1e-11], [1e-9, 1e-6], State::zeros());
        for k in 0..5000 {
            f.predict(libm::sin(k as f64 * 1e-2));
            let v = if k % 7 == 0 { f64::NAN } else { 0.0 };
            f.correct(&Vector2::new(1e-3 * libm::sin(k as f64 * 1e-2), v));
            assert_eq!(f.covariance(), f.covariance().transpose(), "sample {k}");
        }
        let mut g = f.clone();
        g.restart(State::zeros());
        g.adopt(&f).unwrap();
        assert_eq!(g.covariance(), f.covariance());
        let mut bad = f.clone();
        bad.p[(0, 1)] = bad.p[(1, 0)] * (1.0 + 1e-15) + 1e-300;
        assert!(g.adopt(&bad).unwrap_err().contains("not symmetric"));
        let mut bad = f.clone();
        bad.p[(1, 1)] = -1e-9;
        assert!(g.adopt(&bad).unwrap_err().contains("negative"));
    }

    #[test]
    fn scalar_update_by_hand() {
        // One KF step from P0 = I on the linear model, position measured.
        let m = LinearEuler::new(LinearEha::SEED, 1e-3);
        let mut f: Ekf<_, 1> = Ekf::new(m, 1.0, [1e-4, 1e-7, 1e-11], [1e-9], State::zeros());
        f.predict(0.0);
        let p_prior =
            m.phi * m.phi.transpose() + Matrix3::from_diagonal(&Vector3::new(1e-4, 1e-7, 1e-11));
        f.correct(&Vector2::new(2e-3, 0.0));
        let gain = p_prior.column(0) / (p_prior[(0, 0)] + 1e-9);
        for i in 0..3 {
            assert!((f.gain()[i] - gain[i] * 2e-3).abs() < 1e-15);
        }
        // Joseph form equals the textbook (I - K H) P for the optimal gain.
        let mut kh = Matrix3::zeros();
        kh.set_column(0, &gain);
        let textbook = (Matrix3::identity() - kh) * p_prior;
        assert!((f.covariance() - textbook).norm() < 1e-9 * textbook.norm());
    }

    #[test]
    fn kf_converges_on_the_noiseless_linear_model() {
        let m = LinearEuler::new(LinearEha::SEED, 1e-3);
        let mut f: Ekf<_, 1> = Ekf::new(
            m,
            1.0,
            [1e-10, 1e-8, 1e-4],
            [1e-12],
            Vector3::new(0.0, 0.01, 0.0),
        );
        let mut x = State::zeros();
        let mut u_prev = 0.0;
        let mut err = Vector3::zeros();
        for k in 0..3000 {
            f.predict(u_prev);
            f.correct(&Vector2::new(x[0], 0.0));
            err = f.posterior() - x;
            let u = 10.0 * libm::sin(k as f64 * 0.01);
            x = m.step(&x, u);
            u_prev = u;
        }
        // Started 0.01 m/s off; three seconds later the error is gone.
        assert!(
            err[0].abs() < 1e-9 && err[1].abs() < 1e-6 && err[2].abs() < 1e-3,
            "{err:?}"
        );
    }
}
