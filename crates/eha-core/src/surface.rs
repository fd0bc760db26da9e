//! LQ sliding-surface design, B(20)-(35), E appendix C.
//!
//! Regular form with T = I: z1 = (x1, x2), z2 = x3,
//!   z1_{k+1} = Phi11 z1 + Phi12 z2,  Phi11 = [[1, Ts], [0, 1]], Phi12 = [0, Ts]^T   B(20)
//! and the cost J = sum e^T Q e (B(27)). With Gamma = Q11 - Q12 Q22^-1 Q21,
//! Phi^ = Phi11 - Phi12 Q22^-1 Q21 and v = z2 + Q22^-1 Q21 z1 (B(29)-(32)) this
//! is a standard discrete LQ problem. B(33) prints the continuous-time
//! Riccati form while calling it discrete; the discrete algebraic Riccati
//! equation is solved here:
//!   P = Phi^T P Phi - Phi^T P Phi12 (Q22 + Phi12^T P Phi12)^-1 Phi12^T P Phi + Gamma,
//! v = -L z1 with L = (Q22 + Phi12^T P Phi12)^-1 Phi12^T P Phi, so z2 = -F z1 with
//! F = L + Q22^-1 Q21 (B(35)), and the surface C = [F, 1] (C2 normalised to 1).
//! The surface depends only on Ts and Q, not on the plant entries.

use nalgebra::{Matrix2, Matrix3, RowVector2, Vector2};

#[derive(Clone, Debug, PartialEq)]
pub struct SurfaceDesign {
    /// Switching-function coefficients C = [F, 1].
    pub c: [f64; 3],
    /// DARE solution.
    pub p: Matrix2<f64>,
    /// Eigenvalues (complex: re, im) of the sliding dynamics Phi11 - Phi12 F.
    pub sliding_eigenvalues: [(f64, f64); 2],
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub enum SurfaceError {
    NotPositiveDefinite,
    NoConvergence,
}

/// Solve P = A^T P A - A^T P B (r + B^T P B)^-1 B^T P A + Q (n = 2, one input)
/// by the structured doubling algorithm (quadratic convergence).
pub fn solve_dare(
    a: &Matrix2<f64>,
    b: &Vector2<f64>,
    q: &Matrix2<f64>,
    r: f64,
) -> Option<Matrix2<f64>> {
    let mut ak = *a;
    let mut gk = b * b.transpose() / r;
    let mut hk = *q;
    for _ in 0..100 {
        let w = (Matrix2::identity() + gk * hk).try_inverse()?;
        let a_next = ak * w * ak;
        let g_next = gk + ak * w * gk * ak.transpose();
        let h_next = hk + ak.transpose() * hk * w * ak;
        let done = (h_next - hk).norm() <= 1e-15 * h_next.norm();
        (ak, gk, hk) = (a_next, g_next, h_next);
        if done {
            return Some((hk + hk.transpose()) * 0.5);
        }
    }
    None
}

/// DARE residual relative to |P|, for tests and reports.
pub fn dare_residual(
    a: &Matrix2<f64>,
    b: &Vector2<f64>,
    q: &Matrix2<f64>,
    r: f64,
    p: &Matrix2<f64>,
) -> f64 {
    let btpb = r + (b.transpose() * p * b)[0];
    let rhs = a.transpose() * p * a - a.transpose() * p * b * (b.transpose() * p * a) / btpb + q;
    (rhs - p).norm() / p.norm()
}

pub fn design(ts: f64, q: &Matrix3<f64>) -> Result<SurfaceDesign, SurfaceError> {
    let q11 = q.fixed_view::<2, 2>(0, 0).into_owned();
    let q12 = q.fixed_view::<2, 1>(0, 2).into_owned();
    let q21 = q.fixed_view::<1, 2>(2, 0).into_owned();
    let q22 = q[(2, 2)];
    if q.cholesky().is_none() || q22 <= 0.0 {
        return Err(SurfaceError::NotPositiveDefinite);
    }
    let phi11 = Matrix2::new(1.0, ts, 0.0, 1.0);
    let phi12 = Vector2::new(0.0, ts);
    let gamma = q11 - q12 * q21 / q22; // B(29)
    let phi_hat = phi11 - phi12 * q21 / q22; // B(32)
    let p = solve_dare(&phi_hat, &phi12, &gamma, q22).ok_or(SurfaceError::NoConvergence)?;
    let l: RowVector2<f64> =
        (phi12.transpose() * p * phi_hat) / (q22 + (phi12.transpose() * p * phi12)[0]);
    let f = l + q21 / q22; // B(35)
    let closed = phi11 - phi12 * f;
    let ev = closed.complex_eigenvalues();
    Ok(SurfaceDesign {
        c: [f[0], f[1], 1.0],
        p,
        sliding_eigenvalues: [(ev[0].re, ev[0].im), (ev[1].re, ev[1].im)],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identity_weight_gives_the_checked_surface() {
        // SPEC 4 checked fact: Q = I gives C about [0.999, 1.732, 1].
        let d = design(1e-3, &Matrix3::identity()).unwrap();
        assert!((d.c[0] - 0.999).abs() < 2e-3, "{:?}", d.c);
        assert!((d.c[1] - 1.732).abs() < 2e-3, "{:?}", d.c);
        assert_eq!(d.c[2], 1.0);
    }

    #[test]
    fn riccati_residual_and_stable_sliding_dynamics() {
        for q in [
            Matrix3::identity(),
            Matrix3::from_diagonal(&[100.0, 10.0, 1.0].into()),
            Matrix3::from_diagonal(&[1e4, 1.0, 0.01].into()),
        ] {
            let ts = 1e-3;
            let d = design(ts, &q).unwrap();
            let q22 = q[(2, 2)];
            let gamma = q.fixed_view::<2, 2>(0, 0).into_owned();
            let a = Matrix2::new(1.0, ts, 0.0, 1.0);
            let res = dare_residual(&a, &Vector2::new(0.0, ts), &gamma, q22, &d.p);
            assert!(res < 1e-9, "residual {res}");
            for (re, im) in d.sliding_eigenvalues {
                assert!((re * re + im * im).sqrt() < 1.0);
            }
        }
    }

    #[test]
    fn refuses_indefinite_weights() {
        let q = Matrix3::from_diagonal(&[1.0, -1.0, 1.0].into());
        assert_eq!(design(1e-3, &q), Err(SurfaceError::NotPositiveDefinite));
    }
}
