#!/usr/bin/env python3
"""The sensor-fault section of docs/robustness.md: every algorithm at its
defaults on the physical plant with stiction, periodic reference, under both
master orders, with the faults of EhaPlant's injection (dropout, freeze,
spike) at start times spread over the reference's period, before and after
the fault handling of controller_filter/supervision.rs.

"Before" is the controller without it: no screening (screen_gate = 0), no
actuator limit of its own (u_max = 1e6; the plant still clips at its pump
limit), and the loop that a missing measurement reached as NaN (through the
FMU a NaN input was refused with fmi2Error, which ended the run).

Runs the native loop (`eha run`, bit for bit the FMU loop: tests/python/
test_faults.py). Usage: eha-report faults [--print] (default: rewrite
the section at the end of docs/robustness.md).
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

ROOT = paths.root()
DOC = os.path.join(ROOT, "docs", "robustness.md")
HEADING = "## Sensor faults and actuator limits"

ALGORITHMS = [(2, "SSMCF (default)"), (4, "DSMC + EKF"), (1, "SMCF"), (3, "SMC + KF"),
              (7, "DSMC, full state"), (5, "PID"), (6, "SPC")]
MASTERS = ["gauss-seidel", "jacobi"]
# away from the reference's velocity reversals (2 s, 4 s)
STARTS = [1.2, 1.7, 2.5, 3.2, 3.7, 4.6]
# windows that contain a reversal
ACROSS = [1.97, 3.97]
FAULTS = {
    "1 mm position spike": ("spike", "pos", 1e-3),
    "0.1 m/s velocity spike": ("spike", "vel", 0.1),
    "50 ms freeze": ("freeze", None, 0.05),
    "50 ms dropout": ("dropout", None, 0.05),
    "500 ms dropout": ("dropout", None, 0.5),
}
BEFORE = ["controller.screen_gate=0.0", "controller.u_max=1e6"]
U_MAX = 314.16


def sets(kind, channel, size, t):
    if kind == "spike":
        return [f"plant.fault_spike_time={t!r}", f"plant.fault_spike_{channel}={size!r}"]
    return [f"plant.fault_{kind}_start={t!r}", f"plant.fault_{kind}_duration={size!r}"]


def run(job):
    """(algorithm, master, overrides, stop) -> (|e|, |u|, fault) arrays."""
    alg, master, overrides, stop = job
    with tempfile.TemporaryDirectory() as out:
        path = os.path.join(out, "s.toml")
        with open(path, "w") as f:
            f.write(f'name = "s"\nstop_time = {stop!r}\nmaster = "{master}"\n'
                    f"[controller]\nalgorithm = {alg}\n[plant]\nmodel = 3\nstiction = true\n")
        cmd = [paths.eha_bin(), "run", path, "--out", out] + [a for o in overrides for a in ("--set", o)]
        r = subprocess.run(cmd, capture_output=True, text=True)
        if r.returncode != 0:
            return None
        with open(os.path.join(out, "s_native.csv")) as f:
            names = f.readline().strip().split(",")
        d = np.loadtxt(os.path.join(out, "s_native.csv"), delimiter=",", skiprows=1)
    col = {n: d[:, i] for i, n in enumerate(names)}
    return (np.abs(col["x_pos"] - col["ref_pos"]), np.abs(col["u"]), col["fault"].astype(int))


def outcome(clean, faulty, start, duration):
    """Worst |e| from the fault on, worst |u|, whether `fault` was non-zero
    over the whole window (after a first sample), and whether the error is
    back to the fault-free loop's from 0.2 s after the fault."""
    if faulty is None:
        return None
    e, u, f = faulty
    # the fault acts on the samples k .. last (a spike: k alone)
    k, last = round(start * 1000), max(round((start + duration) * 1000) - 1, round(start * 1000))
    end = last + 1
    after = slice(end + 200, min(end + 1200, len(e)))
    # reported: the first sample from which `fault` stays non-zero to the
    # fault's end (None: never)
    flagged = [i for i in range(k, end) if np.all(f[i:end] != 0)]
    reported = flagged[0] - k if flagged else None
    back = bool(np.max(e[after]) <= 1.2 * np.max(clean[0][after]) + 1e-6)
    return float(np.max(e[k:end + 200])), float(np.max(u[k:])), reported, back


def fmt(x):
    return f"{x:.2e}"


def section(progress=True):
    jobs: list[tuple] = []
    keys: list[tuple] = []
    for alg, _ in ALGORITHMS:
        for m in MASTERS:
            for variant, extra in (("after", []), ("before", BEFORE)):
                keys.append((alg, m, variant, "clean", None))
                jobs.append((alg, m, extra, 6.0))
                for name, (kind, ch, size) in FAULTS.items():
                    dur = 0.0 if kind == "spike" else size
                    for t in STARTS + (ACROSS if kind != "spike" and dur < 0.1 else []):
                        keys.append((alg, m, variant, name, t))
                        jobs.append((alg, m, extra + sets(kind, ch, size, t), min(t + 1.5, 6.0)))
                keys.append((alg, m, variant, "frozen for good", 2.5))
                jobs.append((alg, m, extra + sets("freeze", None, 1e9, 2.5), 6.0))
    results: dict[tuple, Any] = {}
    with ProcessPoolExecutor(max(os.cpu_count() or 1, 1)) as ex:
        for i, (key, res) in enumerate(zip(keys, ex.map(run, jobs, chunksize=4))):
            results[key] = res
            if progress and i % 50 == 0:
                print(f"\rfault report: {100 * i / len(jobs):3.0f} %", end="", file=sys.stderr, flush=True)
    if progress:
        print("\rfault report: 100 %", file=sys.stderr)
    lines = [HEADING, "",
             "Generated by `eha-report faults` (native loop, bit for bit the FMU loop: "
             "`tests/python/test_faults.py`); every algorithm at its defaults, physical plant with stiction, "
             "periodic reference, low noise, 6 s. Faults injected by EhaPlant's `fault_*` parameters at the start "
             f"times {', '.join(map(str, STARTS))} s (no velocity reversal of the reference in the window; the "
             "reversals are at 2 s and 4 s). *max |e|* is the worst over the start times of max |x_d - x| from "
             "the fault to 0.2 s after it; *max |u|* the largest command from the fault on (pump limit 314 rad/s); "
             "*reported*: `fault` non-zero at every sample of a freeze or dropout from its first or second on "
             "(else from how many ms in, the worst start time), a spike's sample rejected; *back*: from "
             "0.2 s after the fault on, the error is within 20 % (+1e-6 m) of the fault-free loop's. *before*: "
             "the controller without screening and actuator limit (screen_gate = 0, u_max = 1e6); through the "
             "FMU a dropout could not be signalled at all (a NaN input was refused with fmi2Error).", "",
             "Goals (SSMCF at its defaults, both orders): spikes, 50 ms freezes and dropouts <= 5e-5 m, back "
             "within 0.2 s, |u| <= u_max; 500 ms dropout <= 1e-3 m; never worse than PID.", ""]
    lines += ["| algorithm | master | fault | max abs e after | max abs u after | reported | back | max abs e before | max abs u before |",
              "|---|---|---|---|---|---|---|---|---|"]
    for alg, label in ALGORITHMS:
        for m in MASTERS:
            clean = {v: results[(alg, m, v, "clean", None)] for v in ("after", "before")}
            lines.append(f"| {label} | {m} | none | {fmt(np.max(clean['after'][0][1200:]))} | "
                         f"{np.max(clean['after'][1][1200:]):.0f} | | | {fmt(np.max(clean['before'][0][1200:]))} | "
                         f"{np.max(clean['before'][1][1200:]):.0f} |")
            for name, (kind, _, size) in FAULTS.items():
                dur = 0.0 if kind == "spike" else size
                row: dict[str, Any] = {}
                for v in ("after", "before"):
                    outs = [outcome(clean[v], results[(alg, m, v, name, t)], t, dur) for t in STARTS]
                    row[v] = None if any(o is None for o in outs) else (
                        max(o[0] for o in outs), max(o[1] for o in outs),
                        None if any(o[2] is None for o in outs) else max(o[2] for o in outs),
                        all(o[3] for o in outs))
                a, b = row["after"], row["before"]
                if not a:
                    rep = ""
                elif kind == "spike":
                    rep = "rejected" if a[2] == 0 else "no"
                else:
                    rep = "no" if a[2] is None else ("yes" if a[2] <= 1 else f"from {a[2]} ms")
                lines.append(f"| {label} | {m} | {name} | {fmt(a[0]) if a else 'diverged'} | {a[1]:.0f} | {rep} | "
                             f"{'yes' if a and a[3] else 'no'} | {fmt(b[0]) if b else 'diverged'} | "
                             f"{f'{b[1]:.0f}' if b else ''} |")
            for v in ("after",):
                r = results[(alg, m, v, "frozen for good", 2.5)]
                if r is None:
                    lines.append(f"| {label} | {m} | frozen for good | diverged | | | | | |")
                    continue
                e, u, f = r
                k = 2500
                first = next((i for i in range(k, len(f)) if f[i] != 0), None)
                safe = next((i for i in range(k, len(f)) if f[i] & 64), None)
                rb = results[(alg, m, "before", "frozen for good", 2.5)]
                lines.append(f"| {label} | {m} | frozen for good | {fmt(np.max(e[k:]))} | {np.max(u[k:]):.0f} | "
                             f"{'in %d ms' % (first - k) if first is not None else 'no'}, safe state "
                             f"{'at %.2f s' % (safe / 1000) if safe is not None else 'never'} | | "
                             f"{fmt(np.max(rb[0][k:])) if rb else 'diverged'} | {f'{np.max(rb[1][k:]):.0f}' if rb else ''} |")
    lines += ["", "Notes: the position-only filters (SMCF, SMC + KF) see a freeze only as a run of repeated "
              "positions whose innovations add up, so they report it after 15-16 ms (their innovation RMS is "
              "4e-6 m against SSMCF's 1e-7 m); the full-state DSMC under Jacobi is never *back* by the 20 % "
              "criterion because its fault-free loop, chattering at up to 3.2e-4 m, is itself irregular from one "
              "reversal to the next, so any perturbation moves its later reversal errors by more than that."]
    lines += ["", "Across a velocity reversal (50 ms freeze or dropout starting at "
              f"{', '.join(map(str, ACROSS))} s, 30 ms before the reference's reversal): no measurement shows "
              "the Coulomb friction flip while the sensor is out. Unpredicted, the flip from -a3f to +a3f is a "
              "force step of 2 a3f = 92 N on M = 20 kg, 4.6 m/s2, which over the 50 ms window would move the load "
              "by 1/2 4.6 0.05^2 = 5.8e-3 m: that is the bound the physics sets for a controller that coasts on a model without "
              "friction. The controllers' models carry the flip (the reduced model's smooth tanh(lambda v) "
              "Coulomb term) and the DSMC pipelines add the reversal feedforward (friction_comp), so what remains "
              "is the difference between the model's smooth flip and the plant's stick and breakaway:", "",
              "| algorithm | master | fault | max abs e (worst of the two reversals) | fault-free |", "|---|---|---|---|---|"]
    for alg, label in ALGORITHMS:
        for m in MASTERS:
            clean = results[(alg, m, "after", "clean", None)]
            for name in ("50 ms freeze", "50 ms dropout"):
                outs = [outcome(clean, results[(alg, m, "after", name, t)], t, 0.05) for t in ACROSS]
                worst = "diverged" if any(o is None for o in outs) else fmt(max(o[0] for o in outs))
                ks = [round(t * 1000) for t in ACROSS]
                base = max(np.max(clean[0][k:k + 250]) for k in ks)
                lines.append(f"| {label} | {m} | {name} | {worst} | {fmt(base)} |")
    return "\n".join(lines) + "\n"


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
    head = doc.split(HEADING)[0].rstrip("\n")
    new = head + "\n\n" + text
    if new != doc:
        with open(DOC, "w") as f:
            f.write(new)
    print(f"wrote {os.path.relpath(DOC, ROOT)}")


if __name__ == "__main__":
    main()
