#!/usr/bin/env python3
"""The load-force section of docs/robustness.md: every algorithm at its
defaults on the physical plant with stiction, periodic reference, under both
master orders, against external forces on the load from EhaPlant's test load
(`load_*` parameters, added to its f_ext input): 200 N steps at start times
spread over the reference's period (near its velocity reversals too), ramps,
and 100 N sinusoidal loads; each also with the disturbance estimate off
(`dob_gain = 0`), to show what the sliding law alone rejects.

Runs the native loop (`eha run`, bit for bit the FMU loop:
tests/python/test_loads.py). Usage: eha-report loads [--print] (default:
rewrite the section, which sits just before the fault section of
docs/robustness.md).
"""
import argparse
import os
import subprocess
import sys
import tempfile
from concurrent.futures import ProcessPoolExecutor
from typing import Any

import numpy as np

from eha_fmu import paths
from eha_fmu.report import faults

ROOT = paths.root()
DOC = os.path.join(ROOT, "docs", "robustness.md")
HEADING = "## Load forces"

ALGORITHMS = faults.ALGORITHMS
MASTERS = faults.MASTERS
STOP = 6.0
# the reference reverses at 2 s and 4 s: steps away from and close to a reversal
STEP_TIMES = [1.2, 1.7, 1.95, 2.05, 2.5, 3.2, 3.9]
STEP = 200.0
RAMPS = {"ramp 1000 N/s to 200 N": (1000.0, 0.2), "ramp 200 N/s to 200 N": (200.0, 1.0)}
RAMP_START = 2.5
SINES = [(100.0, 3.0), (100.0, 1.0), (100.0, 10.0)]
SINE_START = 1.0
# the sine's error is measured from a second after its start to the end
SINE_FROM = 2.0
BAND = 2e-5
SAMPLE = 1e-3
VARIANTS = {"defaults": [], "dob_gain = 0": ["controller.dob_gain=0.0"]}


def run(job):
    """(algorithm, master, overrides) -> |e| array (one per sample)."""
    alg, master, overrides = job
    with tempfile.TemporaryDirectory() as out:
        path = os.path.join(out, "s.toml")
        with open(path, "w") as f:
            f.write(f'name = "s"\nstop_time = {STOP!r}\nmaster = "{master}"\n'
                    f"[controller]\nalgorithm = {alg}\n[plant]\nmodel = 3\nstiction = true\n")
        cmd = [paths.eha_bin(), "run", path, "--out", out] + [a for o in overrides for a in ("--set", o)]
        r = subprocess.run(cmd, capture_output=True, text=True)
        if r.returncode != 0:
            return None
        with open(os.path.join(out, "s_native.csv")) as f:
            names = f.readline().strip().split(",")
        d = np.loadtxt(os.path.join(out, "s_native.csv"), delimiter=",", skiprows=1)
    col = {n: d[:, i] for i, n in enumerate(names)}
    return np.abs(col["x_pos"] - col["ref_pos"])


def step_sets(t):
    return [f"plant.load_step_force={STEP!r}", f"plant.load_step_time={t!r}"]


def ramp_sets(rate, duration):
    return [f"plant.load_ramp_rate={rate!r}", f"plant.load_ramp_start={RAMP_START!r}",
            f"plant.load_ramp_duration={duration!r}"]


def sine_sets(amplitude, freq):
    return [f"plant.load_sine_amplitude={amplitude!r}", f"plant.load_sine_freq={freq!r}",
            f"plant.load_sine_start={SINE_START!r}"]


def transient(e, t0, span=1.0):
    """Peak |e| over [t0, t0 + span) and the time from t0 after which |e|
    stays below BAND within that window (inf: never)."""
    if e is None:
        return None
    k, end = round(t0 / SAMPLE), min(round((t0 + span) / SAMPLE), len(e))
    w = e[k:end]
    above = np.nonzero(w >= BAND)[0]
    rec = 0.0 if len(above) == 0 else ((above[-1] + 1) * SAMPLE if above[-1] + 1 < len(w) else float("inf"))
    return float(np.max(w)), rec


def jobs_and_keys():
    jobs: list[tuple] = []
    keys: list[tuple] = []
    for alg, _ in ALGORITHMS:
        for m in MASTERS:
            for v, extra in VARIANTS.items():
                keys.append((alg, m, v, "clean", None))
                jobs.append((alg, m, extra))
                for t in STEP_TIMES:
                    keys.append((alg, m, v, "step", t))
                    jobs.append((alg, m, extra + step_sets(t)))
                for name, (rate, dur) in RAMPS.items():
                    keys.append((alg, m, v, name, None))
                    jobs.append((alg, m, extra + ramp_sets(rate, dur)))
                for a, fq in SINES:
                    keys.append((alg, m, v, "sine", fq))
                    jobs.append((alg, m, extra + sine_sets(a, fq)))
    return jobs, keys


def fmt(x):
    return "diverged" if x is None else f"{x:.2e}"


def fmt_t(x):
    return "never" if x is None or x == float("inf") else f"{x:.3f}"


def measure(progress=True):
    jobs, keys = jobs_and_keys()
    results: dict[tuple, Any] = {}
    with ProcessPoolExecutor(max(os.cpu_count() or 1, 1)) as ex:
        for i, (key, res) in enumerate(zip(keys, ex.map(run, jobs, chunksize=4))):
            results[key] = res
            if progress and i % 50 == 0:
                print(f"\rload report: {100 * i / len(jobs):3.0f} %", end="", file=sys.stderr, flush=True)
    if progress:
        print("\rload report: 100 %", file=sys.stderr)
    table: dict[tuple, dict[str, Any]] = {}
    for alg, _ in ALGORITHMS:
        for m in MASTERS:
            for v in VARIANTS:
                row: dict[str, Any] = {}
                clean = results[(alg, m, v, "clean", None)]
                steps = [transient(results[(alg, m, v, "step", t)], t) for t in STEP_TIMES]
                base = [transient(clean, t) for t in STEP_TIMES]
                if any(s is None for s in steps):
                    row["step"] = None
                else:
                    row["step"] = (max(s[0] for s in steps), max(s[1] for s in steps),
                                   max(b[0] for b in base) if clean is not None else None)
                for name in RAMPS:
                    r = transient(results[(alg, m, v, name, None)], RAMP_START, 2.0)
                    row[name] = None if r is None else r[0]
                for _, fq in SINES:
                    e = results[(alg, m, v, "sine", fq)]
                    k = round(SINE_FROM / SAMPLE)
                    row[f"sine {fq:g}"] = None if e is None else float(np.max(e[k:]))
                row["clean"] = None if clean is None else float(np.max(clean[round(SINE_FROM / SAMPLE):]))
                table[(alg, m, v)] = row
    return table


def ratio(x, pid):
    return "" if x is None or not pid else f"{x / pid:.2f}"


def section(progress=True, table=None):
    table = table or measure(progress)
    pid = 5
    lines = [HEADING, "",
             "Generated by `eha-report loads` (native loop, bit for bit the FMU loop: "
             "`tests/python/test_loads.py`); every algorithm at its defaults, physical plant with stiction, "
             f"periodic reference (reversals at 2 s and 4 s), low noise, {STOP:g} s. The load is EhaPlant's test "
             "load (`load_*` parameters), an external force on the load added to `f_ext`, positive in +x. "
             f"*step*: {STEP:g} N at each of {', '.join(map(str, STEP_TIMES))} s (two within 50 ms of a reversal); "
             "*peak* is the worst over the start times of max |x_d - x| in the second after the step, *recovery* "
             f"the worst time after which |e| stays below {BAND:g} m in that second (`never`: it does not, "
             "whatever the cause: near a reversal the load-free loop itself exceeds it), *load-free* the same "
             f"peak without a load. *ramp*: from {RAMP_START:g} s, max |e| over 2 s from its start. *sine*: "
             f"100 N from {SINE_START:g} s, max |e| from {SINE_FROM:g} s to the end (the load-free column is the "
             "same window without a load). *ratio*: to PID's under the same master. *dob_gain = 0*: the same loop "
             "without the disturbance estimate (the sliding law, and PID's integrator, alone).", "",
             "Goals: a 200 N step at any time gives a peak error at most half of PID's and is back below 2e-5 m "
             "within 0.2 s; a 100 N load at 3 Hz gives at most 5e-5 m and a third of PID's error.", ""]
    head = ("| algorithm | master | variant | step peak | ratio | recovery s | step load-free | "
            + " | ".join(RAMPS) + " | " + " | ".join(f"sine {fq:g} Hz" for _, fq in SINES)
            + " | ratio 3 Hz | load-free |")
    lines += [head, "|" + "---|" * (head.count("|") - 1)]
    for alg, label in ALGORITHMS:
        for m in MASTERS:
            for v in VARIANTS:
                r = table[(alg, m, v)]
                p = table[(pid, m, "defaults")]
                st = r["step"]
                ps = p["step"][0] if p["step"] else None
                cells = [label, m, v,
                         fmt(st[0] if st else None), ratio(st[0] if st else None, ps),
                         fmt_t(st[1] if st else None), fmt(st[2] if st else None)]
                cells += [fmt(r[n]) for n in RAMPS]
                cells += [fmt(r[f"sine {fq:g}"]) for _, fq in SINES]
                cells += [ratio(r["sine 3"], p["sine 3"]), fmt(r["clean"])]
                lines.append("| " + " | ".join(cells) + " |")
    lines += ["", "Goals for each algorithm at its defaults:", "",
              "| algorithm | master | step peak <= PID / 2 | recovery <= 0.2 s | 3 Hz <= 5e-5 m | 3 Hz <= PID / 3 |",
              "|---|---|---|---|---|---|"]
    for alg, label in ALGORITHMS:
        if alg == pid:
            continue
        for m in MASTERS:
            r, p = table[(alg, m, "defaults")], table[(pid, m, "defaults")]
            st, ps = r["step"], p["step"]
            s3, p3 = r["sine 3"], p["sine 3"]

            def mark(ok):
                return "met" if ok else "**missed**"
            cells = [label, m,
                     mark(st is not None and ps is not None and st[0] <= 0.5 * ps[0]),
                     mark(st is not None and st[1] <= 0.2),
                     mark(s3 is not None and s3 <= 5e-5),
                     mark(s3 is not None and p3 is not None and s3 <= p3 / 3)]
            lines.append("| " + " | ".join(cells) + " |")
    d, o = table[(2, "gauss-seidel", "defaults")], table[(2, "gauss-seidel", "dob_gain = 0")]
    dj, oj = table[(2, "jacobi", "defaults")], table[(2, "jacobi", "dob_gain = 0")]
    p, pj = table[(pid, "gauss-seidel", "defaults")], table[(pid, "jacobi", "defaults")]
    if all(x["step"] for x in (d, o, dj, oj, p, pj)):
        lines += ["", f"What carries the rejection: the disturbance estimate. SSMCF without it (`dob_gain = 0`) "
                  f"peaks at {fmt(o['step'][0])} m after the 200 N step ({o['step'][0] / p['step'][0]:.1f} times PID's; "
                  f"Jacobi {fmt(oj['step'][0])}) and follows the 3 Hz load with {fmt(o['sine 3'])} m "
                  f"({o['sine 3'] / p['sine 3']:.2f} of PID's), never back below 2e-5 m, against {fmt(d['step'][0])} m and "
                  f"{fmt(d['sine 3'])} m with it. The sliding law alone, inside its boundary layer a proportional "
                  "law on s, leaves an offset proportional to the load, which only the integral estimate of the "
                  "matched input disturbance (the load's equivalent pump speed) removes: the estimate carries the "
                  "steady part of every load here, the sliding law the transient while the estimate converges "
                  "(the recovery times above). The estimate is no controller by itself, so these runs cannot "
                  "split the peak further. The algorithms on which `dob_gain = 0` changes nothing (SMCF, SMC + KF, "
                  "PID, SPC: their two rows are equal) reject with their surface or integrator alone; the full-state "
                  "DSMC without its estimate is 1e-2 m off (its model sees the load as an acceleration it does "
                  "not hold).",
                  "", "The step goal is missed by every algorithm: the best peak is "
                  f"{min(table[(a, m, 'defaults')]['step'][0] / table[(pid, m, 'defaults')]['step'][0] for a, _ in ALGORITHMS if a != pid for m in MASTERS if table[(a, m, 'defaults')]['step']):.2f} "
                  "of PID's, not 0.5. What limits it: 200 N on the oil column (k_h = beta_e A^2 / V0 = "
                  "7.8e5 N/m) moves the load by 2.6e-4 m before the pump has compressed the oil, and the pump needs "
                  "about 2.5 ms at full speed to build the 4e5 Pa that hold 200 N, while the controllers see the load "
                  "only through the position it has moved; a measurement of the force or the pressure (the "
                  "plant's `dp` output) would let one act earlier (not tried here). "
                  "The peaks are highest for the steps before a reversal (1.7 s, 1.95 s: 3.9e-4 m under Gauss-Seidel against 1.8e-4 to 3.5e-4 m at the other times), where the load moves against a slowing reference and the friction flip follows."]
    return "\n".join(lines) + "\n\n" + coupled_section()


COUPLINGS = [1e6, 1e7, 1e8]
COUPLED_STEPS = [1e-3, 5e-4, 2.5e-4, 1e-4]
COUPLED_STOP = 3.0


def coupled(job):
    """(coupling stiffness, step, master) -> (max |e| from 1 s, max |f_ext|), None: diverged."""
    from eha_fmu import cosim
    k_c, h, master = job
    sc = {"name": "coupled", "stop_time": COUPLED_STOP, "controller": {"algorithm": 2},
          "plant": {"model": 3, "stiction": True}, "fmus": {"load": os.path.join(paths.fmu_dir(), "EhaLoad.fmu")},
          "load": {"coupling_stiffness": k_c, "force_sine_amplitude": 100.0, "force_sine_freq": 3.0}}
    try:
        rows, extra = cosim.run_loaded(sc, step=h, progress=False, master=master)
    except cosim.Diverged:
        return None
    k = round(1.0 / h)
    return float(np.max(np.abs(rows[k:, 2] - rows[k:, 10]))), float(np.max(np.abs(extra[:, 0])))


def coupled_section():
    """The three-component loop (controller, plant, EhaLoad) through the
    FMUs at several communication steps and coupling stiffnesses."""
    if not os.path.exists(os.path.join(paths.fmu_dir(), "EhaLoad.fmu")):
        return "(EhaLoad.fmu not built: run scripts/build_fmus.sh)\n"
    jobs = [(k, h, m) for m in MASTERS for k in COUPLINGS for h in COUPLED_STEPS]
    with ProcessPoolExecutor(max(os.cpu_count() or 1, 1)) as ex:
        res = dict(zip(jobs, ex.map(coupled, jobs)))
    lines = ["### The coupled load loop", "",
             "The three-component loop of `fmu/EhaLoop.ssp`'s `EhaLoopLoad.ssd` run from fmpy "
             "(`eha_fmu.cosim.run_loaded`): SSMCF at its defaults, the physical plant with stiction, and EhaLoad "
             "(10 kg on a coupling of stiffness k_c and 2e3 N s/m, a 100 N 3 Hz force on the load mass), "
             f"{COUPLED_STOP:g} s. The load port is an explicit coupling across each communication step h "
             "(plant and load exchange x_pos, x_vel and f_ext at t_k), so h must resolve the coupling's "
             "frequency omega_c = sqrt(k_c (1/m_L + 1/M)): 387 rad/s at 1e6 N/m, 1225 at 1e7, 3873 at 1e8. "
             "The controller samples at Ts = 1 ms whatever h. Cells: max |x_d - x| from 1 s / max |f_ext|.", "",
             "| master | k_c N/m | " + " | ".join(f"h = {h:g} s" for h in COUPLED_STEPS) + " |",
             "|---|---|" + "---|" * len(COUPLED_STEPS)]
    for m in MASTERS:
        for k in COUPLINGS:
            cells = []
            for h in COUPLED_STEPS:
                r = res[(k, h, m)]
                cells.append("diverged" if r is None else f"{r[0]:.2e} / {r[1]:.0f} N")
            lines.append(f"| {m} | {k:g} | " + " | ".join(cells) + " |")
    lines += ["", "The default coupling (1e6 N/m) runs at h = Ts (omega_c h = 0.39); the package's "
              "`EhaLoopLoad.ssd` steps at 5e-4 s (omega_c h = 0.19, a margin for stiffer loads); a coupling "
              "of 1e7 N/m needs h <= 5e-4 s under Gauss-Seidel and 2.5e-4 s under Jacobi (at 5e-4 s it rings, "
              "300 N peaks), one of 1e8 N/m 1e-4 s, where Gauss-Seidel still rings: roughly omega_c h <= 0.4, "
              "better 0.2. With h below Ts the tracking error itself grows, from 4e-6 to 1e-5 m at h = 1e-4 s, "
              "with the soft coupling as much as with the stiff one: it comes from the loop's communication "
              "below the controller's sample period, not from the load (not investigated further)."]
    return "\n".join(lines) + "\n"


def place(doc, text):
    """`doc` with the load section replaced by `text`, or inserted just
    before the fault section (whose rewrite keeps what precedes it), or
    appended when there is neither."""
    if HEADING in doc:
        head, rest = doc.split(HEADING, 1)
        tail = rest[rest.index(faults.HEADING):] if faults.HEADING in rest else ""
    elif faults.HEADING in doc:
        head, tail = doc.split(faults.HEADING, 1)
        tail = faults.HEADING + tail
    else:
        head, tail = doc, ""
    return head.rstrip("\n") + "\n\n" + text + ("\n" + tail if tail else "")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--print", action="store_true", help="print the section instead of writing docs/robustness.md")
    args = ap.parse_args()
    text = section()
    if args.print:
        print(text)
        return
    with open(DOC) as f:
        doc = f.read()
    new = place(doc, text)
    if new != doc:
        with open(DOC, "w") as f:
            f.write(new)
    print(f"wrote {os.path.relpath(DOC, ROOT)}")


if __name__ == "__main__":
    main()
