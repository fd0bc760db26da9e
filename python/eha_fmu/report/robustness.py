#!/usr/bin/env python3
"""docs/robustness.md: how the controllers hold up over the uncertainty set
of SPEC 5.2, from campaigns run here on the native engine (dask LocalCluster,
or --scheduler).

    venv/bin/eha-report robustness [--scheduler tcp://HOST:PORT] [--workers N]
        [--before controller.dsmc_kc=20 ...] [--after ...]

Campaigns (scenarios/campaigns/): reduced_box, physical_box (the two boxes of
SPEC 5.2), heat_b_a2, heat_b_a3f (grids), physical_sensitivity (a Saltelli
design for SALib's Sobol indices), plus the baselines of B Table 1 on the
physical plant. Writes docs/robustness.md, docs/figures/robustness_*.png,
docs/metrics/robustness_*.csv; the Parquet results stay in out/robustness/.
Every number in the document comes from these runs.
"""
import argparse
import os
import subprocess
import tempfile

import numpy as np
import pandas as pd
import pyarrow.parquet as pq

from eha_fmu import paths
from eha_fmu.campaign.run import client_for, run_campaign
from eha_fmu.campaign.spec import ALGORITHMS, Campaign

ROOT = paths.root()
CAMPAIGNS = os.path.join(ROOT, "scenarios", "campaigns")
DOC = os.path.join(ROOT, "docs", "robustness.md")
FIG = os.path.join(ROOT, "docs", "figures")
MET = os.path.join(ROOT, "docs", "metrics")
NAMES = {v: k for k, v in ALGORITHMS.items()}
LABEL = {"ssmcf": "SSMCF (default)", "dsmc_ekf": "DSMC + EKF", "smcf": "SMCF", "smc_kf": "SMC + KF",
         "dsmc_full_state": "DSMC, full state", "pid": "PID", "spc": "SPC"}
ALL = ["ssmcf", "dsmc_ekf", "smcf", "smc_kf", "dsmc_full_state", "pid", "spc"]
MASTERS = ["gauss-seidel", "jacobi"]
# The reversal transient's "before" and "after" (scenario overrides): the
# seed's SSMCF (E's gains, Q = diag(1e8, 1, 1), beta = 1, neither the
# disturbance estimate nor the friction feedforward) against the defaults.
BEFORE = ["controller.q_pos=1e8", "controller.beta=1", "controller.dsmc_kc=20",
          "controller.phi_sigma=16", "controller.dob_gain=0", "controller.friction_comp=0"]
AFTER: list[str] = []
# Part 3's goals for the default SSMCF loop (periodic reference, low noise).
GOAL_NOMINAL_PHYSICAL = 1e-5
GOAL_WORST = 3e-5
GOAL_MEDIAN = 2e-5
GOAL_UNTUNED_REFERENCE = 5e-5
GOAL_TS = 3e-5
# B Table 1, experiment column (max position error, m)
B_TABLE1 = [("SPC", "spc", 3.5e-4, "nominal"), ("SMC", "dsmc_ekf", 3e-4, "nominal"),
            ("SMC, 20 % parameter error", "dsmc_ekf", 4e-4, "worst")]


def results(name, client, out, campaign_path=None, resume=False):
    c = Campaign(campaign_path or os.path.join(CAMPAIGNS, f"{name}.toml"))
    s = run_campaign(c, os.path.join(out, name), engine="native", client=client, progress=True, restart=not resume)
    t = pq.read_table(s["path"]).to_pandas()
    if "controller.algorithm" in t:
        t["alg"] = t["controller.algorithm"].map(NAMES)
    else:
        t["alg"] = NAMES[c.core["controller"]["algorithm"]["value"]]
    return c, t


def err(t):
    """max |e_pos| per run; a run that did not finish counts as infinite."""
    return np.where(t.status == "ok", t.tracking_max_pos.astype(float), np.inf)


def stats(t, lost_at=np.inf):
    e = err(t)
    nominal = e[t.point.to_numpy() == 0][0] if (t.point == 0).any() else np.nan
    return {"runs": len(t), "not ok": int((t.status != "ok").sum()), "lost": int((e >= lost_at).sum()),
            "nominal": nominal,
            "median": float(np.median(e)), "p95": float(np.percentile(e, 95)), "worst": float(np.max(e))}


def g(x):
    return "diverged" if np.isinf(x) else ("—" if np.isnan(x) else f"{x:.2e}")


def heat(t, xkey, ykey, title, path, xlabel, ylabel, nominal):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import LogNorm
    algs = list(dict.fromkeys(t.alg))
    fig, axes = plt.subplots(1, len(algs), figsize=(4.2 * len(algs), 3.8), squeeze=False)
    for ax, a in zip(axes[0], algs):
        d = t[t.alg == a].copy()
        d["e"] = err(d)
        xs, ys = sorted(d[xkey].unique()), sorted(d[ykey].unique())
        z = np.full((len(ys), len(xs)), np.nan)
        for _, r in d.iterrows():
            z[ys.index(r[ykey]), xs.index(r[xkey])] = r["e"] if np.isfinite(r["e"]) else np.nan
        fx = [x / nominal[xkey] for x in xs]
        fy = [y / nominal[ykey] for y in ys]
        im = ax.pcolormesh(fx, fy, z, norm=LogNorm(vmin=max(np.nanmin(z), 1e-7), vmax=np.nanmax(z)), shading="nearest")
        if np.isnan(z).any():
            ax.contourf(fx, fy, np.isnan(z), levels=[0.5, 1.5], colors="none", hatches=["xx"])
        ax.set_title(LABEL.get(a, a), fontsize=10)
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        fig.colorbar(im, ax=ax, label="max |e_pos| (m)")
    fig.suptitle(title + " (hatched: diverged)", fontsize=11)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def transient(overrides_sets, labels, path, tmp):
    """The physical plant with stiction, default SSMCF loop, before / after: error around reversals."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    traces = []
    for i, ov in enumerate(overrides_sets):
        out = os.path.join(tmp, f"tr{i}")
        cmd = [paths.eha_bin(), "run", os.path.join(ROOT, "scenarios", "default.toml"), "--out", out,
               "--set", "plant.model=3", "--set", "plant.stiction=true"]
        for kv in ov:
            cmd += ["--set", kv]
        subprocess.run(cmd, check=True, capture_output=True)
        traces.append(pd.read_csv(os.path.join(out, "default_native.csv")))
    t = traces[0].time.to_numpy()
    rv = traces[0].ref_vel.to_numpy()
    crossings = np.nonzero(np.sign(rv[1:]) != np.sign(rv[:-1]))[0]
    rev = [k for k in crossings if rv[k] != 0 or rv[k + 1] != 0]
    k0 = rev[len(rev) // 2] if rev else len(t) // 2
    w = slice(max(k0 - 150, 0), min(k0 + 350, len(t)))
    fig, ax = plt.subplots(1, 2, figsize=(13, 4))
    rows = []
    for tr, lab in zip(traces, labels):
        e = (tr.ref_pos - tr.x_pos).to_numpy()
        ax[0].plot(t, e, lw=0.7, label=lab)
        ax[1].plot(t[w], e[w], lw=1.0, label=lab)
        rows.append((lab, float(np.max(np.abs(e))), float(np.max(np.abs(e[w])))))
    for a in ax:
        a.set_xlabel("time (s)")
        a.set_ylabel("x_d - x (m)")
        a.legend(fontsize=8)
    ax[1].axvline(t[k0 + 1], color="k", ls=":", lw=0.8)
    ax[0].set_title("tracking error, physical plant with stiction")
    ax[1].set_title(f"around the reversal at t = {t[k0 + 1]:.3f} s (dotted)")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return rows, t[k0 + 1]


def nominal_campaign(tmp, name, algs, fixed_plant, base=None, masters=None, fixed_controller=None, stop_time=None):
    p = os.path.join(tmp, f"{name}.toml")
    base = base or os.path.join(ROOT, "scenarios", "default.toml")
    with open(p, "w") as f:
        f.write(f'name = "{name}"\nbase = "{base}"\n'
                + (f"stop_time = {stop_time!r}\n" if stop_time else "")
                + f'algorithms = {algs!r}\n'.replace("'", '"')
                + ('reference = "periodic"\n' if base.endswith("default.toml") else "")
                + (f"master = {masters!r}\n".replace("'", '"') if masters else "")
                + f"[fixed]\nplant = {fixed_plant}\n"
                + (f"controller = {fixed_controller}\n" if fixed_controller else "")
                + '[design]\nplan = "nominal"\n')
    return p


def reference_description(name):
    import tomllib
    with open(os.path.join(ROOT, "scenarios", "references", f"{name}.toml"), "rb") as f:
        return tomllib.load(f)["description"]


def by_master(t, alg):
    """{master: error of the nominal run} of a nominal campaign."""
    d = t[t.alg == alg]
    return {m: err(d[d.master == m].reset_index())[0] for m in MASTERS if (d.master == m).any()}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scheduler")
    ap.add_argument("--workers", type=int)
    ap.add_argument("--out", default=os.path.join(ROOT, "out", "robustness"))
    ap.add_argument("--resume", action="store_true",
                    help="keep finished batches in OUT (same campaign and binary) instead of running everything")
    ap.add_argument("--before", action="append", help="override of the 'before' transient (repeatable)")
    ap.add_argument("--after", action="append", help="override of the 'after' transient (repeatable)")
    a = ap.parse_args()
    before, after = a.before or BEFORE, a.after or AFTER
    os.makedirs(FIG, exist_ok=True)
    os.makedirs(MET, exist_ok=True)
    # A finished run whose error reaches the reference's amplitude has lost
    # the trajectory: counted as diverged for the goals (a bounded pump
    # cannot run away to infinity, so the loop's instability shows as this).
    from eha_fmu.campaign.spec import describe
    lost_at = describe(os.path.join(ROOT, "scenarios", "default.toml"))["controller"]["ref_amplitude"]["effective"]
    client, cluster = client_for(a.scheduler, a.workers)
    tmp = tempfile.mkdtemp(prefix="robustness-")
    try:
        red_c, red = results("reduced_box", client, a.out, resume=a.resume)
        phy_c, phy = results("physical_box", client, a.out, resume=a.resume)
        _, h2 = results("heat_b_a2", client, a.out, resume=a.resume)
        h3c, h3 = results("heat_b_a3f", client, a.out, resume=a.resume)
        sens_c, sens = results("physical_sensitivity", client, a.out, resume=a.resume)
        _, base = results("b_table1", client, a.out, nominal_campaign(tmp, "b_table1", ["spc", "dsmc_ekf", "ssmcf"],
                                                                    "{ model = 3, stiction = true }"), a.resume)
        plants = {"linear (model 1)": "{ model = 1 }", "reduced (model 2)": "{ model = 2 }",
                  "physical + stiction (model 3)": "{ model = 3, stiction = true }"}
        nominal = {pl: results(f"nominal_{i}", client, a.out, nominal_campaign(tmp, f"nominal_{i}", ALL, fp, masters=MASTERS),
                               a.resume)[1] for i, (pl, fp) in enumerate(plants.items())}
        nolimit = results("nominal_no_pump_limit", client, a.out,
                          nominal_campaign(tmp, "nominal_no_pump_limit", ALL, "{ model = 1, u_max = 1e12 }", masters=MASTERS),
                          a.resume)[1]
        delay0 = results("nominal_delay0", client, a.out,
                         nominal_campaign(tmp, "nominal_delay0", ALL[:5], "{ model = 3, stiction = true }", masters=MASTERS,
                                          fixed_controller="{ input_delay = 0 }"), a.resume)[1]
        refs = {}
        for r in ("multisine", "moves"):
            path = os.path.join(ROOT, "scenarios", "references", f"{r}.toml")
            refs[r] = results(f"reference_{r}", client, a.out,
                              nominal_campaign(tmp, f"reference_{r}", ALL, "{ model = 3, stiction = true }", base=path,
                                               masters=MASTERS), a.resume)[1]
        ts_runs = {}
        for ts in (0.5e-3, 1e-3, 2e-3):
            ts_runs[ts] = results(f"ts_{ts * 1e3:g}ms", client, a.out,
                                  nominal_campaign(tmp, f"ts_{ts * 1e3:g}ms", ALL, f"{{ model = 3, stiction = true, Ts = {ts!r} }}",
                                                   masters=MASTERS, fixed_controller=f"{{ Ts = {ts!r} }}"), a.resume)[1]
        nworkers = len(client.scheduler_info()["workers"])
    finally:
        client.close()
        if cluster is not None:
            cluster.close()

    lines = ["# Robustness over the uncertainty set (generated)", "",
             "Generated by `eha-report robustness` from native campaigns on dask "
             f"({nworkers} workers); do not edit by hand. Campaign files: `scenarios/campaigns/`; "
             "the metric is the max position tracking error max |x_d - x| of the 8 s run at \"low\" "
             "noise, every controller at its defaults and keeping its nominal internal model (SPEC 5.2). A run "
             "that diverged or was refused counts as infinite (\"diverged\").", ""]
    # 1. the boxes
    lines += ["## Max |e_pos| over the boxes of SPEC 5.2", "",
              f"* reduced plant (model 2): {red_c.description}",
              f"* physical plant (model 3, stiction): {phy_c.description}", "",
              "Every point runs under both master orders: Gauss-Seidel (controller first, the seed's loop) and "
              "Jacobi (every FMU steps from the previous communication point's values, so the plant applies each "
              "command one sample late: OMSimulator, fmpy's SSP runner and container FMU). The controllers are at "
              "their defaults, so the input delay is estimated online (`input_delay = -1`).", "",
              "| plant | algorithm | master | runs | not ok | lost | nominal m | median m | 95th pct m | worst m |",
              "|---|---|---|---|---|---|---|---|---|---|"]
    summary = []
    for plant, t in (("reduced", red), ("physical + stiction", phy)):
        for alg in dict.fromkeys(t.alg):
            for m in MASTERS:
                s = stats(t[(t.alg == alg) & (t.master == m)], lost_at)
                summary.append({"plant": plant, "algorithm": alg, "master": m, **s})
                lines.append(f"| {plant} | {LABEL.get(alg, alg)} | {m} | {s['runs']} | {s['not ok']} | {s['lost']} | "
                             f"{g(s['nominal'])} | {g(s['median'])} | {g(s['p95'])} | {g(s['worst'])} |")
    pd.DataFrame(summary).to_csv(os.path.join(MET, "robustness_summary.csv"), index=False)
    # worst points
    lines += ["", "Worst sampled point of each box for the default SSMCF:", ""]
    for plant, t, c in (("reduced", red, red_c), ("physical + stiction", phy, phy_c)):
        for m in MASTERS:
            d = t[(t.alg == "ssmcf") & (t.master == m)].copy()
            d["e"] = err(d)
            r = d.sort_values("e").iloc[-1]
            where = ", ".join(f"{p.name} x {r[p.key] / p.nominal:.3f}" for p in c.params)
            lines.append(f"* {plant}, {m}: {g(r['e'])} at {where} (run {int(r.run_id)}, status {r.status})")
    # 1b. every algorithm on every nominal plant model, both orders
    pid = {pl: by_master(t, "pid") for pl, t in nominal.items()}
    lines += ["", "## Every algorithm at its defaults on the three nominal plant models", "",
              "max |e_pos| in m, periodic reference, low noise, under Gauss-Seidel / Jacobi. The model-based "
              "algorithms are compared with PID in the same setting (bold: worse than PID).", "",
              "| algorithm | " + " | ".join(nominal) + " | linear, no pump limit |", "|---|" + "---|" * (len(nominal) + 1)]
    for alg in ALL:
        cells = []
        for pl, t in nominal.items():
            e = by_master(t, alg)
            cells.append(" / ".join((f"**{g(e[m])}**" if alg not in ("pid", "spc") and e[m] > pid[pl][m] else g(e[m]))
                                    for m in MASTERS))
        nl = by_master(nolimit, alg)
        cells.append(" / ".join(g(nl[m]) for m in MASTERS))
        lines.append(f"| {LABEL[alg]} | " + " | ".join(cells) + " |")
    d0 = {alg: by_master(delay0, alg) for alg in ALL[:5]}
    nph = nominal["physical + stiction (model 3)"]
    lines += ["", "What the delay compensation (`crates/eha-core/src/controller_filter/delay.rs`) does on the nominal physical plant: "
              "max |e_pos| in m, Gauss-Seidel / Jacobi, with the controller told there is no delay "
              "(`input_delay = 0`, the previous release) and at its defaults (the delay estimated online).", "",
              "| algorithm | input_delay = 0 | defaults (estimated) |", "|---|---|---|"]
    for alg in ALL[:5]:
        e = by_master(nph, alg)
        lines.append(f"| {LABEL[alg]} | {' / '.join(g(d0[alg][m]) for m in MASTERS)} | {' / '.join(g(e[m]) for m in MASTERS)} |")
    # 1c. references the defaults were not tuned on, and sample periods
    lines += ["", "## References and sample periods the defaults were not tuned on", "",
              "The defaults were tuned on the internal periodic reference at Ts = 1 ms. Here the physical plant with "
              "stiction, nominal, tracks an external reference fed through `xd_*` (`scenarios/references/`: "
              + "; ".join(f"{r}: {reference_description(r)}" for r in refs)
              + "), and the periodic reference at other sample periods (controller and "
              "plant Ts). max |e_pos| in m, Gauss-Seidel / Jacobi.", "",
              "| algorithm | " + " | ".join(f"{r} reference" for r in refs) + " | "
              + " | ".join(f"Ts = {ts * 1e3:g} ms" for ts in ts_runs) + " |",
              "|---|" + "---|" * (len(refs) + len(ts_runs))]
    for alg in ALL:
        cells = [" / ".join(g(by_master(t, alg)[m]) for m in MASTERS) for t in refs.values()]
        cells += [" / ".join(g(by_master(t, alg)[m]) for m in MASTERS) for t in ts_runs.values()]
        lines.append(f"| {LABEL[alg]} | " + " | ".join(cells) + " |")
    # 2. heat maps
    nom2 = {"plant.b": 13.1, "plant.a2": 39000.0}
    heat(h2, "plant.b", "plant.a2", "Reduced plant: max |e_pos| over b and a2",
         os.path.join(FIG, "robustness_heat_b_a2.png"), "b / nominal", "a2 / nominal", nom2)
    nom3 = {p.key: p.nominal for p in h3c.params}
    heat(h3, "plant.displacement", "plant.a3f", "Physical plant with stiction: max |e_pos| over the pump gain and a3f",
         os.path.join(FIG, "robustness_heat_b_a3f.png"), "b / nominal (displacement Dp / nominal)", "a3f / nominal", nom3)
    lines += ["", "## Heat maps", "",
              "Each algorithm on a 9 x 9 grid, the other parameters nominal (campaigns heat_b_a2, heat_b_a3f). "
              "On the physical plant the pump gain b = A Dp beta_e / (M V0) (SPEC 2.2) is varied through the "
              "displacement Dp, to which it is proportional.", "",
              "![max error over b and a2](figures/robustness_heat_b_a2.png)", "",
              "![max error over b and a3f](figures/robustness_heat_b_a3f.png)", ""]
    for name, t in (("heat_b_a2", h2), ("heat_b_a3f", h3)):
        out = t[["alg", *[c for c in t.columns if c.startswith("plant.")], "status", "tracking_max_pos"]]
        out.to_csv(os.path.join(MET, f"robustness_{name}.csv"), index=False)
    # 3. the reversal transient
    rows, t_rev = transient([before, after], ["before", "after"],
                            os.path.join(FIG, "robustness_reversal.png"), tmp)
    lines += ["## The reversal transient on the physical plant", "",
              "The default SSMCF loop on the physical plant with stiction, before and after the change "
              f"(`--before {' '.join(before)}`, `--after {' '.join(after) or '(none: the defaults)'}`: scenario overrides, set on the "
              "command line of this script). At a velocity reversal the Coulomb force flips by 2 a3f (SPEC 5.2).", "",
              "![reversal](figures/robustness_reversal.png)", "",
              "| configuration | max abs e_pos over 8 s, m | max abs e_pos around the reversal, m |", "|---|---|---|"]
    lines += [f"| {lab} | {e:.2e} | {ew:.2e} |" for lab, e, ew in rows]
    # 4. sensitivity
    from SALib.analyze import sobol
    # on log10 of the error: it spans decades between stable and unstable
    # corners, and the variance of the raw error is the few largest runs'
    y = np.log10(err(sens.sort_values("run_id")))
    finite = np.isfinite(y)
    lines += ["", "## Sensitivity ranking", "",
              f"Variance-based Sobol indices (SALib, Saltelli design of {len(y)} runs, campaign "
              "physical_sensitivity) of log10 of the default SSMCF loop's max |e_pos| on the physical plant with stiction, "
              "each physical parameter in [0.8, 1.2] x nominal. S1: first-order index, ST: total index "
              "(with SALib's 95 % confidence half-widths; with this design size, read the ranking, not the digits).", ""]
    if finite.all():
        si = sobol.analyze(sens_c.salib_problem(), y, calc_second_order=False, seed=1)
        order = np.argsort(-si["ST"])
        lines += ["| rank | parameter | ST | ST conf | S1 | S1 conf |", "|---|---|---|---|---|---|"]
        rows = []
        for rank, j in enumerate(order, 1):
            name = sens_c.params[j].key
            rows.append({"parameter": name, "ST": si["ST"][j], "ST_conf": si["ST_conf"][j], "S1": si["S1"][j],
                         "S1_conf": si["S1_conf"][j]})
            lines.append(f"| {rank} | `{name}` | {si['ST'][j]:.3f} | {si['ST_conf'][j]:.3f} | {si['S1'][j]:.3f} | "
                         f"{si['S1_conf'][j]:.3f} |")
        pd.DataFrame(rows).to_csv(os.path.join(MET, "robustness_sensitivity.csv"), index=False)
    else:
        lines.append(f"{int((~finite).sum())} of {len(y)} runs did not finish: the indices are undefined. "
                     "The runs are in out/robustness/physical_sensitivity/results.parquet.")
    # 5. B Table 1
    lines += ["", "## B Table 1's experiment next to the physical plant", "",
              "B Table 1 reports max position errors measured on the EHA rig; beside them the same controllers "
              "here on the physical plant with stiction (nominal, and the worst over the physical box). SMC in B is "
              "Misawa's DSMC with an estimator: here algorithm 4 (DSMC + EKF).", "",
              "| B Table 1 (experiment) | m | here | m |", "|---|---|---|---|"]
    b = base.set_index("alg")
    for label, alg, val, kind in B_TABLE1:
        if kind == "nominal":
            here = err(b.loc[[alg]].reset_index())[0]
            what = f"{LABEL[alg]}, physical plant nominal"
        else:
            here = stats(phy[phy.alg == alg])["worst"]
            what = f"{LABEL[alg]}, worst over the physical box"
        lines.append(f"| {label} | {val:.1e} | {what} | {g(here)} |")
    lines.append(f"| — | — | SSMCF (default), physical plant nominal | {g(err(b.loc[['ssmcf']].reset_index())[0])} |")
    # 6. goals
    def st(t, alg):
        return stats(t[t.alg == alg])
    goals = []
    for m in MASTERS:
        rm, pm = red[red.master == m], phy[phy.master == m]
        rs, ps = st(rm, "ssmcf"), st(pm, "ssmcf")
        nominal_phys = by_master(nph, "ssmcf")[m]
        worse = []
        for plant, t in (("reduced", rm), ("physical", pm)):
            s_ = t[t.alg == "ssmcf"].set_index("point")
            p_ = t[t.alg == "pid"].set_index("point")
            es, ep = pd.Series(err(s_.reset_index()), index=s_.index), pd.Series(err(p_.reset_index()), index=p_.index)
            worse.append((plant, int((es > ep).sum()), len(es)))
        div = sum(int((err(t[t.alg == "ssmcf"]) >= lost_at).sum()) for t in (rm, pm))
        refs_worst = max(by_master(t, "ssmcf")[m] for t in refs.values())
        ts_worst = max(by_master(t, "ssmcf")[m] for t in ts_runs.values())
        goals += [
            (m, "physical plant with stiction, nominal max abs e_pos <= 1e-5 m", g(nominal_phys), nominal_phys <= GOAL_NOMINAL_PHYSICAL),
            (m, "worst over the reduced box <= 3e-5 m", g(rs["worst"]), rs["worst"] <= GOAL_WORST),
            (m, "worst over the physical box <= 3e-5 m", g(ps["worst"]), ps["worst"] <= GOAL_WORST),
            (m, "median over the reduced box <= 2e-5 m", g(rs["median"]), rs["median"] <= GOAL_MEDIAN),
            (m, "median over the physical box <= 2e-5 m", g(ps["median"]), ps["median"] <= GOAL_MEDIAN),
            (m, "external multisine and point-to-point moves <= 5e-5 m", g(refs_worst), refs_worst <= GOAL_UNTUNED_REFERENCE),
            (m, "Ts from 0.5 to 2 ms <= 3e-5 m", g(ts_worst), ts_worst <= GOAL_TS),
            (m, "no divergence anywhere in the boxes (none refused, diverged or lost)", f"{div} of {rs['runs'] + ps['runs']} runs", div == 0),
            (m, "never worse than PID at any sampled point",
             "; ".join(f"{pl}: worse at {n} of {k}" for pl, n, k in worse), all(n == 0 for _, n, _ in worse)),
        ]
    lines += ["", "## The robust goals for the default SSMCF loop", "",
              "Computed from the runs above (periodic reference, low noise).", "",
              "| master | goal | measured | |", "|---|---|---|---|"]
    lines += [f"| {mo} | {gl} | {m} | {'met' if ok else '**missed**'} |" for mo, gl, m, ok in goals]
    lines.append("")
    # the load-force section (eha-report loads), then the sensor-fault
    # section last (eha-report faults); each can also rewrite itself alone
    from eha_fmu.report import faults as fault_report
    from eha_fmu.report import loads as load_report
    lines.append(load_report.section())
    lines.append(fault_report.section())
    with open(DOC, "w") as f:
        f.write("\n".join(lines))
    print(f"wrote {DOC}")


if __name__ == "__main__":
    main()
