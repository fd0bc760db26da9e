"""The fmpy co-simulation against the native Rust closed loop, and the
communication-step semantics of SPEC 5."""
import os

import numpy as np
import pytest

from conftest import ROOT, native
from eha_fmu import cosim

SCENARIOS = os.path.join(ROOT, "scenarios")
FMPY = dict(importer="fmpy", fmu="both", fmi_version="2.0", platform="linux64")


@pytest.mark.parametrize("name", ["default", "smcf_linear"])
@pytest.mark.compat(check="closed loop (FMU2Slave, Gauss-Seidel, h = Ts) equals the native loop bit for bit", **FMPY)
def test_fmu_cosimulation_equals_native_loop_bit_for_bit(name, tmp_path):
    path = os.path.join(SCENARIOS, f"{name}.toml")
    ref = native(path, str(tmp_path))
    rows = cosim.run(cosim.load_scenario(path), progress=False)
    assert rows.shape[0] == ref.shape[0]
    # native columns: the 17 of cosim.COLUMNS, then u_applied and sample
    assert np.array_equal(rows, ref[:, :17]), np.max(np.abs(rows - ref[:, :17]))
    # and the loop actually tracks (not a trivially equal pair of zeros)
    m = cosim.metrics(rows)
    assert m["tracking_max_pos"] < 5e-4 and m["u_max"] > 1.0


@pytest.mark.parametrize("name", ["default", "smcf_linear"])
@pytest.mark.compat(check="closed loop (FMU2Slave, Jacobi, h = Ts) equals the native Jacobi loop bit for bit", **FMPY)
def test_jacobi_cosimulation_equals_native_jacobi_loop_bit_for_bit(name, tmp_path):
    # The order of OMSimulator and fmpy's SSP runner: every FMU steps from
    # the previous communication point's values. The controller, left at
    # its defaults, estimates the one-sample delay and compensates it.
    src = os.path.join(SCENARIOS, f"{name}.toml")
    with open(src) as f:
        text = f.read()
    path = tmp_path / f"{name}.toml"
    path.write_text('master = "jacobi"\n' + text)
    ref = native(str(path), str(tmp_path))
    rows = cosim.run(cosim.load_scenario(str(path)), progress=False)
    assert np.array_equal(rows, ref[:, :17]), np.max(np.abs(rows - ref[:, :17]))
    m = cosim.metrics(rows)
    # measured 9.5e-6 m (default) and 2.6e-6 m (smcf_linear); 1.4e-4 and
    # 6.1e-6 m with the controller told there is no delay (input_delay = 0)
    assert m["tracking_max_pos"] < {"default": 2e-5, "smcf_linear": 8e-6}[name], m["tracking_max_pos"]


def _short(stop=0.6):
    sc = cosim.load_scenario(os.path.join(SCENARIOS, "default.toml"))
    sc["stop_time"] = stop
    return sc


@pytest.mark.compat(check="h = Ts/2 equals h = Ts at the shared points", **FMPY)
def test_half_step_equals_full_step():
    # h = Ts/2: one sample every other call, the plant integrates the same
    # substep grid: identical to h = Ts at the shared points.
    full = cosim.run(_short(), step=1e-3, progress=False)
    half = cosim.run(_short(), step=0.5e-3, progress=False)
    assert np.array_equal(half[::2, 1:], full[:, 1:])


@pytest.mark.parametrize("factor", [3.0, 2.5])
@pytest.mark.compat(check="h = 3 Ts and 2.5 Ts execute every sample in [t, t + h)", **FMPY)
def test_long_steps_execute_every_sample_in_the_interval(factor):
    # doStep(t, h) executes the samples n Ts in [t, t + h); outputs are those
    # of the last one, so ref_* at call k is the internal reference of sample
    # ceil((t + h)/Ts) - 1.
    ts = 1e-3
    h = factor * ts
    full = cosim.run(_short(), step=ts, progress=False)
    rows = cosim.run(_short(), step=h, progress=False)
    ref_col = cosim.COLUMNS.index("ref_pos")
    for k in range(len(rows) - 1):
        last = int(np.ceil(((k + 1) * h) / ts - 1e-9)) - 1
        assert rows[k, ref_col] == full[last, ref_col], (k, last)
    # the slower loop still runs and stays bounded
    assert np.all(np.isfinite(rows)) and np.max(np.abs(rows[:, 2])) < 0.05


def test_metrics_match_the_native_table(tmp_path):
    import subprocess

    from conftest import EHA
    path = os.path.join(SCENARIOS, "default.toml")
    out = subprocess.run([EHA, "run", path, "--out", str(tmp_path)], check=True, capture_output=True, text=True).stdout
    rows = cosim.run(cosim.load_scenario(path), progress=False)
    table = cosim.table(cosim.metrics(rows), "x").splitlines()
    native_rows = [ln for ln in out.splitlines() if ln.startswith(("tracking", "estimation"))]
    for line in native_rows:
        label = line[:22]
        mine = next(ln for ln in table if ln.startswith(label))
        assert [float(v) for v in line[22:].split()] == pytest.approx([float(v) for v in mine[22:].split()], rel=1e-3)


def test_main_job_writes_csv_and_png(tmp_path):
    import subprocess
    import sys
    r = subprocess.run([os.path.join(os.path.dirname(sys.executable), "eha-cosim"), os.path.join(SCENARIOS, "smcf_linear.toml"), "--out", str(tmp_path)],
                       check=True, capture_output=True, text=True)
    assert "tracking error max" in r.stdout
    png = tmp_path / "smcf_linear.png"
    assert png.exists() and png.stat().st_size > 20000
    assert (tmp_path / "smcf_linear_fmu.csv").exists()
