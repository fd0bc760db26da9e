#!/usr/bin/env python3
"""Co-simulate EhaController.fmu and EhaPlant.fmu from fmpy.

Gauss-Seidel master, controller first (SPEC 5): at each communication point
plant outputs -> controller inputs -> controller doStep -> controller outputs
-> plant inputs -> plant doStep. Jacobi master (scenario key
master = "jacobi", or --master jacobi): both units step from the values
available at t_k, so the plant integrates [t_k, t_k+1) with the controller
output of the previous step (before the first: its output after
initialisation). Row k of the result holds the plant outputs at t_k and the
controller outputs of the doStep at t_k, like the native runner's trace.

`run(scenario)` and `metrics(rows)` are the loop and the metrics that the
campaign engine (python/eha_fmu/campaign/engines.py) calls for every FMU run.

    eha-cosim [SCENARIO.toml] [--out DIR] [--step H] [--master ORDER] [--no-plots]
"""
import argparse
import os
import sys
import tomllib

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave, defaultCallbacks, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE
from fmpy.fmi3 import FMU3Slave

from eha_fmu import components, paths

ROOT = paths.root()
COLUMNS = ["time", "u", "x_pos", "x_vel", "x_acc", "z_pos", "z_vel", "xhat_pos", "xhat_vel", "xhat_acc",
           "ref_pos", "ref_vel", "ref_acc", "s", "k_pos", "k_vel", "k_acc"]
CTRL_OUT = ["u", "xhat_pos", "xhat_vel", "xhat_acc", "ref_pos", "ref_vel", "ref_acc", "s", "k_pos", "k_vel", "k_acc"]
PLANT_OUT = ["x_pos", "x_vel", "x_acc", "z_pos", "z_vel"]
VALID = ["z_pos_valid", "z_vel_valid"]


MASTERS = ("gauss-seidel", "jacobi")


class Refused(Exception):
    """An FMU refused the scenario's parameters (instantiation or initialisation)."""


class Diverged(Exception):
    """A doStep failed (fmi2Discard: the loop diverged); `rows` holds the steps before it."""

    def __init__(self, message, rows, step):
        super().__init__(message)
        self.rows, self.step = rows, step

_EXTRACTED: dict[tuple[str, float], tuple] = {}  # FMU path -> (model description, unzip dir): one extraction per process


def _extracted(path):
    path = os.path.abspath(path)
    key = (path, os.path.getmtime(path))
    if key not in _EXTRACTED:
        _EXTRACTED[key] = (read_model_description(path), extract(path))
    return _EXTRACTED[key]


class Unit:
    """One FMU instance (FMI 2.0 or 3.0 Co-Simulation) with name-based access."""

    STATUS = ("ok", "warning", "discard", "error", "fatal", "pending")

    def __init__(self, path, name, params, echo=True, mapping=None):
        self.md, self.dir = _extracted(path)
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.mapping = mapping or {}
        self.fmi3 = self.md.fmiVersion == "3.0"
        self.messages: list[tuple[str, str, str]] = []  # (status, category, message) as the FMU logged them

        def record(status, category, message):
            m = (self.STATUS[status] if 0 <= status < 6 else str(status), category.decode(), message.decode())
            self.messages.append(m)
            if echo:
                print(f"{self.md.modelName} [{m[0]}] {m[1]}: {m[2]}", file=sys.stderr)

        ident = self.md.coSimulation.modelIdentifier
        if self.fmi3:
            self.fmu = FMU3Slave(guid=self.md.guid, unzipDirectory=self.dir, modelIdentifier=ident, instanceName=name)
            self.fmu.instantiate(logMessage=lambda env, status, category, message: record(status, category, message))
            self.fmu.enterInitializationMode(startTime=0.0)
            self.get_real, self.set_real = self.fmu.getFloat64, self.fmu.setFloat64
            self.get_int, self.set_int = self.fmu.getInt32, self.fmu.setInt32
        else:
            # the ctypes objects live as long as the instance
            self._logger = fmi2CallbackLoggerTYPE(lambda env, inst, status, category, message:
                                                  record(status, category, message))
            self.callbacks = fmi2CallbackFunctions()
            self.callbacks.logger = self._logger
            self.callbacks.allocateMemory = defaultCallbacks.allocateMemory
            self.callbacks.freeMemory = defaultCallbacks.freeMemory
            self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=self.dir, modelIdentifier=ident, instanceName=name)
            self.fmu.instantiate(callbacks=self.callbacks)
            self.fmu.setupExperiment(startTime=0.0)
            self.fmu.enterInitializationMode()
            self.get_real, self.set_real = self.fmu.getReal, self.fmu.setReal
            self.get_int, self.set_int = self.fmu.getInteger, self.fmu.setInteger
        self.get_bool, self.set_bool = self.fmu.getBoolean, self.fmu.setBoolean
        try:
            for k, v in params.items():
                self.set(k, v)
            self.fmu.exitInitializationMode()
        except Exception as e:
            self.fmu.freeInstance()
            raise Refused(f"{self.md.modelName}: {e} {self.errors()}".strip()) from e

    def step(self, t, h):
        """doStep on [t, t + h); an FMI 3.0 request to terminate is a failed step."""
        if self.fmi3:
            _, terminate, _, last = self.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
            if terminate:
                raise RuntimeError(f"{self.md.modelName} asked to terminate at t = {last}")
        else:
            self.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)

    def errors(self):
        """The FMU's logged errors and discards, for the exception that reports a failed call."""
        return "; ".join(m for st, _, m in self.messages if st in ("discard", "error", "fatal"))

    def set(self, name, value):
        name = self.mapping.get(name, name)
        if name not in self.vars:
            raise KeyError(f"{self.md.modelName} has no variable '{name}'")
        var = self.vars[name]
        ty = components.kind(var)
        if ty == "Real":
            self.set_real([var.valueReference], [float(value)])
        elif ty == "Integer":
            self.set_int([var.valueReference], [int(value)])
        else:
            self.set_bool([var.valueReference], [bool(value)])

    def refs(self, names):
        return [self.vars[self.mapping.get(n, n)].valueReference for n in names]

    def close(self):
        try:
            self.fmu.terminate()
        finally:
            self.fmu.freeInstance()


def load_scenario(path):
    if path is None:
        return {"name": "default", "stop_time": 8.0, "controller": {}, "plant": {}}
    with open(path, "rb") as f:
        s = tomllib.load(f)
    s.setdefault("name", os.path.splitext(os.path.basename(path))[0])
    s.setdefault("stop_time", 8.0)
    s.setdefault("controller", {})
    s.setdefault("plant", {})
    # [fmus] paths are relative to the scenario's folder
    s.setdefault("_dir", os.path.dirname(os.path.abspath(path)))
    return s


def _step_size(scenario, comp):
    """The communication step: our controller's Ts (its parameter, default 1 ms); with a foreign
    controller the scenario key `step`, else its DefaultExperiment stepSize, else 1 ms (as the
    Rust engine, FmuScenario's step)."""
    if comp.ours:
        return float(scenario["controller"].get("Ts", 1e-3))
    if "step" in scenario:
        return float(scenario["step"])
    de = getattr(comp.md, "defaultExperiment", None)
    return float(de.stepSize) if de is not None and de.stepSize else 1e-3


class _Outputs:
    """Reads a fixed list of our output names from one unit; names it lacks read as NaN."""

    def __init__(self, unit, comp, names):
        self.unit = unit
        have = [i for i, n in enumerate(names) if comp.var(n) is not None]
        self.refs = [comp.var(names[i]).valueReference for i in have]
        self.full = len(have) == len(names)
        self.index = np.array(have, dtype=int)
        self.buf = np.full(len(names), np.nan)

    def read(self):
        v = self.unit.get_real(self.refs) if self.refs else []
        if self.full:
            return v
        self.buf[self.index] = v
        return list(self.buf)


# What run_loaded records besides the rows, at each t_k: (role, variable).
LOAD_RECORD = (("load", "f_ext"), ("plant", "dp"), ("plant", "f_hyd"), ("load", "y_pos"), ("load", "y_vel"))
LOAD_COLUMNS = [name for _, name in LOAD_RECORD]


def run(scenario, fmu_dir=None, step=None, progress=True, master=None, faults=None):
    """Co-simulate a scenario (dict as load_scenario returns); the rows of the
    trace (COLUMNS; a column whose output a component lacks is NaN).
    `faults`, a list, receives the controller's fault status per step.

    Master order (SPEC 5): Gauss-Seidel steps the controller on the plant's
    outputs at t_k and the plant on the controller's new output; Jacobi
    steps both on the values at t_k. A load (a third component, [fmus]
    load) and the plant always exchange their values at t_k, whatever the
    order: the load steps from the plant's x_pos, x_vel at t_k and the plant
    from the load's f_ext at t_k (an explicit coupling: the communication
    step must resolve the coupling's frequency, docs/loads.md)."""
    return _loop(scenario, fmu_dir, step, progress, master, faults, ())[0]


def run_loaded(scenario, fmu_dir=None, step=None, progress=True, master=None):
    """`run` of a scenario with a load, and the LOAD_COLUMNS at each t_k
    (the load's f_ext, the plant's dp and f_hyd, the load's y_pos, y_vel)."""
    return _loop(scenario, fmu_dir, step, progress, master, None, LOAD_RECORD)


def _loop(scenario, fmu_dir, step, progress, master, faults, record):
    master = master or scenario.get("master", "gauss-seidel")
    if master not in MASTERS:
        raise ValueError(f"master '{master}' is not one of {MASTERS}")
    jacobi = master == "jacobi"
    # EHA_FMU_DIR points at another build of the FMUs (default: fmu/)
    comps = components.components(scenario, fmu_dir)
    wired = set(components.connections(comps))
    units = {}
    try:
        for role, comp in comps.items():
            units[role] = Unit(comp.path, role, comp.params, echo=progress, mapping=comp.mapping)
    except Exception:
        for u in units.values():
            u.close()
        raise
    ctrl, plant, load = units["controller"], units["plant"], units.get("load")
    cc, pc, lc = comps["controller"], comps["plant"], comps.get("load")
    h = step or _step_size(scenario, cc)
    n = int(np.ceil(scenario["stop_time"] / h - 1e-9))

    def vr(comp, name):
        return comp.var(name).valueReference

    def links(src, dst):
        return [(o, i) for (s, o, d, i) in components.CONNECTIONS if (s, o, d, i) in wired and s == src and d == dst]

    p_out = _Outputs(plant, pc, PLANT_OUT)
    # plant z_pos, z_vel -> controller; x_acc -> z_acc (read only by the full-state DSMC)
    reals = [(o, i) for o, i in links("plant", "controller") if o in PLANT_OUT]
    z_idx, z_in = [PLANT_OUT.index(o) for o, _ in reals], [vr(cc, i) for _, i in reals]
    # plant z_pos_valid, z_vel_valid -> controller (false during a dropout)
    flags = [(o, i) for o, i in links("plant", "controller") if o in VALID]
    valid_out, valid_in = [vr(pc, o) for o, _ in flags], [vr(cc, i) for _, i in flags]
    c_out = _Outputs(ctrl, cc, CTRL_OUT)
    u_in = [vr(pc, "u")]
    fault_out = [vr(cc, "fault")] if cc.var("fault") is not None else None
    if load is not None:
        to_load = links("plant", "load")
        l_idx, l_in = [PLANT_OUT.index(o) for o, _ in to_load], [vr(lc, i) for _, i in to_load]
        f_out, f_in = [vr(lc, "f_ext")], [vr(pc, "f_ext")]
    # recorded variables by the FMU's own name (through the map)
    rec = [(units[r], units[r].refs([name])) for r, name in record]
    extra = np.empty((n, len(rec)))
    rows = np.empty((n, len(COLUMNS)))
    every = max(n // 20, 1)
    c = c_out.read()  # Jacobi: the output the plant sees first
    try:
        for k in range(n):
            t = k * h  # drift-free communication points
            x = p_out.read()
            if rec:
                extra[k] = [u.get_real(r)[0] for u, r in rec]
            if load is not None:  # the load port: both sides from the values at t_k
                plant.set_real(f_in, load.get_real(f_out))
                load.set_real(l_in, [x[i] for i in l_idx])
            ctrl.set_real(z_in, [x[i] for i in z_idx])
            if valid_in:
                ctrl.set_bool(valid_in, plant.get_bool(valid_out))
            if jacobi:  # every input from the values at t_k
                plant.set_real(u_in, c[:1])
            ctrl.step(t, h)
            c = c_out.read()
            if not jacobi:
                plant.set_real(u_in, c[:1])
            plant.step(t, h)
            if load is not None:
                load.step(t, h)
            rows[k] = [t, c[0], *x, *c[1:]]
            if faults is not None and fault_out is not None:
                faults.append(ctrl.get_int(fault_out)[0])
            if progress and k % every == 0:
                print(f"\r{scenario['name']}: {100 * k / n:3.0f} %", end="", file=sys.stderr, flush=True)
    except Exception as e:
        why = "; ".join(filter(None, [u.errors() for u in units.values()]))
        raise Diverged(f"step {k} at t = {k * h}: {e} {why}".strip(), rows[:k], k) from e
    finally:
        for u in units.values():
            u.close()
    if progress:
        print(f"\r{scenario['name']}: 100 %", file=sys.stderr)
    return rows, extra


def converge_steps(v):
    """First index after which |v| stays within the envelope of its second half."""
    bound = np.max(np.abs(v[len(v) // 2:]), initial=0.0)
    over = np.nonzero(np.abs(v) > bound)[0]
    return int(over[-1] + 1) if len(over) else 0


def rms(v):
    """RMS with the native metrics' rounding: a sequential sum (np.cumsum
    accumulates left to right like the Rust fold; np.mean sums pairwise),
    so both engines report the same bits."""
    return float(np.sqrt(np.cumsum(v * v)[-1] / len(v))) if len(v) else 0.0


def metrics(rows):
    col = {n: rows[:, i] for i, n in enumerate(COLUMNS)}
    m = {}
    for s in ("pos", "vel", "acc"):
        ec = col[f"ref_{s}"] - col[f"x_{s}"]
        ef = col[f"xhat_{s}"] - col[f"x_{s}"]
        m[f"tracking_max_{s}"] = float(np.max(np.abs(ec), initial=0.0))
        m[f"tracking_rms_{s}"] = rms(ec)
        m[f"estimation_max_{s}"] = float(np.max(np.abs(ef), initial=0.0))
        m[f"estimation_rms_{s}"] = rms(ef)
    m["u_rms"] = rms(col["u"])
    m["u_max"] = float(np.max(np.abs(col["u"]), initial=0.0))
    m["converge_steps_pos"] = converge_steps(col["xhat_pos"] - col["x_pos"])
    m["converge_steps_acc"] = converge_steps(col["xhat_acc"] - col["x_acc"])
    return m


def table(m, title):
    lines = [title, f"{'':<22}{'position m':>13}{'velocity m/s':>13}{'accel m/s2':>13}"]
    for label, key in (("tracking error max", "tracking_max"), ("tracking error RMS", "tracking_rms"),
                       ("estimation error max", "estimation_max"), ("estimation error RMS", "estimation_rms")):
        lines.append(f"{label:<22}" + "".join(f"{m[f'{key}_{s}']:>13.3e}" for s in ("pos", "vel", "acc")))
    lines.append(f"{'control effort RMS u':<22}{m['u_rms']:>13.3e}  (max |u| {m['u_max']:.3e})")
    lines.append(f"{'steps to converge':<22}{m['converge_steps_pos']:>13}  (acceleration: {m['converge_steps_acc']})")
    return "\n".join(lines)


def plot(rows, name, out, dpi=110):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    col = {n: rows[:, i] for i, n in enumerate(COLUMNS)}
    t = col["time"]
    fig, ax = plt.subplots(3, 2, figsize=(13, 9), sharex=True)
    labels = {"pos": "position (m)", "vel": "velocity (m/s)", "acc": "acceleration (m/s²)"}
    for i, s in enumerate(("pos", "vel", "acc")):
        a = ax[i, 0]
        # estimate and measurement first, so that the desired and true
        # states stay visible on top of a noisy estimate
        a.plot(t, col[f"xhat_{s}"], "-", color="tab:red", lw=0.6, alpha=0.6, label="estimated")
        if s != "acc":
            a.plot(t, col[f"z_{s}"], ".", color="0.6", ms=1, label="measured")
        a.plot(t, col[f"x_{s}"], "b-", lw=1.0, label="true")
        a.plot(t, col[f"ref_{s}"], "k--", lw=1.0, label="desired")
        a.set_ylabel(labels[s])
        a.legend(loc="upper right", fontsize=7)
        b = ax[i, 1]
        b.plot(t, col[f"xhat_{s}"] - col[f"x_{s}"], "-", color="tab:red", lw=0.6, alpha=0.7, label="estimation error x̂ − x")
        b.plot(t, col[f"ref_{s}"] - col[f"x_{s}"], "b-", lw=0.8, label="tracking error x_d − x")
        b.legend(loc="upper right", fontsize=7)
    ax[2, 0].set_xlabel("time (s)")
    ax[2, 1].set_xlabel("time (s)")
    fig.suptitle(f"{name}: desired, true, measured and estimated states; errors")
    fig.tight_layout()
    path = os.path.join(out, f"{name}.png")
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("scenario", nargs="?", help="scenario TOML (default: the embedded default scenario)")
    ap.add_argument("--out", default=os.path.join(ROOT, "out"))
    ap.add_argument("--step", type=float, default=None, help="communication step h (default Ts)")
    ap.add_argument("--master", choices=MASTERS, default=None,
                    help="master order (default: the scenario's, else gauss-seidel)")
    ap.add_argument("--no-plots", action="store_true")
    a = ap.parse_args()
    sc = load_scenario(a.scenario)
    rows = run(sc, step=a.step, master=a.master)
    os.makedirs(a.out, exist_ok=True)
    csv = os.path.join(a.out, f"{sc['name']}_fmu.csv")
    np.savetxt(csv, rows, delimiter=",", header=",".join(COLUMNS), comments="")
    print(table(metrics(rows), f"{sc['name']} (fmpy co-simulation, {len(rows)} steps)"))
    print(f"trace: {csv}")
    if not a.no_plots:
        print(f"plot: {plot(rows, sc['name'], a.out)}")


if __name__ == "__main__":
    main()
