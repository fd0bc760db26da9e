"""Independent implementations: our EKF (D(21)-(25)) and linear KF against
filterpy's ExtendedKalmanFilter / KalmanFilter on identical data.

The data are a simulated noisy EHA trajectory under a random input (numpy,
seeded). `eha ekf-check` / `eha kf-check` run eha_fmu::estimators::ekf::Ekf
with D's tuning (P0 = I, Q = diag(1e-4, 1e-7, 1e-11), R = 1e-9 I, Ts = 1e-3,
x0 = 0) and write the prior, the posterior and both covariances per row.

filterpy's EKF predicts linearly (x = F x + B u) by default: here predict_x is
the tanh-smoothed Euler map and F is set before each predict to the Jacobian
at the previous posterior, which is what D(21) and our EKF use (with
u_{k-1}). Both updates use the Joseph form.
"""
import subprocess

import numpy as np
import pytest
from filterpy.kalman import ExtendedKalmanFilter, KalmanFilter

from conftest import EHA

TS = 1e-3
N = 4000
P0 = 1.0
Q = np.diag([1e-4, 1e-7, 1e-11])
R = 1e-9
# thesis set (2.3): a3, a2, a11, a12, a13, b; tanh(lambda x2), C(35)
A3, A2, A11, A12, A13, B = -71.0, 39000.0, 2100.0, 1610.0, 3.5, 13.1
LAMBDA = 100.0
# linear model A(47), forward Euler A(48)
W2, TZW, GAIN = 39165.0, 39.53, 13.1
TOL = 1e-9


def euler(x, u, friction):
    x1, x2, x3 = x
    s = np.tanh(LAMBDA * x2) if friction == "tanh" else np.sign(x2)
    acc = -A3 * x3 - A2 * x2 - (A11 * x2 * x3 + A12 * x2 * x2 + A13) * s + B * u
    return np.array([x1 + TS * x2, x2 + TS * x3, x3 + TS * acc])


def jacobian(x):
    """d(x + Ts f(x) + Ts b u)/dx of the tanh-smoothed model, D(21)."""
    x2, x3 = x[1], x[2]
    s = np.tanh(LAMBDA * x2)
    p = A11 * x2 * x3 + A12 * x2 * x2 + A13
    d32 = -A2 - (A11 * x3 + 2.0 * A12 * x2) * s - p * LAMBDA * (1.0 - s * s)
    d33 = -A3 - A11 * x2 * s
    return np.array([[1.0, TS, 0.0], [0.0, 1.0, TS], [0.0, TS * d32, 1.0 + TS * d33]])


PHI_LIN = np.eye(3) + TS * np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.0, -W2, -TZW]])
G_LIN = TS * np.array([0.0, 0.0, GAIN])


def trajectory(model, seed=7):
    """Rows (u_{k-1}, z_pos_k, z_vel_k): a noisy plant (sign friction for
    the nonlinear truth, so the filter's tanh model is not the plant) driven
    by a uniform random input held for 20 samples."""
    rng = np.random.default_rng(seed)
    hold = 20
    u = np.repeat(rng.uniform(-60.0, 60.0, N // hold + 1), hold)[:N]
    w = np.array([1e-8, 1e-6, 1e-3])
    x = np.zeros(3)
    rows = np.empty((N, 3))
    u_prev = 0.0
    for k in range(N):
        z = x[:2] + rng.uniform(-1.0, 1.0, 2) * np.array([1e-7, 1e-4])
        rows[k] = [u_prev, z[0], z[1]]
        if model == "nonlinear":
            x = euler(x, u[k], "sign")
        else:
            x = PHI_LIN @ x + G_LIN * u[k]
        x = x + rng.uniform(-1.0, 1.0, 3) * w
        u_prev = u[k]
    assert np.all(np.isfinite(rows))
    return rows


def ours(cmd, rows, tmp_path):
    inp, out = tmp_path / "in.csv", tmp_path / "out.csv"
    np.savetxt(inp, rows, delimiter=",", fmt="%.17g", header="u_prev,z_pos,z_vel", comments="")
    subprocess.run([EHA, cmd, str(inp), str(out)], check=True, capture_output=True)
    with open(out) as f:
        header = f.readline().strip().split(",")
    data = np.loadtxt(out, delimiter=",", skiprows=1, ndmin=2)
    assert data.shape == (len(rows), 24)
    assert header[:3] == ["x_prior_pos", "x_prior_vel", "x_prior_acc"] and header[12] == "x_post_pos"
    return data[:, 0:3], data[:, 3:12].reshape(-1, 3, 3), data[:, 12:15], data[:, 15:24].reshape(-1, 3, 3)


class EulerEKF(ExtendedKalmanFilter):
    """filterpy's EKF with the nonlinear predict of D(21)-(22)."""

    def predict_x(self, u=0):
        self.x = euler(self.x.ravel(), u, "tanh").reshape(3, 1)


def reference_ekf(rows):
    f = EulerEKF(dim_x=3, dim_z=2)
    f.x = np.zeros((3, 1))
    f.P = np.eye(3) * P0
    f.Q = Q.copy()
    f.R = np.eye(2) * R
    h = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    out = [np.empty((N, 3)), np.empty((N, 3, 3)), np.empty((N, 3)), np.empty((N, 3, 3))]
    for k, (u_prev, zp, zv) in enumerate(rows):
        f.F = jacobian(f.x.ravel())  # at the previous posterior
        f.predict(u=u_prev)
        out[0][k], out[1][k] = f.x.ravel(), f.P
        f.update(np.array([[zp], [zv]]), HJacobian=lambda x: h, Hx=lambda x: h @ x)
        out[2][k], out[3][k] = f.x.ravel(), f.P
    return out


def reference_kf(rows):
    f = KalmanFilter(dim_x=3, dim_z=1, dim_u=1)
    f.x = np.zeros((3, 1))
    f.P = np.eye(3) * P0
    f.F = PHI_LIN.copy()
    f.B = G_LIN.reshape(3, 1)
    f.H = np.array([[1.0, 0.0, 0.0]])
    f.Q = Q.copy()
    f.R = np.array([[R]])
    out = [np.empty((N, 3)), np.empty((N, 3, 3)), np.empty((N, 3)), np.empty((N, 3, 3))]
    for k, (u_prev, zp, _) in enumerate(rows):
        f.predict(u=np.array([[u_prev]]))
        out[0][k], out[1][k] = f.x.ravel(), f.P
        f.update(np.array([[zp]]))  # KalmanFilter.update: Joseph form too
        out[2][k], out[3][k] = f.x.ravel(), f.P
    return out


def assert_states_close(mine, ref, what):
    # Relative to each component's scale over the trajectory (an estimate
    # that crosses zero has no meaningful pointwise relative error).
    scale = np.max(np.abs(ref), axis=0)
    err = np.abs(mine - ref) / scale
    k, i = np.unravel_index(np.argmax(err), err.shape)
    assert err[k, i] <= TOL, f"{what}[{i}] at row {k}: {mine[k, i]!r} vs filterpy {ref[k, i]!r} ({err[k, i]:.1e})"


def assert_covariances_close(mine, ref, what):
    # P_ij relative to sqrt(P_ii P_jj) of the same step: the covariance
    # shrinks by orders of magnitude from P0 = I, so each step is its own scale.
    d = np.sqrt(np.einsum("kii->ki", ref))
    err = np.abs(mine - ref) / (d[:, :, None] * d[:, None, :])
    k, i, j = np.unravel_index(np.argmax(err), err.shape)
    assert err[k, i, j] <= TOL, f"{what}[{i},{j}] at row {k}: {mine[k, i, j]!r} vs filterpy {ref[k, i, j]!r} ({err[k, i, j]:.1e})"
    # and the diagonal to 1e-9 relative, pointwise
    rel = np.abs(np.einsum("kii->ki", mine) - d * d) / (d * d)
    assert np.max(rel) <= TOL, (what, np.max(rel))


@pytest.mark.parametrize("cmd, model, reference", [("ekf-check", "nonlinear", reference_ekf),
                                                  ("kf-check", "linear", reference_kf)])
def test_filter_matches_filterpy(cmd, model, reference, tmp_path):
    rows = trajectory(model)
    mine = ours(cmd, rows, tmp_path)
    ref = reference(rows)
    for name, a, b in zip(("prior", "prior covariance", "posterior", "posterior covariance"), mine, ref):
        assert np.all(np.isfinite(a)), name
        if a.ndim == 2:
            assert_states_close(a, b, name)
        else:
            assert_covariances_close(a, b, name)
    # A real test: the filter tracks the data and its covariance has converged.
    x_post, p_post = mine[2], mine[3]
    assert np.max(np.abs(x_post[N // 2:, 0] - rows[N // 2:, 1])) < 1e-6
    assert np.ptp(np.abs(rows[:, 1])) > 1e-4, "the trajectory moves"
    assert p_post[-1, 0, 0] < R, "the position variance converged below the sensor variance"
