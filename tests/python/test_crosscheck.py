"""Independent implementations: the LQ sliding surface against scipy's DARE."""
import subprocess

import numpy as np
import pytest
from scipy.linalg import solve_discrete_are

from conftest import EHA


@pytest.mark.parametrize("q", [(1.0, 1.0, 1.0), (100.0, 10.0, 1.0), (1e4, 1.0, 0.01)])
def test_lq_surface_matches_scipy_dare(q):
    ts = 1e-3
    out = subprocess.run([EHA, "surface", str(ts), *map(str, q)], check=True, capture_output=True, text=True).stdout.split("\n")
    c = np.array([float(v) for v in out[0].split()[1:]])
    p = np.array([float(v) for v in out[1].split()[1:]]).reshape(2, 2)
    # B(20)-(35) with diagonal Q: Gamma = Q11, Phi^ = Phi11, r = Q22
    a = np.array([[1.0, ts], [0.0, 1.0]])
    b = np.array([[0.0], [ts]])
    gamma = np.diag(q[:2])
    r = np.array([[q[2]]])
    p_ref = solve_discrete_are(a, b, gamma, r)
    assert np.allclose(p, p_ref, rtol=1e-9, atol=0), (p, p_ref)
    f = np.linalg.solve(r + b.T @ p_ref @ b, b.T @ p_ref @ a)
    assert np.allclose(c[:2], f.ravel(), rtol=1e-9)
    assert c[2] == 1.0
    assert np.all(np.abs(np.linalg.eigvals(a - b @ f)) < 1.0)
