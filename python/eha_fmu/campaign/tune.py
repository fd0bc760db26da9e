#!/usr/bin/env python3
"""Robust re-choice of every algorithm's defaults (SPEC 5.2).

Objective: the worst case, over the +-20 % uncertainty box of SPEC 5.2, of
the default loop's max |e_pos| (periodic reference, "low" noise, 8 s):

* reduced plant (model 2): a3, a2, a11, a12, a13, b each independently in
  [0.8, 1.2] x the thesis value;
* physical plant (model 3) with stiction and the default pump-speed limit:
  mass, area, displacement, volume, bulk_modulus, leakage, a1f, a2f, a3f
  each independently in [0.8, 1.2] x the thesis value;

while the controller keeps the nominal reduced model, every point under
both master orders (Gauss-Seidel, controller first, and Jacobi, where the
plant applies each command one sample late: most tools), with the input
delay left to the controller's online estimate. A diverged or refused run
counts as an infinite error. The design a candidate is judged on is
seeded and fixed: every corner of the reduced box (64), a seeded sample of
the physical box's 512 corners, a seeded Latin hypercube on each box
(scipy.stats.qmc) and both nominal plants.

Score: first the median (goal 2e-5 m) and the nominal physical plant under
either order (goal 1e-5 m) as fractions of their goals (the larger, at
least 1), then the worst case as a fraction of its goal (3e-5 m). (1, below
1) meets every goal.

Search: per algorithm, a seeded Latin hypercube over that algorithm's own
parameters (log-uniform where a range spans decades), then a coordinate
refinement of the best point. After the search the chosen defaults are checked on a fresh
design (other seeds), which is what the docs report.

`venv/bin/eha-tune` (a few minutes per algorithm on 2 cores)
writes docs/metrics/robust_tuning.json and docs/robust_tuning.md;
`--quick` shrinks the designs and the search for a smoke run; `--check`
evaluates the committed defaults (and, for SSMCF, the seed's law without
the additions) on the fresh design; `--doc` writes docs/robust_tuning.md
from the JSON.
"""

import argparse
import itertools
import json
import math
import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np
from scipy.stats import qmc

from eha_fmu import paths

ROOT = Path(paths.root())

# Nominal values: the thesis set (2.3) and the thesis' physical EHA (SPEC 2.2).
REDUCED = {"a3": -71.0, "a2": 39000.0, "a11": 2100.0, "a12": 1610.0, "a13": 3.5, "b": 13.1}
PHYSICAL = {
    "mass": 20.0,
    "area": 5.051e-4,
    "displacement": 1.6925e-7,
    "volume": 6.85e-5,
    "bulk_modulus": 2.1e8,
    "leakage": 5e-13,
    "a1f": 2.1e4,
    "a2f": -1450.0,
    "a3f": 46.0,
}
BOX = 0.2

# Per algorithm: the parameters searched, (low, high, log?) each. A
# parameter has one default for every algorithm that reads it, so the
# parameters SSMCF shares (the surface q_pos, the DSMC gains, the two
# robustness additions) are searched on SSMCF, the default algorithm, and
# the others are searched only on what they alone read, with the shared ones
# at their committed defaults (re-run the search for 2 first). An empty
# space is a check of the defaults. PID and SPC keep their model-free form.
SEARCH = {
    2: {"dsmc_kc": (20.0, 3000.0, True), "beta": (1.0, 1.6, False), "q_pos": (1e6, 1e9, True),
        "dob_gain": (0.0, 1.0, False), "friction_comp": (0.0, 2.5, False)},
    1: {"smc_kc": (1.0, 19.5, False)},
    3: {},
    4: {},
    5: {"pid_kp": (2e3, 6e4, True), "pid_ki": (0.0, 2e5, False), "pid_kd": (0.0, 40.0, False)},
    6: {"spc_p_far": (2e3, 3e4, True), "spc_p_near": (1e4, 2e5, True)},
    7: {},
}
INTEGER: set[str] = set()


def plant_params(kind, scale):
    """The plant parameters of one point: kind 'reduced' or 'physical', scale a dict name -> factor."""
    if kind == "reduced":
        out: dict[str, float | bool] = {"model": 2, "param_set": 0}
        out.update({n: float(v * scale.get(n, 1.0)) for n, v in REDUCED.items()})
    else:
        out = {"model": 3, "stiction": True}
        out.update({n: float(v * scale.get(n, 1.0)) for n, v in PHYSICAL.items()})
    return out


def design(seed, n_lhs, n_phys_corners, all_reduced_corners=True):
    """A list of (kind, scale) plant points."""
    rng = np.random.default_rng(seed)
    pts: list[tuple[str, dict[str, float]]] = [("reduced", {}), ("physical", {})]
    names_r, names_p = list(REDUCED), list(PHYSICAL)
    corners_r = list(itertools.product([1 - BOX, 1 + BOX], repeat=len(names_r)))
    if not all_reduced_corners:
        corners_r = [corners_r[i] for i in rng.choice(len(corners_r), 16, replace=False)]
    pts += [("reduced", dict(zip(names_r, c))) for c in corners_r]
    n_corners_p = 2 ** len(names_p)
    for i in rng.choice(n_corners_p, n_phys_corners, replace=False):
        bits = [(int(i) >> j) & 1 for j in range(len(names_p))]
        pts.append(("physical", {n: (1 + BOX) if b else (1 - BOX) for n, b in zip(names_p, bits)}))
    for kind, names in (("reduced", names_r), ("physical", names_p)):
        if n_lhs:
            u = qmc.LatinHypercube(d=len(names), seed=seed + (0 if kind == "reduced" else 1)).random(n_lhs)
            pts += [(kind, dict(zip(names, 1 - BOX + 2 * BOX * row))) for row in u]
    return pts


MASTERS = ("gauss-seidel", "jacobi")


def toml_value(v):
    return str(v).lower() if isinstance(v, bool) else repr(v)


def batch(ctrl, chunk):
    """One `eha campaign` batch (simulation/campaign.rs): the default
    scenario with the controller overrides and each (kind, scale, master)."""
    c = ", ".join(f"{k} = {toml_value(v)}" for k, v in ctrl.items())
    lines = []
    for i, (kind, scale, master) in enumerate(chunk):
        p = ", ".join(f"{k} = {toml_value(v)}" for k, v in plant_params(kind, scale).items())
        lines += ["[[run]]", f"id = {i}", f'master = "{master}"', f"controller = {{ {c} }}", f"plant = {{ {p} }}"]
    return "\n".join(lines) + "\n"


def run_batch(ctrl, chunk):
    """max |e_pos| of each run of the chunk (inf when it diverged)."""
    p = subprocess.run([paths.eha_bin(), "campaign", "-"], input=batch(ctrl, chunk), capture_output=True, text=True)
    if p.returncode != 0:
        raise SystemExit(f"eha campaign failed: {p.stderr}")
    out = [math.inf] * len(chunk)
    for line in p.stdout.splitlines():
        o = json.loads(line)
        if o["status"] == "refused":
            raise SystemExit(f"refused: {ctrl}: {o['message']}")
        if o["status"] == "ok":
            out[o["id"]] = float(o["tracking_max_pos"])
    return out


def evaluate(ctrl, pts, pool):
    """Every point under both master orders: the errors in the order
    (point 0 Gauss-Seidel, point 0 Jacobi, point 1 ...)."""
    runs = [(k, sc, m) for k, sc in pts for m in MASTERS]
    n = max(1, len(runs) // (2 * (os.cpu_count() or 2)))
    chunks = [runs[i:i + n] for i in range(0, len(runs), n)]
    errs = [e for part in pool.map(lambda ch: run_batch(ctrl, ch), chunks) for e in part]
    return np.array(errs)


def with_orders(pts):
    """The design as `evaluate` returns its errors: each point twice."""
    return [p for p in pts for _ in MASTERS]


def stats(errs, pts):
    pts = with_orders(pts)
    out = {}
    for kind in ("reduced", "physical"):
        e = np.array([x for x, p in zip(errs, pts) if p[0] == kind])
        nominal = max(x for x, p in zip(errs, pts) if p[0] == kind and not p[1])
        finite = e[np.isfinite(e)]
        out[kind] = {
            "runs": int(e.size),
            "diverged": int(e.size - finite.size),
            "nominal": float(nominal),
            "median": float(np.median(e)),
            "p95": float(np.percentile(e, 95)) if finite.size == e.size else math.inf,
            "worst": float(e.max()),
        }
    return out


# The goals of the default loop (SPEC 5.2 / the robustness issue): worst
# case over the box, median over the box, nominal physical plant.
GOALS = {"worst": 3e-5, "median": 2e-5, "nominal_physical": 1e-5}


def score(errs, pts):
    """(floor, worst ratio): the larger of the median's and the nominal
    physical plant's goal ratios (at least 1), then the worst case as a
    fraction of its goal; compared in that order. (1, below 1): every goal met."""
    pts = with_orders(pts)
    worst = float(np.max(errs))
    median = float(np.median(errs))
    nominal = max(e for e, p in zip(errs, pts) if p[0] == "physical" and not p[1])
    # The nominal and median goals first (a worst case bought with a
    # five-fold nominal error is no robust default: measured, the plain
    # largest ratio chose nominal 3.2e-5 m for a worst case of 1.0e-4 m),
    # then the worst case as a fraction of its goal.
    floor = max(median / GOALS["median"], nominal / GOALS["nominal_physical"], 1.0)
    return (floor, worst / GOALS["worst"])


def candidate(base, space, row):
    c = dict(base)
    for (name, (lo, hi, log)), x in zip(space.items(), row):
        if log:
            c[name] = float(math.exp(math.log(lo) + x * (math.log(hi) - math.log(lo))))
        else:
            c[name] = float(lo + x * (hi - lo))
    return c


def consistent(c):
    """Keep the DSMC inequality Kc >= Sigma + 2 eps of E(26) with the layer: Sigma = Kc - 2 eps."""
    if "dsmc_kc" in c:
        c["phi_sigma"] = c["dsmc_kc"] - 2.0 * c.get("phi_eps", 2.0)
    return c


def search(alg, pts, pool, n_lhs, rounds, log):
    space = SEARCH[alg]
    base = {"algorithm": alg}
    if not space:
        return base, score(evaluate(base, pts, pool), pts)
    best: dict[str, float] = {}
    best_s = (math.inf, math.inf)
    rows = qmc.LatinHypercube(d=len(space), seed=100 + alg).random(n_lhs)
    for row in rows:
        c = consistent(candidate(base, space, row))
        s = score(evaluate(c, pts, pool), pts)
        log(f"  alg {alg} {c} -> floor {s[0]:.3g} worst ratio {s[1]:.3g}")
        if s < best_s:
            best, best_s = c, s
    # Coordinate refinement: each parameter x {0.7, 1.4} (or +-step), `rounds` times.
    for _ in range(rounds):
        improved = False
        for name, (lo, hi, _logr) in space.items():
            if lo == hi:
                continue
            for f in (0.5, 0.7, 1.4, 2.0):
                c = dict(best)
                v = c[name] * f if c[name] != 0 else (hi - lo) * 0.1
                c[name] = float(min(max(v, lo), hi))
                c = consistent(c)
                s = score(evaluate(c, pts, pool), pts)
                log(f"  alg {alg} refine {name}={c[name]:.4g} -> floor {s[0]:.3g} worst ratio {s[1]:.3g}")
                if s < best_s:
                    best, best_s, improved = c, s, True
        if not improved:
            break
    return best, best_s


# The defaults before the robust re-choice (the seed's law, no additions).
BEFORE = {"algorithm": 2, "dsmc_kc": 20.0, "phi_sigma": 16.0, "beta": 1.0, "q_pos": 1e8,
          "dob_gain": 0.0, "friction_comp": 0.0}


def write(result, path):
    old = json.loads(Path(path).read_text()) if Path(path).exists() else {}
    old.update({k: v for k, v in result.items() if k not in ("algorithms", "check") and v is not None})
    old.setdefault("algorithms", {}).update(result.get("algorithms", {}))
    if "check" in result:
        old["check"] = result["check"]
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    Path(path).write_text(json.dumps(old, indent=1, sort_keys=True) + "\n")
    print(f"wrote {path}", flush=True)


NAMES = {1: "SMCF (SMC + VSF)", 2: "SSMCF (DSMC + SVSF)", 3: "SMC + KF", 4: "DSMC + EKF",
         5: "PID", 6: "SPC", 7: "DSMC, measured full state"}


def fmt(v):
    if isinstance(v, float):
        return "inf" if math.isinf(v) else f"{v:.3g}"
    return str(v)


def committed_defaults():
    """Start values of the controller's parameters, from the generated modelDescription."""
    import xml.etree.ElementTree as ET
    root = ET.parse(ROOT / "modelDescription" / "EhaController.xml").getroot()
    return {sv.get("name"): sv[0].get("start") for sv in root.iter("ScalarVariable") if sv[0].get("start") is not None}


def doc(path_json, path_md):
    """docs/robust_tuning.md from the JSON the search and the check wrote."""
    r = json.loads(Path(path_json).read_text())
    chk = r.get("check", {})
    out = ["# Robust defaults", "",
           "Generated by `eha-tune --doc` from `docs/metrics/robust_tuning.json`",
           "(the search: `eha-tune`; the check of the committed defaults:",
           "`eha-tune --check`). Do not edit by hand.", "",
           "**Objective.** The default loop (periodic reference, \"low\" noise, 8 s) with the controller's",
           "nominal reduced model inside, on the +-20 % box of SPEC 5.2: the reduced plant with",
           "a3, a2, a11, a12, a13, b each independently in [0.8, 1.2] x nominal, and the physical plant",
           "with stiction and the 3000 rpm pump limit with mass, area, displacement, volume,",
           "bulk_modulus, leakage, a1f, a2f, a3f each independently in [0.8, 1.2] x nominal. Per run the",
           "max |e_pos|; a diverged run counts as infinite. Score: "
           "first max(median / 2e-5 m, nominal physical / 1e-5 m, 1), then worst / 3e-5 m.",
           "Every point runs under both master orders (Gauss-Seidel and Jacobi), the input delay left",
           "to the controller's online estimate (`input_delay = -1`).", "",
           f"**Search.** Per algorithm a seeded Latin hypercube (scipy.stats.qmc) over its own parameters,"
           f" then a coordinate refinement, each candidate judged on a fixed tuning design of"
           f" {r.get('tune_design_runs', '?')} runs (both nominal plants, sampled corners of both boxes, a"
           f" Latin hypercube on each). The committed defaults are checked on designs with other seeds:"
           f" SSMCF, the seed's law and PID on {r.get('check_design_runs', '?')} runs (every corner of both"
           " boxes, 64 reduced and 512 physical, 24 Latin-hypercube points per box, both nominal plants),"
           f" the other algorithms on the smaller fresh design of the search ({r.get('fresh_design_runs', '?')} runs:"
           " all 64 reduced corners, 24 physical corners, 24 Latin-hypercube points per box).", ""]
    starts = committed_defaults()
    out += ["The committed defaults are the search's result rounded to two or three digits (read here",
            "from `modelDescription/EhaController.xml`); where they differ otherwise, the comment at",
            "`ControllerConfig::default` says why. A score below 1 meets every goal on the tuning design.", "",
            "| algorithm | searched (range) | search result | committed default | tuning score |",
            "|---|---|---|---|---|"]
    for a, e in sorted(r.get("algorithms", {}).items()):
        space = ", ".join(f"{k} [{fmt(float(v[0]))}, {fmt(float(v[1]))}]" for k, v in e["search_space"].items()) or "(check only)"
        chosen = ", ".join(f"{k} = {fmt(v)}" for k, v in e["chosen"].items() if k != "algorithm") or "-"
        committed = ", ".join(f"{k} = {starts.get(k, '?')}" for k in e["chosen"] if k != "algorithm") or "-"
        score = fmt(e["tuning_score"][0]) if "tuning_score" in e else "not recorded"
        out.append(f"| {a} {NAMES[int(a)]} | {space} | {chosen} | {committed} | {score} |")
    if chk:
        out += ["", "## The committed defaults, checked", "",
                "max |e_pos| in m over each box (diverged runs in the last column).", "",
                "| algorithm | design | plant | nominal | median | 95th pct | worst | diverged |",
                "|---|---|---|---|---|---|---|---|"]
        for key in sorted(k for k in chk if k not in ("design", "fresh_design")):
            label = NAMES[int(key[0])] + (" before (seed law, no additions)" if key.endswith("before") else "")
            for plant in ("reduced", "physical"):
                st = chk[key]["stats"][plant]
                out.append(f"| {label} | {chk[key].get('design', '')} | {plant} | {fmt(st['nominal'])} | {fmt(st['median'])} | "
                           f"{fmt(st['p95'])} | {fmt(st['worst'])} | {st['diverged']} / {st['runs']} |")
        if "2" in chk:
            st = chk["2"]["stats"]
            goals = [
                ("physical plant, nominal, both orders <= 1e-5 m", st["physical"]["nominal"], 1e-5),
                ("reduced plant, worst over the box, both orders <= 3e-5 m", st["reduced"]["worst"], 3e-5),
                ("physical plant, worst over the box, both orders <= 3e-5 m", st["physical"]["worst"], 3e-5),
                ("reduced plant, median <= 2e-5 m", st["reduced"]["median"], 2e-5),
                ("physical plant, median <= 2e-5 m", st["physical"]["median"], 2e-5),
            ]
            out += ["", "## Goals of the default SSMCF loop", "", "| goal | obtained | met |", "|---|---|---|"]
            out += [f"| {g} | {fmt(v)} | {'yes' if v <= lim else 'no'} |" for g, v, lim in goals]
            div = st["reduced"]["diverged"] + st["physical"]["diverged"]
            out.append(f"| no divergence anywhere in the box | {div} diverged | {'yes' if div == 0 else 'no'} |")
            if "5" in chk:
                e2, e5 = np.array(chk["2"]["errors"]), np.array(chk["5"]["errors"])
                worse = int(np.sum(e2 >= e5))
                ratio = float(np.max(e2 / e5))
                out.append(f"| never worse than the PID baseline at any sampled point | {worse} points worse; "
                           f"largest SSMCF / PID ratio {fmt(ratio)} | {'yes' if worse == 0 else 'no'} |")
    Path(path_md).write_text("\n".join(out) + "\n")
    print(f"wrote {path_md}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--algorithms", default="1,2,3,4,5,6,7")
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 2)
    ap.add_argument("--check", action="store_true", help="only evaluate the current defaults on the fresh design")
    ap.add_argument("--json", default=str(ROOT / "docs" / "metrics" / "robust_tuning.json"))
    ap.add_argument("--doc", action="store_true", help="only write docs/robust_tuning.md from the JSON")
    args = ap.parse_args()
    if args.doc:
        doc(args.json, ROOT / "docs" / "robust_tuning.md")
        return
    try:
        paths.eha_bin()
    except paths.SetupError as e:
        sys.exit(str(e))
    algs = [int(a) for a in args.algorithms.split(",")]
    if args.quick:
        tune_pts = design(seed=1, n_lhs=4, n_phys_corners=8, all_reduced_corners=False)
        fresh_pts = design(seed=2, n_lhs=8, n_phys_corners=8, all_reduced_corners=False)
        n_lhs, rounds = 3, 1
    else:
        tune_pts = design(seed=1, n_lhs=16, n_phys_corners=48, all_reduced_corners=False)
        fresh_pts = design(seed=2, n_lhs=24, n_phys_corners=24)
        n_lhs, rounds = 40, 2
    # The committed defaults of SSMCF (the goals) and of the PID baseline it
    # is compared with point by point: every corner of both boxes and a
    # fresh Latin hypercube (other seeds than the search's).
    full_pts = fresh_pts if args.quick else design(seed=2, n_lhs=24, n_phys_corners=2 ** len(PHYSICAL))
    log = lambda m: print(m, flush=True)
    result: dict[str, Any] = {
        "objective": "minimise (max(median / 2e-5, nominal physical / 1e-5, 1), worst / 3e-5) of max |e_pos| (m) over the design under both master orders, lexicographically; diverged = inf",
        "box": BOX,
        "tune_design_runs": len(tune_pts),
        "fresh_design_runs": len(fresh_pts),
        "check_design_runs": len(full_pts) if args.check else None,
        "algorithms": {},
    }
    with ThreadPoolExecutor(args.workers) as pool:
        if args.check:
            result.setdefault("check", {})
            result["check"]["design"] = [[k, sc] for k, sc in full_pts]
            result["check"]["fresh_design"] = [[k, sc] for k, sc in fresh_pts]
            runs: dict[str, dict[str, float]] = {f"{alg}": {"algorithm": alg} for alg in algs}
            runs["2_before"] = dict(BEFORE)
            for key, ctrl in runs.items():
                pts = full_pts if key in ("2", "5", "2_before") else fresh_pts
                errs = evaluate(ctrl, pts, pool)
                result["check"][key] = {"controller": ctrl, "errors": [float(e) for e in errs],
                                        "design": "full" if pts is full_pts else "fresh",
                                        "stats": stats(errs, pts)}
                log(f"check {key}: {json.dumps(result['check'][key]['stats'])}")
                write(result, args.json)
            return
        for alg in algs:
            chosen, s = search(alg, tune_pts, pool, n_lhs, rounds, log)
            log(f"alg {alg}: chosen {chosen}, floor {s[0]:.3g}, worst ratio {s[1]:.3g}")
            entry = {
                "search_space": {k: list(v) for k, v in SEARCH[alg].items()},
                "chosen": chosen,
                "tuning_score": list(s),
                "fresh_chosen": stats(evaluate(chosen, fresh_pts, pool), fresh_pts),
            }
            result["algorithms"][str(alg)] = entry
            log(json.dumps(entry, indent=1))
            # Written after every algorithm: a run of a few algorithms
            # updates their entries and keeps the others.
            write(result, args.json)


if __name__ == "__main__":
    main()
