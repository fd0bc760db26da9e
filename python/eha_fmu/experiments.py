"""The seed's experiments (papers A to E) as claims evaluated on scenario
runs through the two FMUs. Used by eha-report results (figures and
docs/results.md) and by tests/python/test_claims.py, which asserts that each
verdict is the one the report states.

A claim has the seed's value, the numbers we obtain, a verdict computed from
them, and the verdict we publish (`expected`): a claim that does not
reproduce is published as such, with the reason found.
"""
import functools
import os
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from eha_fmu import cosim, paths

ROOT = paths.root()
SCENARIOS = os.path.join(ROOT, "scenarios")
TS = 1e-3


@functools.lru_cache(maxsize=None)
def run(name):
    """Rows of the fmpy co-simulation of a scenario (cached per process)."""
    return cosim.run(scenario(name), progress=False)


def scenario(name):
    return cosim.load_scenario(os.path.join(SCENARIOS, f"{name}.toml"))


def col(rows, name):
    return rows[:, cosim.COLUMNS.index(name)]


def window(rows, t0, t1):
    t = col(rows, "time")
    return rows[(t >= t0) & (t < t1)]


def max_err(rows, state, kind="tracking", t0=0.0, t1=np.inf):
    w = window(rows, t0, t1)
    x = col(w, f"x_{state}")
    other = col(w, f"ref_{state}") if kind == "tracking" else col(w, f"xhat_{state}")
    return float(np.max(np.abs(other - x)))


def rms_err(rows, state, kind="estimation", t0=0.0, t1=np.inf):
    w = window(rows, t0, t1)
    x = col(w, f"x_{state}")
    other = col(w, f"ref_{state}") if kind == "tracking" else col(w, f"xhat_{state}")
    return float(np.sqrt(np.mean((other - x) ** 2)))


# --- A: one-sample lag, frequency response -------------------------------

def estimate_lag(rows, state="pos", max_lag=5):
    """Lag l (samples) minimising RMS(xhat[k] - x[k - l])."""
    x, h = col(rows, f"x_{state}"), col(rows, f"xhat_{state}")
    costs = [np.sqrt(np.mean((h[max_lag:] - x[max_lag - lag:len(x) - lag]) ** 2)) for lag in range(max_lag + 1)]
    return int(np.argmin(costs))


def derivative_filtered(rows, hz=2.25):
    """Velocity and acceleration from the measured position through A's
    second-order low-pass differentiators s wc^2/(s^2 + sqrt(2) wc s + wc^2)
    and s^2 wc^2/(...), bilinear at Ts (scipy: independent of the Rust PID)."""
    from scipy.signal import bilinear, lfilter
    wc = 2 * np.pi * hz
    den = [1.0, np.sqrt(2) * wc, wc * wc]
    z = col(rows, "z_pos")
    v = lfilter(*bilinear([wc * wc, 0.0], den, fs=1 / TS), z)
    a = lfilter(*bilinear([wc * wc, 0.0, 0.0], den, fs=1 / TS), z)
    return v, a


def vsf_vs_derivative(name):
    rows = run(name)
    v, a = derivative_filtered(rows)
    rms = lambda e: float(np.sqrt(np.mean(e ** 2)))
    return {"vsf_vel": rms(col(rows, "xhat_vel") - col(rows, "x_vel")), "derivative_vel": rms(v - col(rows, "x_vel")),
            "vsf_acc": rms(col(rows, "xhat_acc") - col(rows, "x_acc")), "derivative_acc": rms(a - col(rows, "x_acc"))}


SWEEP_HZ = [0.5, 1, 2, 5, 10, 15, 20, 30, 40, 60, 80, 120, 160, 200]


def gain_at(name, hz):
    """Closed-loop |x_pos / ref_pos| at hz by a least-squares sine fit over
    the second half of a run of at least three periods."""
    period = 1.0 / hz
    stop = max(3 * period, 0.3)
    rows = _sweep_run(name, period, stop)
    half = rows[len(rows) // 2:]
    t = col(half, "time")
    basis = np.column_stack([np.sin(2 * np.pi * hz * t), np.cos(2 * np.pi * hz * t), np.ones_like(t)])
    amp = lambda y: np.hypot(*np.linalg.lstsq(basis, y, rcond=None)[0][:2])
    return float(amp(col(half, "x_pos")) / amp(col(half, "ref_pos")))


@functools.lru_cache(maxsize=None)
def _sweep_run(name, period, stop):
    sc = scenario(name)
    sc["controller"]["ref_period"] = period
    sc["stop_time"] = stop
    return cosim.run(sc, progress=False)


@functools.lru_cache(maxsize=None)
def sweep(name):
    return [gain_at(name, f) for f in SWEEP_HZ]


def bandwidth(name):
    """First -3 dB crossing of the closed-loop gain (log-interpolated), Hz;
    inf if the gain never drops below 1/sqrt(2) up to the last frequency."""
    g = sweep(name)
    for i in range(1, len(g)):
        if g[i] < 1 / np.sqrt(2) <= g[i - 1]:
            a, b = np.log(SWEEP_HZ[i - 1]), np.log(SWEEP_HZ[i])
            fa, fb = 20 * np.log10(g[i - 1]) + 3.0103, 20 * np.log10(g[i]) + 3.0103
            return float(np.exp(a + (b - a) * fa / (fa - fb)))
    return float("inf") if g[-1] >= 1 / np.sqrt(2) else float(SWEEP_HZ[0])


# --- B: oscillation at velocity reversal ---------------------------------

def reversal_oscillation(rows, times=(2.0, 4.0, 6.0), width=0.2):
    """Peak |x_acc - ref_acc| in the windows after the velocity reversals,
    minus the reference's own unit jump at the reversal sample."""
    peaks = []
    for tr in times:
        w = window(rows, tr + 0.005, tr + width)
        peaks.append(np.max(np.abs(col(w, "x_acc") - col(w, "ref_acc"))))
    return float(np.max(peaks))


# --- C: filtered vs non-filtered -----------------------------------------

def non_filtered(rows, sc):
    """The filter's own model run open loop with the applied u (C's
    "non-filtered" states), tanh(lambda x2) friction, Euler map at Ts."""
    c = sc["controller"]
    sets = {1: (-71.0, 39000.0, 2100.0, 1610.0, 3.5, 13.1), 2: (-71.0, 78100.0, 2100.0, 1610.0, 3.5, 13.1),
            3: (-71.0, 39000.0, 2100.0, 1610.0, 3.5, 535.0), 4: (-85.0, 46800.0, 2520.0, 1932.0, 4.2, 642.0)}
    ps = c.get("param_set", 1)
    a3, a2, a11, a12, a13, b = sets[ps] if ps else tuple(c[k] for k in ("a3", "a2", "a11", "a12", "a13", "b"))
    lam = c.get("tanh_lambda", 100.0)
    u = col(rows, "u")
    x = np.zeros((len(rows), 3))
    for k in range(1, len(rows)):
        x1, x2, x3 = x[k - 1]
        acc = -a3 * x3 - a2 * x2 - (a11 * x2 * x3 + a12 * x2 ** 2 + a13) * np.tanh(lam * x2) + b * u[k - 1]
        x[k] = (x1 + TS * x2, x2 + TS * x3, x3 + TS * acc)
    return x


def filtered_vs_non_filtered(name):
    rows = run(name)
    nf = non_filtered(rows, scenario(name))
    out = {}
    for i, s in enumerate(("pos", "vel", "acc")):
        truth = col(rows, f"x_{s}")
        out[f"filtered_{s}"] = float(np.sqrt(np.mean((col(rows, f"xhat_{s}") - truth) ** 2)))
        out[f"non_filtered_{s}"] = float(np.sqrt(np.mean((nf[:, i] - truth) ** 2)))
    return out


# --- D: convergence and windowed acceleration error ----------------------

def steps_to_converge(rows, state="acc", steady=(0.3, 0.7)):
    """First sample after which |xhat - x| stays within the steady-state
    envelope (max over the steady window)."""
    e = np.abs(col(rows, f"xhat_{state}") - col(rows, f"x_{state}"))
    bound = np.max(np.abs(col(window(rows, *steady), f"xhat_{state}") - col(window(rows, *steady), f"x_{state}")))
    over = np.nonzero(e[: int(steady[0] / TS)] > bound)[0]
    return int(over[-1] + 1) if len(over) else 0


@dataclass
class Claim:
    id: str
    paper: str
    text: str
    seed: str
    compute: Callable[[], dict]
    verdict: Callable[[dict], bool]
    expected: bool
    reason: str = ""
    figures: list = field(default_factory=list)

    def evaluate(self):
        numbers = self.compute()
        return numbers, bool(self.verdict(numbers))


def _fmt(v):
    return "inf" if v == float("inf") else f"{v:.3g}"


def _within(ours, seed, factor=10.0):
    return seed / factor <= ours <= seed * factor


B_TABLE = [
    # id, scenario, state, seed value, window start (steady state after the quasi-step)
    ("B1-SPC", "b1_spc_quasistep", "pos", 2e-4, 3.0),
    ("B1-SMC", "b1_smc_quasistep", "pos", 3.5e-5, 3.0),
    ("B2-SPC-pos", "b2_spc_periodic", "pos", 0.01, 0.0),
    ("B2-SPC-vel", "b2_spc_periodic", "vel", 0.15, 0.0),
    ("B2-SPC-acc", "b2_spc_periodic", "acc", 20.0, 0.0),
    ("B2-SMC-pos", "b2_smc_periodic", "pos", 5e-6, 0.0),
    ("B2-SMC-vel", "b2_smc_periodic", "vel", 2e-5, 0.0),
    ("B2-SMC-acc", "b2_smc_periodic", "acc", 0.02, 0.0),
    ("B3-SMC-pos", "b3_smc_periodic_perturbed", "pos", 1e-3, 0.0),
    ("B3-SMC-vel", "b3_smc_periodic_perturbed", "vel", 2e-3, 0.0),
    ("B3-SMC-acc", "b3_smc_periodic_perturbed", "acc", 0.03, 0.0),
]

# Verdicts of the B Table 1 rows as published in docs/results.md (within a
# factor of 10 of the seed's number), with the reason where they are not.
B_EXPECTED = {
    "B1-SPC": (True, ""),
    "B1-SMC": (True, ""),
    "B2-SPC-pos": (False, "our SPC case II position error is about 10x smaller than the printed 0.01 m; B does not give the periodic amplitude (we use 10 mm peak, 4 s period)"),
    "B2-SPC-vel": (True, ""),
    "B2-SPC-acc": (True, ""),
    "B2-SMC-pos": (False, "B's SMC errors depend on Kc, Sigma and eps, which B does not print (we use Kc = 20, Sigma = 16, eps = 2), and on the reference amplitude"),
    "B2-SMC-vel": (True, ""),
    "B2-SMC-acc": (True, ""),
    "B3-SMC-pos": (False, "ours is far smaller: the +20 % is applied to the reduced coefficients of (2.3) (B perturbs the physical parameters) and the state is measured exactly"),
    "B3-SMC-vel": (False, "as B3-SMC-pos"),
    "B3-SMC-acc": (True, ""),
}


def _b_row(cid, name, state, seed_value, t0):
    def compute():
        return {"ours": max_err(run(name), state, t0=t0), "seed": seed_value}
    exp, why = B_EXPECTED[cid]
    label = {"pos": "position (m)", "vel": "velocity (m/s)", "acc": "acceleration (m/s^2)"}[state]
    return Claim(cid, "B Table 1", f"max {label} error, {name}" + (f" (steady state, t > {t0:g} s)" if t0 else ""),
                 f"{seed_value:g}", compute, lambda n: _within(n["ours"], n["seed"]), exp, why, [name])


def claims():
    c = [
        Claim("A-lag", "A 7", "the VSF estimate lags the true state by one sample (position)", "1 sample",
              lambda: {"lag_pos": estimate_lag(run("a_smcf_periodic"), "pos"), "lag_vel": estimate_lag(run("a_smcf_periodic"), "vel")},
              lambda n: n["lag_pos"] == 1, False,
              "with H = [1 0 0] the posterior position equals the measurement to within psi_f, so the position estimate has no lag (0 samples); the seed's one-step lag is the a priori estimate's", ["a_smcf_periodic"]),
        Claim("A-VSF-vs-derivative", "A 7", "the VSF's velocity and acceleration estimates are closer to the truth than the 2.25 Hz derivative-filtered measurement (RMS error)", "VSF better",
              functools.partial(vsf_vs_derivative, "a_smcf_periodic"),
              lambda n: n["vsf_vel"] < n["derivative_vel"] and n["vsf_acc"] < n["derivative_acc"], True, "", ["a_smcf_periodic"]),
        Claim("A-bw-SMCF", "A 7", "SMCF closed-loop -3 dB bandwidth", "about 40 Hz",
              lambda: {"bandwidth_hz": bandwidth("a_smcf_sine")},
              lambda n: 30.0 <= n["bandwidth_hz"] <= 50.0, False,
              "the first -3 dB crossing is the dip at the plant's 31 Hz resonance, where the controller's Euler model (zeta = 0.0009, SPEC 2.1) differs most from the faithful plant (zeta = 0.1); between the dips the gain stays near 1 up to about 100 Hz, and above that the pump-speed limit is reached", ["bode"]),
        Claim("A-bw-PID", "A 7", "PID closed-loop -3 dB bandwidth", "about 20 Hz",
              lambda: {"bandwidth_hz": bandwidth("a_pid_sine")},
              lambda n: 15.0 <= n["bandwidth_hz"] <= 25.0, False,
              "the seed gives no PID gains; with a 2.25 Hz derivative filter the derivative term cannot add phase near the 31 Hz resonance, so a PID with a gain margin of 2 reaches only a few Hz", ["bode"]),
        Claim("A-SMCF-vs-PID", "A 7", "SMCF tracks the periodic reference more accurately than PID", "SMCF better",
              lambda: {"smcf_max_pos": max_err(run("a_smcf_periodic"), "pos"), "pid_max_pos": max_err(run("a_pid_periodic"), "pos")},
              lambda n: n["smcf_max_pos"] < n["pid_max_pos"] / 10, True, "", ["a_smcf_periodic", "a_pid_periodic"]),
        Claim("A-seed-pair", "A (59)", "the seed's Kc = 10, psi_c = 5 still tracks (it sits on the stability edge, factor -1)", "tracks",
              lambda: {"max_pos": max_err(run("a_smcf_periodic_seed"), "pos"), "max_pos_project": max_err(run("a_smcf_periodic"), "pos")},
              lambda n: n["max_pos"] < 1e-4, True, "", ["a_smcf_periodic_seed"]),
    ]
    c += [_b_row(*row) for row in B_TABLE]
    c += [
        Claim("B-SMC-vs-SPC", "B Table 1", "SMC is more accurate than SPC (case II, position)", "SMC better",
              lambda: {"smc": max_err(run("b2_smc_periodic"), "pos"), "spc": max_err(run("b2_spc_periodic"), "pos")},
              lambda n: n["smc"] < n["spc"] / 10, True, "", ["b2_smc_periodic", "b2_spc_periodic"]),
        Claim("B-reversal-SMC", "B 5", "SMC shows no oscillation at the velocity reversals (t = 2, 4, 6 s): peak acceleration error after a reversal, SMC vs SPC (case II)", "absent with SMC, present with SPC",
              lambda: {"smc": reversal_oscillation(run("b2_smc_periodic")), "spc": reversal_oscillation(run("b2_spc_periodic"))},
              lambda n: n["smc"] < 0.1 and n["spc"] > 100 * n["smc"], True, "", ["b2_smc_periodic", "b2_spc_periodic"]),
        Claim("B-reversal-SPC-local", "B 5", "the SPC's oscillation is localised at the velocity reversals: peak acceleration error after the reversals vs mid-stroke (t = 1, 3, 5, 7 s), case I and II gains", "at reversals",
              lambda: {f"{case}_{where}": reversal_oscillation(run(f"{case}_spc_periodic"), times=t)
                       for case in ("b1", "b2") for where, t in (("reversal", (2.0, 4.0, 6.0)), ("mid", (1.0, 3.0, 5.0, 7.0)))},
              lambda n: all(n[f"{c}_reversal"] > 3 * n[f"{c}_mid"] for c in ("b1", "b2")), False,
              "our SPC oscillates over the whole stroke, not only at the reversals: with a3 < 0 the reduced model has negative damping for |v| < 0.034 m/s (-a3 - a11 |v| > 0), which covers the whole periodic reference (peak 0.01 m/s), and a proportional position loop adds no damping, so it limit-cycles at the actuator resonance throughout", ["b1_spc_periodic", "b2_spc_periodic"]),
    ]
    for pct in (0, 20):
        for variant, exp, why in (("_seed", True, ""), ("", True,
                                  "reproduced; with the exact model (0 %) the seed's Ts-scaled gain filters the noisy pseudo-measurement better than the project's scale 0.3, with 20 % model error the project's scale is better (see the side-by-side table); the scale exists for the realistic mismatched plant, where Ts cannot hold the a3 < 0 acceleration row")):
            name = f"c_svsf_random_{pct}{variant}"
            c.append(Claim(f"C-{pct}{variant or '-project'}", "C 5", f"revised SVSF: filtered error below the non-filtered (open-loop model) error in every state, {pct} % model error" + (" (seed gain)" if variant else " (project gain scale 0.3, psi_y = 0.1)"),
                           "filtered < non-filtered", functools.partial(filtered_vs_non_filtered, name),
                           lambda n: all(n[f"filtered_{s}"] < n[f"non_filtered_{s}"] for s in ("pos", "vel", "acc")), exp, why, [name]))
    for pct in (0, 15):
        c += [
            Claim(f"D-converge-{pct}", "D 4", f"SVSF converges in 1 step, the EKF in 5 (acceleration), {pct} % model error", "1 vs 5 steps",
                  functools.partial(lambda p: {"svsf": steps_to_converge(run(f"d_svsf_random_{p}")), "ekf": steps_to_converge(run(f"d_ekf_random_{p}"))}, pct),
                  lambda n: n["svsf"] <= 2 and n["ekf"] > n["svsf"], pct == 0,
                  "" if pct == 0 else "with 15 % model error neither estimate settles inside its steady-state envelope before 0.3 s by our definition", [f"d_svsf_random_{pct}", f"d_ekf_random_{pct}"]),
            Claim(f"D-steady-{pct}", "D 4", f"SVSF steady-state (0.3-0.7 s) acceleration error under half the EKF's, {pct} % model error", "ratio < 0.5",
                  functools.partial(lambda p: {"svsf_rms": rms_err(run(f"d_svsf_random_{p}"), "acc", t0=0.3, t1=0.7), "ekf_rms": rms_err(run(f"d_ekf_random_{p}"), "acc", t0=0.3, t1=0.7)}, pct),
                  lambda n: n["svsf_rms"] < 0.5 * n["ekf_rms"], False,
                  "the two filters are within a few per cent of each other: with D's noise (W = [1e-2, 1e-1, 1] per step) most of the acceleration error is process noise injected after the last measurement, which neither filter can see", [f"d_svsf_random_{pct}", f"d_ekf_random_{pct}"]),
        ]
    for pct in (0, 20):
        c.append(Claim(f"E-track-{pct}", "E 4", f"SSMCF tracks the periodic trajectory with {pct} % parameter error (seed gains, measured velocity): max position error below 10 % of the 10 mm amplitude", "tracks",
                       functools.partial(lambda p: {"max_pos": max_err(run(f"e_ssmcf_periodic_{p}"), "pos"), "max_pos_project": max_err(run(f"e_ssmcf_periodic_{p}_project"), "pos")}, pct),
                       lambda n: n["max_pos"] < 1e-3, True, "", [f"e_ssmcf_periodic_{pct}", f"e_ssmcf_periodic_{pct}_project"]))
    c.append(Claim("E-track-0-seed-Ts", "E 4 / C(29)", "SSMCF tracks with E's gains and the seed's own Ts-scaled revised SVSF gain: max position error below 10 % of the amplitude", "tracks",
                   lambda: {"max_pos": max_err(run("e_ssmcf_periodic_0_ts"), "pos")},
                   lambda n: n["max_pos"] < 1e-3, False,
                   "with a3 < 0 the acceleration row of the filter model grows by 1 - Ts a3 = 1.071 per step, and a correction of Ts (1 + gamma) of the error per step cannot hold it: the acceleration estimate drifts and, through C = [35, 370, 1] whose slow sliding pole is at 0.09 rad/s, the position follows (SPEC 2.2). The scenarios above use the project's scale 1 with psi_y = 0.1", ["e_ssmcf_periodic_0_ts"]))
    c.append(Claim("E-modelref", "E Fig. 1 / SPEC 4", "the model-reference velocity only works when the model is open-loop stable: with a3 < 0 its velocity drifts", "diverges",
                   lambda: {"vel_rms_modelref": rms_err(run("e_ssmcf_periodic_0_modelref"), "vel"), "vel_rms_measured": rms_err(run("e_ssmcf_periodic_0"), "vel")},
                   lambda n: n["vel_rms_modelref"] > 100 * n["vel_rms_measured"], True, "", ["e_ssmcf_periodic_0_modelref"]))
    return c
