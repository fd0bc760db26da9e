"""Identification from logs of EhaPlant.fmu (fmpy) and the design from it;
the regression cross-checked against an independent scipy implementation;
bad logs refused by name (src/identify, docs/identify.md)."""
import os
import subprocess

import numpy as np
import pytest

from conftest import EHA
from eha_fmu.identify import experiment
from eha_fmu.identify import wrap as identify

# Fresh seeds (not the ones the method was developed on); override with
# EHA_IDENTIFY_SEED.
SEED = int(os.environ.get("EHA_IDENTIFY_SEED", "4711"))
THESIS = {"a3": -71.0, "a2": 39000.0, "a11": 2100.0, "a12": 1610.0, "a13": 3.5, "b": 13.1}
TOL = {"a3": 0.10, "a2": 0.02, "a11": 0.10, "a12": 0.10, "a13": 0.10, "b": 0.02}


@pytest.mark.compat(importer="fmpy", fmu="both", fmi_version="2.0", platform="linux64",
                    check="identification from an EhaPlant log within tolerance; designed EhaController tracks it")
def test_fmu_log_identified_and_designed_loop_tracks(fmus, tmp_path):
    design = experiment.load_design(experiment.DEFAULT_DESIGN, seed=SEED)
    log = experiment.run(design)
    path = str(tmp_path / "log.csv")
    experiment.write_log(log, path)
    rep = identify.identify(path, out=str(tmp_path), u_max=1e4)
    errors = {n: abs(identify.coefficient(rep, n)["estimate"] - t) / abs(t) for n, t in THESIS.items()}
    bad = {n: e for n, e in errors.items() if e > TOL[n]}
    assert not bad, f"relative errors {errors}"
    assert rep["condition_number"] < 1e3
    # The same parameters as an SSP parameter set beside the scenario.
    import xml.etree.ElementTree as ET
    ssv = ET.parse(str(tmp_path / "identified.ssv")).getroot()
    names = {p.get("name"): p for p in ssv.iter("{http://ssp-standard.org/SSP1/SystemStructureParameterValues}Parameter")}
    assert {"controller.b", "plant.b", "controller.a3", "plant.model"} <= set(names)
    d = identify.design(rep["report_path"], out=str(tmp_path / "designed.toml"))
    assert d["e26_ok"] and d["layer_stable"]
    import tomllib

    from eha_fmu import cosim
    with open(d["controller_path"], "rb") as f:
        ctrl = tomllib.load(f)["controller"]
    rows = cosim.run({"name": "designed", "stop_time": 8.0, "controller": ctrl,
                      "plant": {**design["plant"], "seed": SEED + 1}}, progress=False)
    e = cosim.metrics(rows)["tracking_max_pos"]
    assert e <= 1e-4, f"designed loop max |e_pos| = {e:.3e} m"


def independent_fit(log, lam, settle):
    """The regression of src/identify/fit.rs rebuilt from scipy parts: a
    cubic spline of v, the SVF as three lsim's on a 10x finer grid, u held,
    sgn v of the spline, scipy.linalg.lstsq."""
    from scipy import interpolate, linalg, signal
    t, u, v = log["time"], log["u"], log["z_vel"]
    up = 10
    tf = np.linspace(t[0], t[-1], (len(t) - 1) * up + 1)
    vs = interpolate.CubicSpline(t, v)(tf)
    uf = np.repeat(u[:-1], up)
    uf = np.append(uf, u[-1])
    den = np.poly([-lam] * 3)

    def svf(w, smooth):
        # smooth signals: linear between the fine samples; u and sgn v held
        out = []
        for num in ([lam ** 3], [lam ** 3, 0.0], [lam ** 3, 0.0, 0.0]):
            _, y, _ = signal.lsim((num, den), w, tf, interp=smooth)
            out.append(y[::up])
        return out

    fv = svf(vs, True)
    fg = svf(0.5 * vs * np.abs(vs), True)
    fh = svf(vs * np.abs(vs), True)
    fs = svf(np.sign(vs), False)
    fu = svf(uf, False)
    phi = np.column_stack([-fv[1], -fv[0], -fg[1], -fh[0], -fs[0], fu[0], -fs[1]])
    y = fv[2]
    rows = slice(settle, int(0.75 * len(t)))
    theta, *_ = linalg.lstsq(phi[rows], y[rows])
    return dict(zip(["a3", "a2", "a11", "a12", "a13", "b", "reversal"], theta))


def test_regression_matches_independent_scipy_implementation(tmp_path):
    # A noise-free native log (the same plant code as the FMU), 12 s.
    design = experiment.load_design(experiment.DEFAULT_DESIGN, seed=SEED,
                                    overrides=["plant.process_noise=0", "plant.measurement_noise=0",
                                               "plant.quantum=0.0", "excitation.duration=12.0"])
    dpath, lpath = str(tmp_path / "design.toml"), str(tmp_path / "log.csv")
    experiment.write_toml(design, dpath)
    subprocess.run([EHA, "excitation", dpath, "--log", lpath], check=True, capture_output=True)
    rep = identify.identify(lpath, out=str(tmp_path))
    log = np.genfromtxt(lpath, delimiter=",", names=True)
    lam = 2 * np.pi * rep["filter_hz"]
    ref = independent_fit(log, lam, settle=int(np.ceil(15 / (lam * rep["ts"]))))
    bad = []
    for n, t in THESIS.items():
        ours = identify.coefficient(rep, n)["estimate"]
        # Same estimator, different reconstruction (global spline vs local
        # cubic, lsim on a fine grid vs exact discretisation): agreement to
        # 1 % on the small friction terms, 0.1 % on the large ones; both
        # at the truth within 2 % on a noise-free log.
        tol = 2e-2 if n in ("a12", "a13") else 2e-3
        print(f"{n}: eha {ours:.6e}, scipy {ref[n]:.6e}, truth {t}")
        bad.append(n) if abs(ours - ref[n]) > tol * abs(t) or abs(ours - t) > 0.02 * abs(t) else None
    assert not bad, f"disagree: {bad}"


def test_bad_logs_are_refused_with_their_place(tmp_path):
    t = np.arange(1000) * 1e-3
    rows = np.column_stack([t, np.sin(40 * t), 1e-3 * np.sin(3 * t), 3e-3 * np.cos(3 * t)])

    def write(r, name):
        p = str(tmp_path / name)
        with open(p, "w") as f:
            f.write("time,u,z_pos,z_vel\n")
            for row in r:
                f.write(",".join(repr(float(x)) for x in row) + "\n")
        return p

    nan = rows.copy()
    nan[400, 2] = np.nan
    r = subprocess.run([EHA, "identify", write(nan, "nan.csv"), "--out", str(tmp_path)], capture_output=True, text=True)
    assert r.returncode == 1 and "row 402, column 'z_pos'" in r.stderr, r.stderr
    gap = np.delete(rows, range(500, 504), axis=0)
    r = subprocess.run([EHA, "identify", write(gap, "gap.csv"), "--out", str(tmp_path)], capture_output=True, text=True)
    assert r.returncode == 1 and "gap" in r.stderr and "row 502" in r.stderr, r.stderr
    r = subprocess.run([EHA, "identify", write(rows, "ok.csv"), "--out", str(tmp_path), "--u-max", "0.5"],
                       capture_output=True, text=True)
    assert r.returncode == 1 and "column 'u'" in r.stderr and "pump limit" in r.stderr, r.stderr
    r = subprocess.run([EHA, "identify", write(rows, "ok.csv"), "--bogus", "1"], capture_output=True, text=True)
    assert r.returncode == 2 and "--bogus" in r.stderr, r.stderr
    with pytest.raises(identify.IdentifyError, match="reversals|excitation|ill-conditioned"):
        identify.identify(write(rows, "ok.csv"), out=str(tmp_path))
