#!/usr/bin/env python3
"""Run the identification experiment on EhaPlant.fmu through fmpy and write the log.

The committed design (scenarios/identify/excitation.toml) names the
stabilising loop (EhaController.fmu, proportional position control with an
external reference) and the multisine reference; `eha excitation` generates
the reference samples. The master is Gauss-Seidel with h = Ts, controller
first (SPEC 5). The log has the columns time, u, z_pos, z_vel at the fixed
sample period, u the pump-speed command the plant applied (the run is
refused if it reaches the pump limit or the position leaves the stroke
limit). The design (with the --set overrides) is written beside the log as
LOG.scenario.toml: `eha identify` reads the pump limit from it.

    eha-identify-experiment [DESIGN.toml] --out LOG.csv
        [--set plant.NAME=VALUE ...] [--seed N]
"""
import argparse
import os
import subprocess
import tempfile
import tomllib

import numpy as np

from eha_fmu import paths
from eha_fmu.cosim import Unit

ROOT = paths.root()

DEFAULT_DESIGN = os.path.join(ROOT, "scenarios", "identify", "excitation.toml")


def parse_value(text):
    return tomllib.loads(f"v = {text}")["v"]


def load_design(path, overrides=(), seed=None):
    with open(path, "rb") as f:
        d = tomllib.load(f)
    for kv in overrides:
        key, _, val = kv.partition("=")
        section, _, name = key.partition(".")
        if section not in ("plant", "controller", "excitation") or not name or not _:
            raise SystemExit(f"--set {kv}: expected plant.NAME=VALUE, controller.NAME=VALUE or excitation.NAME=VALUE")
        d.setdefault(section, {})[name] = parse_value(val)
    if seed is not None:
        d["excitation"]["seed"] = seed
        d.setdefault("plant", {})["seed"] = seed
    return d


def write_toml(d, path):
    def val(v):
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, str):
            return '"' + v.replace('"', '\\"') + '"'
        return repr(v)
    lines = [f"{k} = {val(v)}" for k, v in d.items() if not isinstance(v, dict)]
    for k, v in d.items():
        if isinstance(v, dict):
            lines.append(f"\n[{k}]")
            lines += [f"{n} = {val(x)}" for n, x in v.items()]
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


def reference(design):
    """The excitation reference (time, xd_pos, xd_vel, xd_acc) from eha."""
    with tempfile.TemporaryDirectory() as tmp:
        dpath, rpath = os.path.join(tmp, "design.toml"), os.path.join(tmp, "ref.csv")
        write_toml(design, dpath)
        r = subprocess.run([paths.eha_bin(), "excitation", dpath, "--reference", rpath], capture_output=True, text=True)
        if r.returncode != 0:
            raise SystemExit(r.stderr.strip())
        return np.loadtxt(rpath, delimiter=",", skiprows=1, ndmin=2)


def run(design, fmu_dir=None):
    """Co-simulate the experiment; return the log columns as a dict."""
    fmu_dir = fmu_dir or os.environ.get("EHA_FMU_DIR", os.path.join(ROOT, "fmu"))
    ref = reference(design)
    ctrl_p, plant_p = design.get("controller", {}), design.get("plant", {})
    ts = float(ctrl_p.get("Ts", 1e-3))
    limit = float(design["excitation"]["stroke_limit"])
    ctrl = Unit(os.path.join(fmu_dir, "EhaController.fmu"), "controller", ctrl_p)
    plant = Unit(os.path.join(fmu_dir, "EhaPlant.fmu"), "plant", plant_p)
    # the pump limit in force: the design's, else the plant FMU's start value
    u_max = float(plant_p.get("u_max", plant.vars["u_max"].start))
    z_in, xd_in, u_out = ctrl.refs(["z_pos", "z_vel"]), ctrl.refs(["xd_pos", "xd_vel", "xd_acc"]), ctrl.refs(["u"])
    u_in, p_out = plant.refs(["u"]), plant.refs(["x_pos", "z_pos", "z_vel"])
    n = len(ref)
    log = np.empty((n, 4))
    try:
        for k in range(n):
            t = k * ts
            x_pos, z_pos, z_vel = plant.fmu.getReal(p_out)
            if abs(x_pos) > limit:
                raise SystemExit(f"t = {t:.4f} s: |x| = {abs(x_pos):.3e} m left the stroke limit {limit:.3e} m")
            ctrl.fmu.setReal(z_in, [z_pos, z_vel])
            ctrl.fmu.setReal(xd_in, list(ref[k, 1:4]))
            ctrl.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=ts)
            u = ctrl.fmu.getReal(u_out)[0]
            if abs(u) >= u_max:
                raise SystemExit(f"t = {t:.4f} s: |u| = {abs(u):.3e} rad/s reaches the pump limit {u_max:.3e}")
            plant.fmu.setReal(u_in, [u])
            plant.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=ts)
            log[k] = [t, u, z_pos, z_vel]
    finally:
        ctrl.close()
        plant.close()
    return log


def scenario_path(log_path):
    """The scenario beside a log (LOG.csv -> LOG.scenario.toml), as `eha identify` looks for it."""
    return os.path.splitext(log_path)[0] + ".scenario.toml"


def write_log(log, path):
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(path, "w") as f:
        f.write("time,u,z_pos,z_vel\n")
        for row in log:
            f.write(",".join(repr(float(v)) for v in row) + "\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("design", nargs="?", default=DEFAULT_DESIGN)
    ap.add_argument("--out", required=True, help="log CSV to write")
    ap.add_argument("--set", action="append", default=[], metavar="SECTION.NAME=VALUE")
    ap.add_argument("--seed", type=int, default=None, help="excitation phases and plant noise seed")
    a = ap.parse_args()
    design = load_design(a.design, a.set, a.seed)
    log = run(design)
    write_log(log, a.out)
    # the design beside the log: `eha identify` reads the pump limit from it
    write_toml(design, scenario_path(a.out))
    print(f"log: {a.out} ({len(log)} samples at Ts = {log[1, 0] - log[0, 0]:g} s, max |u| {np.max(np.abs(log[:, 1])):.3e} rad/s)")


if __name__ == "__main__":
    main()
