#!/usr/bin/env python3
"""docs/identify.md and docs/figures/identify_*.png from runs: the committed
experiment on EhaPlant.fmu through fmpy (three plants with known
coefficients), `eha identify` on each log, `eha design` from each
identification, and the designed EhaController.fmu against the plant that
produced the log (fmpy co-simulation, the default periodic reference).

    eha-report identify [--out out/identify] [--seed N]
"""
import argparse
import csv
import os
import sys

import numpy as np

from eha_fmu import cosim, paths
from eha_fmu.identify import experiment
from eha_fmu.identify import wrap as identify

ROOT = paths.root()

FIG = os.path.join(ROOT, "docs", "figures")
NAMES = ["a3", "a2", "a11", "a12", "a13", "b", "reversal"]


def physical_truth():
    """Reduced coefficients implied by the thesis physics (SPEC 2.2), a3f / M."""
    M, A, Dp, V0, be, L, a1f, a2f, a3f = 20.0, 5.051e-4, 1.6925e-7, 6.85e-5, 2.1e8, 5e-13, 2.1e4, -1450.0, 46.0
    k = be / V0
    kl = k * L
    return {"a3": kl + a2f / M, "a2": k * A * A / M + kl * a2f / M, "a11": 2 * a1f / M, "a12": kl * a1f / M,
            "a13": kl * a3f / M, "b": k * A * Dp / M, "reversal": a3f / M}


THESIS = {"a3": -71.0, "a2": 39000.0, "a11": 2100.0, "a12": 1610.0, "a13": 3.5, "b": 13.1, "reversal": 0.0}
PERTURBED = {k: v * (0.8 if k == "b" else 1.2) for k, v in THESIS.items()}
CASES = [
    ("reduced", "reduced model (2.3), thesis set", {"model": 2}, THESIS),
    ("physical", "physical model with stiction", {"model": 3, "stiction": True}, physical_truth()),
    ("perturbed", "reduced model, every coefficient +20 %, b -20 %",
     {"model": 2, "param_set": 0, **{k: v for k, v in PERTURBED.items() if k != "reversal"}}, PERTURBED),
]


def run_case(key, plant, out, seed):
    design = experiment.load_design(experiment.DEFAULT_DESIGN, seed=seed)
    design["plant"].update(plant)
    log = experiment.run(design)
    log_path = os.path.join(out, f"{key}_log.csv")
    experiment.write_log(log, log_path)
    # the design beside the log, as eha-identify-experiment writes it: the pump limit comes from it
    experiment.write_toml(design, experiment.scenario_path(log_path))
    free = os.path.join(out, f"{key}_free_run.csv")
    rep = identify.identify(log_path, out=out, name=key, free_run=free)
    des = identify.design(rep["report_path"], out=os.path.join(out, f"{key}_designed.toml"))
    import tomllib
    with open(des["controller_path"], "rb") as f:
        ctrl = tomllib.load(f)["controller"]
    scenario = {"name": f"identify_{key}_loop", "stop_time": 8.0, "controller": ctrl,
                "plant": {**design["plant"], "seed": seed + 1}}
    rows = cosim.run(scenario, progress=False)
    m = cosim.metrics(rows)
    return log, rep, des, rows, m, np.genfromtxt(free, delimiter=",", names=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=os.path.join(ROOT, "out", "identify"))
    ap.add_argument("--seed", type=int, default=31)
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    os.makedirs(FIG, exist_ok=True)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    results = {}
    for key, _title, plant, _truth in CASES:
        print(f"{key}: experiment, identification, design, closed loop", file=sys.stderr)
        results[key] = run_case(key, plant, a.out, a.seed)

    # Free run: measured vs predicted on a few held-out windows.
    fig, ax = plt.subplots(2, 2, figsize=(13, 7))
    for col, key in enumerate(["reduced", "physical"]):
        fr = results[key][5]
        sel = fr["window"] < 6
        t = fr["time"][sel]
        ax[0, col].plot(t, fr["z_pos"][sel] * 1e3, ".", ms=2, color="0.5", label="measured z_pos")
        ax[1, col].plot(t, fr["vel"][sel], ".", ms=2, color="0.5", label="measured z_vel")
        for w in range(6):
            s = fr["window"] == w
            ax[0, col].plot(fr["time"][s], fr["pred_pos"][s] * 1e3, "r-", lw=1, label="free run" if w == 0 else None)
            ax[1, col].plot(fr["time"][s], fr["pred_vel"][s], "r-", lw=1, label="free run" if w == 0 else None)
        ax[0, col].set_title(f"{dict((c[0], c[1]) for c in CASES)[key]}: held-out free runs")
        ax[0, col].set_ylabel("position (mm)")
        ax[1, col].set_ylabel("velocity (m/s)")
        ax[1, col].set_xlabel("time (s)")
        for r in range(2):
            ax[r, col].legend(fontsize=7, loc="upper right")
    fig.tight_layout()
    fig.savefig(os.path.join(FIG, "identify_free_run.png"), dpi=100)
    plt.close(fig)

    # Coefficient estimates / truth with 95 % intervals.
    fig, ax = plt.subplots(figsize=(11, 4.5))
    for i, (key, title, _, truth) in enumerate(CASES):
        rep = results[key][1]
        for j, n in enumerate(NAMES[:-1]):
            c = identify.coefficient(rep, n)
            t = truth[n]
            x = j + (i - 1) * 0.25
            ax.errorbar(x, c["estimate"] / t, yerr=[[(c["estimate"] - c["ci95_low"]) / abs(t)],
                                                    [(c["ci95_high"] - c["estimate"]) / abs(t)]],
                        fmt="o", color=f"C{i}", capsize=3, label=title if j == 0 else None)
    ax.axhline(1.0, color="k", lw=0.8)
    for lim in (0.9, 1.1):
        ax.axhline(lim, color="0.7", lw=0.6, ls="--")
    ax.set_xticks(range(len(NAMES) - 1), NAMES[:-1])
    ax.set_ylabel("estimate / truth (95 % interval)")
    ax.set_ylim(0.0, 2.0)
    ax.legend(fontsize=8)
    ax.set_title("Identified coefficients against the plant's, with 95 % confidence intervals")
    fig.tight_layout()
    fig.savefig(os.path.join(FIG, "identify_coefficients.png"), dpi=100)
    plt.close(fig)

    # Designed loop tracking.
    fig, ax = plt.subplots(2, 1, figsize=(11, 6), sharex=True)
    for i, (key, title, _, _) in enumerate(CASES):
        rows = results[key][3]
        sig = {n: rows[:, j] for j, n in enumerate(cosim.COLUMNS)}
        if i == 0:
            ax[0].plot(sig["time"], sig["ref_pos"] * 1e3, "k--", lw=1, label="reference")
        ax[0].plot(sig["time"], sig["x_pos"] * 1e3, lw=0.8, color=f"C{i}", label=title)
        ax[1].plot(sig["time"], (sig["ref_pos"] - sig["x_pos"]) * 1e6, lw=0.6, color=f"C{i}", label=title)
    ax[0].set_ylabel("position (mm)")
    ax[1].set_ylabel("tracking error (µm)")
    ax[1].set_xlabel("time (s)")
    ax[0].legend(fontsize=7)
    ax[1].legend(fontsize=7)
    ax[0].set_title("SSMCF designed from each identified model, on the plant that produced its log (fmpy)")
    fig.tight_layout()
    fig.savefig(os.path.join(FIG, "identify_tracking.png"), dpi=100)
    plt.close(fig)

    # Metrics CSV.
    mpath = os.path.join(ROOT, "docs", "metrics", "identify.csv")
    os.makedirs(os.path.dirname(mpath), exist_ok=True)
    with open(mpath, "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["case", "coefficient", "truth", "estimate", "ci95_low", "ci95_high", "error_percent"])
        for key, _, _, truth in CASES:
            for n in NAMES:
                c = identify.coefficient(results[key][1], n)
                t = truth[n]
                err = 100 * abs(c["estimate"] - t) / abs(t) if t else float("nan")
                writer.writerow([key, n, t, c["estimate"], c["ci95_low"], c["ci95_high"], err])

    md = [
        "# Bring your own actuator: identification and design",
        "",
        "<!-- generated by eha-report identify; do not edit -->",
        "",
        "The controller-filters carry the reduced EHA model (SPEC 2.2) inside them. `eha identify` estimates its",
        "coefficients from a logged experiment, `eha design` turns them into an SSMCF parameter file. This page is",
        f"the output of `eha-report identify` (seed {a.seed}): the committed experiment",
        "(`scenarios/identify/excitation.toml`) run on `EhaPlant.fmu` through fmpy for three plants whose",
        "coefficients are known, the identification of each log, the design, and the designed `EhaController.fmu`",
        "against the plant that produced the log.",
        "",
        "## Worked example",
        "",
        "```sh",
        "scripts/build_fmus.sh",
        "venv/bin/eha-identify-experiment --out out/id/log.csv --set plant.model=3 --set plant.stiction=true",
        "target/release/eha identify out/id/log.csv --out out/id   # pump limit from out/id/log.scenario.toml",
        "target/release/eha design out/id/identified.report.toml --out out/id/designed.toml",
        "venv/bin/eha-cosim out/id/designed.toml   # the designed controller against the plant's defaults",
        "```",
        "",
        "On a rig: `target/release/eha excitation scenarios/identify/excitation.toml --reference ref.csv` writes the",
        "reference; track it with any stabilising position loop and log `time,u,z_pos[,z_vel]` at a fixed period.",
        "The experiment writes its design beside the log (`LOG.scenario.toml`); `eha identify` reads the pump limit",
        "from it (`[plant] u_max`, EhaPlant's 314.16 rad/s when it does not set one) unless given `--u-max`, refuses",
        "rows at the limit and keeps the limit in the report; `eha design` writes it as the controller's `u_max`",
        "unless given `--u-max`, and prints which source it used. On a rig, write `[plant] u_max = ...` there.",
        "",
        "## Method",
        "",
        "**Model.** (2.3) written in the velocity v = x2 alone:",
        "v'' = -a3 v' - a2 v - a11 d/dt(v|v|/2) - a12 v|v| - a13 sgn v - c d/dt(sgn v) + b u.",
        "The product term a11 x2 x3 sgn(x2) is the exact derivative a11 d/dt(v|v|/2), so no acceleration signal is",
        "needed. The term c d/dt(sgn v), c = a3f / M, is the one B(8) drops when it differentiates the physical model:",
        "the acceleration jumps by 2 c at a reversal (SPEC 5.2). It is estimated (`reversal`): zero on the reduced",
        "plant, a3f / M on the physical one; leaving it out would let the reversal impulses bias a13 and a3. No",
        "sign is imposed: a3 < 0 (the Stribeck slope) comes out negative because the data say so.",
        "",
        "**Equation-error least squares on state-variable-filtered signals** (Young's SVF). Every signal goes",
        "through L(s) = lambda^3 / (s + lambda)^3 (lambda = 2 pi 60 Hz, chosen by measurement between 15 and",
        "150 Hz), whose states give L w, s L w, s^2 L w without differentiating noisy data; each filtered sample",
        "is one linear equation in theta = (a3, a2, a11, a12, a13, b, c). The filter is discretised exactly for",
        "how each signal behaves between samples: zero-order hold for the pump command, the cubic through four",
        "samples for measured signals, and a step at the interpolated zero crossing for sgn v. A first-order",
        "hold was tried first: its gain error (omega Ts)^2 / 12 (1e-3 at 20 Hz) acts on the velocity regressors",
        "only and, being 1e-3 of the a2 x2 term, it is as large as the whole a12 and a13 terms (noise-free",
        "logs gave a13 at 60 % of the truth; with the cubic: 0.4 %).",
        "",
        "**Rows left out.** The filter's start, and every interval where the actuator sticks or dwells (the position",
        "moves less than four noise bounds over three samples, or a single sample of |v| lies within 3 sigma of the",
        "velocity noise: there the sign of v is the noise's), with the filter's settling time after it: with Coulomb",
        "friction the physical EHA sticks at many reversals until the pressure overcomes a3f, and there the reduced",
        "equation's b u is not balanced. A reversal with no sample in that band is kept, and its velocity is",
        "reconstructed with the kink the jump puts into it (v' jumps by 2 c: the cubic of v - (c/2)|t - t_r| plus the",
        "kink, t_r where that crosses zero), c from the fit itself (refitted until it settles).",
        "",
        "**Intervals.** The statistical part is the Newey-West (Bartlett) sandwich of the fit's influence functions,",
        "lag the filter's settling time (the filtered residuals are coloured). It assumes the reduced equation holds on",
        "every row used; on the physical plant it does not quite (stick-slip at the edge of the excluded runs, the",
        "reconstruction at reversals, the numerical chatter of the plant near v = 0), and the bias that leaves is what",
        "made the old intervals miss the truth. The structural part measures it: the fit is repeated with choices that",
        "change nothing if the model is exact but move the estimate where it is not, in groups: the filter cut-off",
        "x/÷ sqrt 2; the settling time after excluded runs x 1.6; without the rows after the kept reversals (lambda t < 5,",
        "c held) and without their first rows (lambda t < 1); without the slowest quarter of the samples. For each",
        "refit the difference d to the main estimate has, under an exact model, mean zero and the variance s_d^2 of",
        "the difference of the two influence sums on the same samples (Newey-West again); d^2 - s_d^2, where",
        "positive, estimates the squared bias that choice reveals (a Hausman-type comparison, which does not count the",
        "refit's own noise as model error). Per coefficient the structural variance is the largest excess in each",
        "group, summed over the groups, and the 95 % interval is +-1.96 sqrt(statistical^2 + structural^2). A",
        "moving-block bootstrap of the residuals was not used: like the sandwich it resamples the noise and sees",
        "no bias. Refits at cut-off x 2 and ÷ 2 were tried and dropped: their own reconstruction error (it grows",
        "with the cut-off) moved a12 on the physical plant by x 2.5 where the main fit is within its statistical",
        "interval. An interval that contains 0 does not determine the coefficient, not even its sign: the printed",
        "table says `not identifiable` in its row instead of the interval, the report has `identifiable = false`,",
        "`status = \"not identifiable\"` (the interval stays in the report).",
        "",
        "**Conditioning.** The condition number is that of the regressor matrix with unit-norm columns; above",
        "`--max-condition` (default 1e4) the fit is refused and the message names the least-excited direction.",
        "",
        "**Coverage, measured:** fresh seeded logs of the committed experiment per plant, natively; truth for a",
        "physical plant is its equivalent reduced coefficients (SPEC 2.2) and a3f / M. \"covered\": the interval",
        "contains the truth or the coefficient is marked not identifiable (then it claims nothing); \"before\": the",
        "statistical interval alone; widths relative to the estimate (the reduced plant's reversal term: in m/s2).",
        "Plants: `reduced` the thesis set; `physical` the thesis physics with stiction; `physical-heavy` mass",
        "26.9 kg, a3f 55 N; `physical-1` mass 26 kg, a3f 60 N, leakage 8e-13, a1f 1.5e4, a2f -1100, V0 7.5e-5;",
        "`physical-2` mass 14 kg, A 4.5e-4, Dp 1.4e-7, beta 1.6e8, a3f 35 N, a2f -1800, leakage 3e-13;",
        "`physical-3` a3f 80 N, a1f 3e4, a2f -1000, leakage 1.2e-12; `physical-4` beta 3e8, a3f 30 N, a1f 1e4,",
        "V0 6e-5 (all with stiction). Command:",
        "`EHA_COVERAGE_TABLE=docs/metrics/identify_coverage.md EHA_COVERAGE_SEEDS=9501,20",
        "EHA_COVERAGE_PLANTS=reduced,physical,physical-heavy,physical-1,physical-2,physical-3,physical-4",
        "cargo test --release --test identify_coverage -- --nocapture` (25 s; the default suite runs the first three",
        "plants on seeds 9101-9120, 6 to 13 s measured, and fails below 90 %).",
        "",
        *open(os.path.join(ROOT, "docs", "metrics", "identify_coverage.md")).read().splitlines(),
        "",
        "Every coefficient of every plant is covered at 90 % or more except on `physical-4` (the stiffest fluid,",
        "hydraulic mode 40 Hz instead of 31): a2 85 % and a13 85 %. There the main fit is biased by about one",
        "statistical standard error and no refit reveals it (the cubic reconstruction's error grows as (omega Ts)^4",
        "with the hydraulic mode, and a quintic refit was tried: it disturbs the reversal reconstruction). The reversal",
        "term is not identifiable on about half the logs of the plants with stiction (all of `physical-3`'s): with",
        "stiction most reversals pass a sample within the noise band and are left out with the 40 ms after them, which",
        "at the 31 Hz mode's reversal trains leaves few rows that see the jump.",
        "",
        "**Fit quality, on the held-out last 25 % of the log.** One-step: the normalised equation error of the",
        "filtered equation. Free run: the identified model (RK4, the plant's substeps, with the reversal jump)",
        "driven by the logged u over 50 ms windows, each started from the measured position and a local cubic",
        "fit of the velocity. A single free run over the whole log is not meaningful: with a3 < 0 the actuator",
        "is open-loop unstable near zero velocity and any model error grows at about 35 1/s.",
        "",
        "**Experiment.** A random-phase multisine position reference (24 lines 0.25-20 Hz on the 1/duration",
        "grid, equal velocity amplitude per line, 20 mm peak, 40 s, faded in and out) tracked by proportional",
        "position control (`EhaController` algorithm 5, Kp = 2e4, external reference): no model needed, the",
        "unstable actuator is stabilised, the low lines give many slow reversals (friction), the high lines",
        "excite the 31 Hz hydraulic mode. The run is refused if the position leaves the stroke limit or u",
        "reaches the pump limit.",
        "",
        "**Bad input** is refused with its place: a cell that is not a number or not finite (row, column), a gap",
        "or a non-uniform time step (row), |u| at the pump limit (`--u-max`: first row, count), a constant u,",
        "too few velocity reversals, too few usable rows, an ill-conditioned regression (condition number).",
        "",
        "**Design** (`eha design`): surface by the DARE (B(20)-(35)) from a sliding bandwidth (default 16 Hz,",
        "zeta = 1: Q = diag(w^4, 2 w^2 (2 zeta^2 - 1), 1)) or given weights; beta from the interval of b (or",
        "`--uncertainty`); Sigma first from the coefficient intervals over the reference's envelope, then",
        "chosen by simulating the designed loop on the identified model and at the corners of the b and a2",
        "intervals with the log's noise (the bound does not see the estimation noise in S = C e, which moves S",
        "every step); eps = Sigma / 8, Kc = Sigma + 2 eps (E(26)); the inside-layer factor over the b interval;",
        "SVSF boundary layers twice the measured noise bounds; EKF R the measured noise variances; `u_max` the",
        "pump limit (`--u-max`, else the report's from the log's scenario, else EhaPlant's default; printed with",
        "its source).",
        "",
        "**friction_comp** is in the reversal term's unit (a3f / M: the feedforward of a jump of 2 friction_comp",
        "at the reference's reversals, SPEC 5.2). The SSMCF's default 0.4 was chosen with its disturbance",
        "estimate on the thesis EHA, whose c = 46 N / 20 kg = 2.3 (SPEC 2.2): the feedforward carries the share",
        "0.4 / 2.3 of the jump. The design writes friction_comp = c 0.4 / 2.3 for an identified positive c, and",
        "leaves the default (-1) when the log does not determine c. Measured (max |e_pos| of the designed loop on",
        "the plant that produced the log, default periodic reference, natively;",
        "`cargo test --release --test identify friction_comp_choices -- --ignored --nocapture`):",
        "",
        *open(os.path.join(ROOT, "docs", "metrics", "identify_friction_comp.md")).read().splitlines(),
        "",
        "The whole identified c over-compensates on most plants (and where the log does not determine c its",
        "estimate is no number to use: 341 m/s2 made one loop diverge); without feedforward is worse than the",
        "default on four of the five logs where c was not identified, so the default stays there. The scaled value is within",
        "15 % of the default on these logs, better on one, worse on others: it keeps the default's",
        "share, it is not an optimum.",
        "",
        "## Results",
        "",
        "![coefficients](figures/identify_coefficients.png)",
        "",
        "| case | coefficient | truth | estimate | 95 % interval | truth inside | error |",
        "|---|---|---|---|---|---|---|",
    ]
    for key, _title, _, truth in CASES:
        for n in NAMES:
            c = identify.coefficient(results[key][1], n)
            t = truth[n]
            err = f"{100 * abs(c['estimate'] - t) / abs(t):.2f} %" if t else f"{c['estimate']:.2e} (truth 0)"
            inside = "yes" if c["ci95_low"] <= t <= c["ci95_high"] else "**no**"
            if c.get("identifiable", True):
                interval = f"[{c['ci95_low']:.5g}, {c['ci95_high']:.5g}]"
            else:
                interval, inside = f"not identifiable ([{c['ci95_low']:.3g}, {c['ci95_high']:.3g}])", "no claim"
            md.append(f"| {key} | {n} | {t:.5g} | {c['estimate']:.5g} | {interval} | {inside} | {err} |")
    misses = [f"{key} {n}" for key, _t, _p, truth in CASES for n in NAMES
              if identify.coefficient(results[key][1], n).get("identifiable", True)
              and not (identify.coefficient(results[key][1], n)["ci95_low"] <= truth[n]
                       <= identify.coefficient(results[key][1], n)["ci95_high"])]
    md += ["", "Intervals of this seed that miss the truth: " + (", ".join(misses) if misses else "none") +
           " (a 95 % interval misses one time in twenty; the coverage table above is the measure)."]
    md += ["", "| case | samples used / held out | excluded | condition | reversals | one-step NRMSE (held out) | free-run position fit | free-run velocity fit | omega_n, zeta (linearised) |",
           "|---|---|---|---|---|---|---|---|---|"]
    for key, _title, _, _ in CASES:
        r = results[key][1]
        f = r["fit"]
        lin = r["linear"]
        if f["free_run_windows"] > 0:
            free_pos, free_vel = f"{f['free_run_pos_fit_percent']:.2f} %", f"{f['free_run_vel_fit_percent']:.2f} %"
        else:
            free_pos = free_vel = "no held-out window without excluded rows"
        md.append(f"| {key} | {r['estimation_rows']} / {r['holdout_rows']} | {r['excluded_rows']} | {r['condition_number']:.1f} | "
                  f"{r['reversals']} | {f['one_step_nrmse_holdout']:.4f} | {free_pos} | "
                  f"{free_vel} | {lin['omega_n']:.1f} rad/s, {lin['zeta']:.3f} |")
    md += ["", "![free run](figures/identify_free_run.png)", "",
           "## Designed loop on the plant that produced the log",
           "",
           "| case | c (DARE) | sliding poles | beta | Sigma (bound) | Kc | layer factor | friction_comp | pump limit | predicted max error | max \\|e_pos\\| (fmpy) |",
           "|---|---|---|---|---|---|---|---|---|---|---|"]
    for key, _title, _, _ in CASES:
        d = results[key][2]
        m = results[key][4]
        md.append(f"| {key} | {d['c'][0]:.1f}, {d['c'][1]:.2f}, 1 | {d['sliding_pole_modulus'][0]:.4f} ({d['sliding_hz'][0]:.1f} Hz) | "
                  f"{d['beta']:.4f} | {d['sigma']:.3g} ({d['sigma_model']:.3g}) | {d['kc']:.3g} | "
                  f"[{d['layer_factor_min']:.3f}, {d['layer_factor_max']:.3f}] | {d['friction_comp']:.3g} | "
                  f"{d['u_max']:.5g} rad/s ({d['u_max_source'].split(' /')[0].split(' out/')[0]}) | {d['predicted_max_error']:.2e} m | "
                  f"{m['tracking_max_pos']:.2e} m |")
    md += ["", "![tracking](figures/identify_tracking.png)", "",
           "The robust goal of the robustness work is max |e_pos| <= 1e-4 m. `tests/identify.rs` asserts the",
           "coefficient tolerances and the closed loop on fresh seeds (`EHA_IDENTIFY_SEEDS`), natively;",
           "`tests/python/test_identify.py` does it through the FMUs and cross-checks the regression against an",
           "independent scipy implementation.", ""]
    with open(os.path.join(ROOT, "docs", "identify.md"), "w") as f:
        f.write("\n".join(md))
    print("docs/identify.md, docs/figures/identify_{free_run,coefficients,tracking}.png, docs/metrics/identify.csv")


if __name__ == "__main__":
    main()
