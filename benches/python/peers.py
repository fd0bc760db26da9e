#!/usr/bin/env python3
"""The Python side of scripts/bench.sh (issue 6): what a user would pick
instead of our Rust step and our FMUs, measured against them.

* numpy ports of one controller sample, written from the Rust sources:
  SMCF (VSF A(31) + linear SMC A(16),(23)), SSMCF (revised SVSF C(17),
  C(24)-(29) + Misawa's DSMC E(24)-(28)) and DSMC + EKF (D(21)-(25), Joseph
  form), plus the bare EKF predict + update;
* filterpy's ExtendedKalmanFilter on the same model (predict + update);
* fmpy's FMU2Slave driving our controller FMU and the do-nothing C FMU
  (benches/nullfmu/nullfmu.c) with the same calls, and eha_fmu.cosim's
  `run` over our FMUs and over null FMUs.

    peers.py [--fmu DIR] SUBCOMMAND ...   (DIR: our FMUs, default fmu/)

Subcommands (all write JSON; `report` writes docs/performance.md):
  check   DIR               numpy/filterpy steps == Rust steps on the eha run CSVs in DIR
  steps   DIR OUT.json      time the numpy and filterpy peers on those CSVs
  nullfmu SO DIR            SO with our modelDescription.xml files as DIR/EhaController.fmu, DIR/EhaPlant.fmu
  fmpy    NULLDIR OUT.json  fmpy call triple and cosim.run, ours vs null FMUs
  scale   SECONDS           one cosim.run of SECONDS simulated; prints JSON (peak RSS)
  profile SCENARIO SECONDS OUT.json  one cosim.run, recording its CLOCK_MONOTONIC window (for perf)
  report  DIR OUT.md        gather DIR/*.json, criterion's samples and the machine into OUT.md
"""
import json
import math
import os
import platform
import re
import resource
import subprocess
import sys
import time
import zipfile

import numpy as np

from eha_fmu import paths

ROOT = paths.root()
# What our FMI layer may add over the pure core step, as a multiple of a
# do-nothing FMU's whole set + doStep + get triple (the platform issue's
# part 5).
FMI_OVERHEAD_TARGET = 2.0
# Our FMUs (--fmu DIR): scripts/bench.sh packages its own copies, so that a
# concurrent rebuild of fmu/ cannot change them during a run.
FMU_DIR = os.path.join(ROOT, "fmu")

# ----- configuration: the FMU's start values, then the scenario's overrides ----

PARAM_SETS = {  # crates/eha-core/src/models/nonlinear.rs ParameterSet::coefficients: a3, a2, a11, a12, a13, b
    1: [-71.0, 39000.0, 2100.0, 1610.0, 3.5, 13.1],
    2: [-71.0, 78100.0, 2100.0, 1610.0, 3.5, 13.1],
    3: [-71.0, 39000.0, 2100.0, 1610.0, 3.5, 535.0],
    4: [-85.0, 46800.0, 2520.0, 1932.0, 4.2, 642.0],
}


def load_config(scenario):
    """Controller parameters by name: modelDescription start values + scenario."""
    from fmpy import read_model_description

    md = read_model_description(os.path.join(FMU_DIR, "EhaController.fmu"))
    cfg = {}
    for v in md.modelVariables:
        if v.causality == "parameter":
            cfg[v.name] = {"Real": float, "Integer": int, "Boolean": lambda s: s in ("true", "1", True)}[v.type](
                v.start)
    import tomllib

    with open(os.path.join(ROOT, "scenarios", f"{scenario}.toml"), "rb") as f:
        cfg.update(tomllib.load(f).get("controller", {}))
    # -1 is "the algorithm's default" (ControllerConfig::dob_gain_in_use,
    # friction_comp_in_use in crates/eha-core/src/controller_filter/config.rs): the values
    # the Rust step uses
    a = cfg["algorithm"]
    if cfg["dob_gain"] == -1.0:
        cfg["dob_gain"] = {1: 0.0, 3: 0.0, 7: 0.3}.get(a, 0.7)
    if cfg["friction_comp"] == -1.0:
        cfg["friction_comp"] = 0.0 if a in (1, 3, 7) else 0.4
    return cfg


def surface_c(cfg):
    if cfg["surface"] == 0:
        return np.array([cfg["c_pos"], cfg["c_vel"], cfg["c_acc"]])
    # The LQ design (DARE, crates/eha-core/src/surface.rs) is configuration, not per-step
    # work: take it from the Rust implementation.
    eha = os.environ.get("EHA") or paths.eha_bin()
    out = subprocess.run([eha, "surface", repr(cfg["Ts"]),
                          repr(cfg["q_pos"]), repr(cfg["q_vel"]), repr(cfg["q_acc"])],
                         check=True, capture_output=True, text=True).stdout
    line = next(ln for ln in out.splitlines() if ln.startswith("c "))
    return np.array([float(x) for x in line.split()[1:4]])


def require(cfg, **want):
    for k, v in want.items():
        if cfg[k] != v:
            raise SystemExit(f"peers.py implements {k} = {v} only (scenario has {cfg[k]})")


def sat(v, psi):
    return min(max(v / psi, -1.0), 1.0)


class Periodic:
    """crates/eha-core/src/reference.rs, ReferenceKind::Periodic, integrated by the Euler rows."""

    def __init__(self, amplitude, period, ts):
        self.ts = ts
        n = max(math.floor(period / ts + 0.5), 4)
        self.quarter = n // 4
        q = self.quarter * ts
        self.a = amplitude / (q * q)
        self.k = 0
        self.current = np.array([0.0, 0.0, self.acc(0)])
        self.next = self.successor()

    def acc(self, k):
        phase = k % (4 * self.quarter)
        return self.a if phase < self.quarter or phase >= 3 * self.quarter else -self.a

    def successor(self):
        c = self.current
        return np.array([c[0] + self.ts * c[1], c[1] + self.ts * c[2], self.acc(self.k + 1)])

    def advance(self):
        self.k += 1
        self.current = self.next
        self.next = self.successor()


class NonlinearEuler:
    """crates/eha-core/src/models/nonlinear.rs with tanh(lambda x2) friction, Euler at Ts."""

    def __init__(self, cfg):
        c = PARAM_SETS[cfg["param_set"]] if cfg["param_set"] else [cfg[n] for n in ("a3", "a2", "a11", "a12", "a13", "b")]
        self.a3, self.a2, self.a11, self.a12, self.a13, self.b = c
        self.lam = cfg["tanh_lambda"]
        self.ts = cfg["Ts"]
        self.bvec = np.array([0.0, 0.0, self.b])

    def drift(self, x):
        x2, x3 = x[1], x[2]
        friction = (self.a11 * x2 * x3 + self.a12 * x2 * x2 + self.a13) * math.tanh(self.lam * x2)
        return np.array([x2, x3, -self.a3 * x3 - self.a2 * x2 - friction])

    def step(self, x, u):
        d = self.drift(x)
        d[2] += self.b * u
        return x + d * self.ts

    def jacobian(self, x):
        x2, x3, ts = x[1], x[2], self.ts
        t = math.tanh(self.lam * x2)
        p = self.a11 * x2 * x3 + self.a12 * x2 * x2 + self.a13
        d32 = -self.a2 - (self.a11 * x3 + 2.0 * self.a12 * x2) * t - p * self.lam * (1.0 - t * t)
        d33 = -self.a3 - self.a11 * x2 * t
        return np.array([[1.0, ts, 0.0], [0.0, 1.0, ts], [0.0, ts * d32, 1.0 + ts * d33]])


class Misawa:
    """crates/eha-core/src/control/misawa.rs, E(24)-(28), with K_{k+1} = 0 (gain_feedforward = 0)."""

    def __init__(self, cfg, model):
        self.m = model
        self.c = surface_c(cfg)
        self.beta, self.mu, self.kc = cfg["beta"], cfg["mu"], cfg["dsmc_kc"]
        self.sigma, self.eps = cfg["phi_sigma"], cfg["phi_eps"]
        self.cb = float(self.c @ model.bvec)
        b2 = self.beta * self.beta
        self.base = 0.5 * model.ts * ((1.0 + b2) * self.sigma + 2.0 * b2 * self.eps)
        self.phi_prev = self.base

    def control(self, xhat, xd, xd_next):
        ts, b, cb = self.m.ts, self.beta, self.cb
        b2 = b * b
        s = float(self.c @ (xd - xhat))
        p = float(self.c @ (-self.m.drift(xhat) * ts + (xd_next - xd))) / (ts * cb)
        phi = 0.5 * ts * (cb * (b2 - 1.0) / (2.0 * b2) * self.mu
                          * ((3.0 * b2 + 1.0) * abs(p) + (b2 - 1.0) * p * sat(s, self.phi_prev))
                          + (1.0 + b2) * self.sigma + 2.0 * b2 * self.eps)
        phi = max(phi, self.base)
        u = (b2 + 1.0) / (2.0 * b) * p + ((b2 - 1.0) / (2.0 * b) * abs(p) + b * self.kc / cb) * sat(s, phi)
        self.phi_prev = phi
        return u, s


class InputDisturbance:
    """crates/eha-core/src/estimators/disturbance.rs: the integral input-disturbance estimate."""

    def __init__(self, gain):
        self.gain, self.value = gain, 0.0

    def update(self, c_k, ts_cb):
        if self.gain > 0.0:
            self.value += self.gain * c_k / ts_cb
        return self.value


class ReversalCompensation:
    """crates/eha-core/src/control/friction.rs: the Coulomb impulse at the reference's reversals."""

    def __init__(self, coulomb_acc, samples, b, ts):
        self.coulomb_acc, self.samples, self.b, self.ts = coulomb_acc, max(samples, 1), b, ts
        self.last_sign, self.remaining, self.level = 0.0, 0, 0.0

    def update(self, vd_next):
        s = 1.0 if vd_next > 0.0 else -1.0 if vd_next < 0.0 else 0.0
        if s != 0.0 and s != self.last_sign:
            impulse = self.coulomb_acc * (s - self.last_sign) / self.b
            self.level = impulse / (self.samples * self.ts)
            self.remaining = self.samples
            self.last_sign = s
        if self.remaining > 0:
            self.remaining -= 1
            return self.level
        return 0.0


class Controller:
    """ControllerFilter::step for one pipeline: reference, estimator
    (predict from the second sample on, then correct), control law, then
    the robustness additions (disturbance estimate, reversal feedforward);
    the filter runs on the law's command."""

    def __init__(self, cfg):
        require(cfg, reference=1, velocity_source=1, input_mode=0, gain_feedforward=0)
        self.ref = Periodic(cfg["ref_amplitude"], cfg["ref_period"], cfg["Ts"])
        self.x_prior = np.array([cfg["xhat0_pos"], cfg["xhat0_vel"], cfg["xhat0_acc"]])
        self.x_post = self.x_prior.copy()
        self.k = np.zeros(3)
        self.u_prev = 0.0
        self.first = True
        self.dob = InputDisturbance(cfg["dob_gain"])
        self.friction = ReversalCompensation(cfg["friction_comp"], cfg["friction_comp_samples"],
                                             NonlinearEuler(cfg).b, cfg["Ts"])

    def step(self, z_pos, z_vel):
        xd, xd_next = self.ref.current, self.ref.next
        if not self.first:
            self.predict(self.u_prev)
        self.correct(z_pos, z_vel)
        u_law, s = self.control(xd, xd_next)
        c, ts_cb = self.surface()
        d = self.dob.update(float(c @ self.k), ts_cb)
        ff = self.friction.update(xd_next[1])
        self.u_prev = u_law
        self.first = False
        self.ref.advance()
        return u_law - d + ff, s, self.x_post, self.k, xd


class Smcf(Controller):
    """VSF (crates/eha-core/src/estimators/vsf.rs, H = [1 0 0]) + linear SMC (crates/eha-core/src/control/smc.rs)."""

    def __init__(self, cfg):
        super().__init__(cfg)
        ts = cfg["Ts"]
        a = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.0, -cfg["lin_omega_n2"], -cfg["lin_two_zeta_omega_n"]]])
        self.phi = np.eye(3) + a * ts
        self.g = np.array([0.0, 0.0, cfg["lin_gain"]]) * ts
        self.h = np.array([1.0, 0.0, 0.0])
        self.h_pinv = self.h / (self.h @ self.h)
        self.pinv_col = np.linalg.inv(self.phi) @ self.h_pinv
        self.y = cfg["vsf_y"]
        w = np.array([cfg["vsf_w_pos"], cfg["vsf_w_vel"], cfg["vsf_w_acc"]])
        xi_hat = self.h @ self.phi @ self.h_pinv  # xi~max, delta~max, H~max = 0
        self.f_const = np.abs(self.pinv_col) * ((abs(xi_hat) + 1.0) * cfg["vsf_v"]) + np.abs(np.linalg.inv(self.phi)) @ w
        self.abs_h_phi = np.abs(self.h @ self.phi)
        self.psi_f = cfg["vsf_psi"] if cfg["vsf_psi"] > 0 else float(self.abs_h_phi @ self.f_const)
        self.c = surface_c(cfg)
        self.kc, self.psi_c = cfg["smc_kc"], cfg["smc_psi_c"]
        self.cg_inv = 1.0 / float(self.c @ self.g)

    def predict(self, u):
        self.x_prior = self.phi @ self.x_post + self.g * u

    def correct(self, z_pos, z_vel):
        e = z_pos - self.h @ self.x_prior
        f = np.abs(self.h_pinv) * (self.y * abs(e)) + self.f_const
        self.k = self.pinv_col * (float(self.abs_h_phi @ f) * sat(e, self.psi_f))
        self.x_post = self.x_prior + self.k

    def surface(self):
        return self.c, 1.0 / self.cg_inv

    def control(self, xd, xd_next):
        x = self.x_post
        s = float(self.c @ (xd - x))
        u_eq = self.cg_inv * float(self.c @ (xd_next - self.phi @ x))
        return u_eq - self.cg_inv * s + self.cg_inv * self.kc * sat(s, self.psi_c), s


class Ssmcf(Controller):
    """Revised SVSF (crates/eha-core/src/estimators/svsf.rs) + Misawa's DSMC."""

    def __init__(self, cfg):
        super().__init__(cfg)
        require(cfg, svsf_revised=True)
        self.m = NonlinearEuler(cfg)
        self.law = Misawa(cfg, self.m)
        self.gamma = np.array([cfg["svsf_gamma_pos"], cfg["svsf_gamma_vel"], cfg["svsf_gamma_acc"]])
        self.psi = np.array([cfg["svsf_psi_pos"], cfg["svsf_psi_vel"], cfg["svsf_psi_acc"]])
        self.scale = cfg["svsf_acc_scale"] if cfg["svsf_acc_scale"] > 0 else cfg["Ts"]
        self.e_post = np.zeros(3)
        self.z_prev = None
        self.u_svsf = 0.0

    def predict(self, u):
        self.x_prior = self.m.step(self.x_post, u)
        self.u_svsf = u

    def correct(self, z_pos, z_vel):
        z = np.array([z_pos, z_vel])
        k = np.zeros(3)
        e = z - self.x_prior[:2]
        k[:2] = (np.abs(e) + self.gamma[:2] * np.abs(self.e_post[:2])) * np.clip(e / self.psi[:2], -1.0, 1.0)
        y = None
        if self.z_prev is not None:
            sigma = (z_vel - self.z_prev[1]) / self.m.ts  # C(24)
            y = self.m.step(np.array([self.z_prev[0], self.z_prev[1], sigma]), self.u_svsf)[2]  # C(25)
            ey = y - self.x_prior[2]
            k[2] = self.scale * (abs(ey) + self.gamma[2] * abs(self.e_post[2])) * sat(ey, self.psi[2])
        self.k = k
        self.x_post = self.x_prior + k
        self.e_post = np.array([z_pos - self.x_post[0], z_vel - self.x_post[1],
                                0.0 if y is None else y - self.x_post[2]])
        self.z_prev = z

    def surface(self):
        return self.law.c, self.m.ts * self.law.cb

    def control(self, xd, xd_next):
        return self.law.control(self.x_post, xd, xd_next)


class Ekf:
    """crates/eha-core/src/estimators/ekf.rs with M = 2 (position and velocity measured)."""

    H = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])

    def __init__(self, cfg, model):
        self.m = model
        self.q = np.diag([cfg["ekf_q_pos"], cfg["ekf_q_vel"], cfg["ekf_q_acc"]])
        self.r = np.diag([cfg["ekf_r_pos"], cfg["ekf_r_vel"]])
        self.p = np.eye(3) * cfg["ekf_p0"]
        self.x_prior = np.array([cfg["xhat0_pos"], cfg["xhat0_vel"], cfg["xhat0_acc"]])
        self.x_post = self.x_prior.copy()
        self.k = np.zeros(3)

    def predict(self, u):
        f = self.m.jacobian(self.x_post)  # D(21), at the previous posterior
        self.x_prior = self.m.step(self.x_post, u)
        self.p = f @ self.p @ f.T + self.q  # D(22)

    def correct(self, z_pos, z_vel):
        h = self.H
        innovation = np.array([z_pos, z_vel]) - h @ self.x_prior
        s = h @ self.p @ h.T + self.r
        gain = self.p @ h.T @ np.linalg.inv(s)  # D(23)
        i_kh = np.eye(3) - gain @ h
        self.p = i_kh @ self.p @ i_kh.T + gain @ self.r @ gain.T  # D(24), Joseph form
        self.k = gain @ innovation
        self.x_post = self.x_prior + self.k  # D(25)


class DsmcEkf(Controller):
    def __init__(self, cfg):
        super().__init__(cfg)
        self.m = NonlinearEuler(cfg)
        self.law = Misawa(cfg, self.m)
        self.ekf = Ekf(cfg, self.m)

    def predict(self, u):
        self.ekf.predict(u)

    def correct(self, z_pos, z_vel):
        self.ekf.correct(z_pos, z_vel)
        self.x_post, self.k = self.ekf.x_post, self.ekf.k

    def surface(self):
        return self.law.c, self.m.ts * self.law.cb

    def control(self, xd, xd_next):
        return self.law.control(self.x_post, xd, xd_next)


def filterpy_ekf(cfg):
    """filterpy's ExtendedKalmanFilter on the same Euler model: the user
    supplies the Jacobian F before predict and the state map by overriding
    predict_x; update is filterpy's (Joseph form, like ours)."""
    from filterpy.kalman import ExtendedKalmanFilter

    model = NonlinearEuler(cfg)

    class EulerEkf(ExtendedKalmanFilter):
        def predict_x(self, u=0):
            self.x = model.step(self.x[:, 0], u).reshape(3, 1)

    f = EulerEkf(dim_x=3, dim_z=2)
    f.x = np.array([[cfg["xhat0_pos"]], [cfg["xhat0_vel"]], [cfg["xhat0_acc"]]])
    f.P = np.eye(3) * cfg["ekf_p0"]
    f.Q = np.diag([cfg["ekf_q_pos"], cfg["ekf_q_vel"], cfg["ekf_q_acc"]])
    f.R = np.diag([cfg["ekf_r_pos"], cfg["ekf_r_vel"]])
    h = Ekf.H

    def hj(x):
        return h

    def hx(x):
        return h @ x

    def step(u_prev, z_pos, z_vel, first=False):
        if not first:
            f.F = model.jacobian(f.x[:, 0])
            f.predict(u=u_prev)
        f.update(np.array([[z_pos], [z_vel]]), hj, hx)  # a column, like x
        return f.x[:, 0]

    return step


PEERS = {  # name: (scenario, class)
    "smcf": ("smcf_linear", Smcf),
    "ssmcf": ("default", Ssmcf),
    "dsmc_ekf": ("dsmc_ekf", DsmcEkf),
}


def read_csv(path):
    with open(path) as f:
        names = f.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return {n: data[:, i] for i, n in enumerate(names)}


# ----- check: the ports compute what the Rust step computes -------------------------

def check(csv_dir):
    out = {}
    for name, (scenario, cls) in PEERS.items():
        col = read_csv(os.path.join(csv_dir, f"{scenario}_native.csv"))
        ctl = cls(load_config(scenario))
        n = len(col["z_pos"])
        got = {c: np.empty(n) for c in ("u", "s", "xhat_pos", "xhat_vel", "xhat_acc", "k_pos", "k_vel", "k_acc",
                                        "ref_pos", "ref_vel", "ref_acc")}
        for i in range(n):
            u, s, x, k, xd = ctl.step(float(col["z_pos"][i]), float(col["z_vel"][i]))
            got["u"][i], got["s"][i] = u, s
            for j, a in enumerate(("pos", "vel", "acc")):
                got[f"xhat_{a}"][i], got[f"k_{a}"][i], got[f"ref_{a}"][i] = x[j], k[j], xd[j]
        out[name] = summarise_errors(got, col, n)
    # filterpy's EKF on the DSMC + EKF run: z_k from the CSV, and u_{k-1} the
    # law's command (the filter's input; the CSV's u adds the disturbance
    # estimate and the reversal feedforward), replayed by our port.
    cfg = load_config("dsmc_ekf")
    col = read_csv(os.path.join(csv_dir, "dsmc_ekf_native.csv"))
    step = filterpy_ekf(cfg)
    n = len(col["z_pos"])
    port = DsmcEkf(cfg)
    u_law = np.empty(n)
    for i in range(n):
        port.step(float(col["z_pos"][i]), float(col["z_vel"][i]))
        u_law[i] = port.u_prev
    got = {f"xhat_{a}": np.empty(n) for a in ("pos", "vel", "acc")}
    for i in range(n):
        x = step(float(u_law[i - 1]) if i else 0.0, float(col["z_pos"][i]), float(col["z_vel"][i]), first=i == 0)
        for j, a in enumerate(("pos", "vel", "acc")):
            got[f"xhat_{a}"][i] = x[j]
    out["filterpy_ekf"] = summarise_errors(got, col, n)
    return out


def summarise_errors(got, col, n):
    """Largest |python - rust| per column, relative to the column's largest |value|."""
    errs = {}
    for c, v in got.items():
        scale = float(np.max(np.abs(col[c]))) or 1.0
        errs[c] = float(np.max(np.abs(v - col[c]))) / scale
    worst = max(errs.values())
    return {"samples": n, "max_rel_error": worst, "per_column": errs, "same": worst < 1e-9}


# ----- timing helpers -------------------------------------------------------------------

def timed_reps(fn, reps, n):
    """Per-call ns of `fn(n)` (which runs n calls), repeated; one warm-up first."""
    fn(min(n, 200))
    out = []
    for _ in range(reps):
        t = time.perf_counter_ns()
        fn(n)
        out.append((time.perf_counter_ns() - t) / n)
    return out


def steps(csv_dir, out_path, reps=15, n=2000):
    res = {}
    for name, (scenario, cls) in PEERS.items():
        col = read_csv(os.path.join(csv_dir, f"{scenario}_native.csv"))
        zp, zv = col["z_pos"].tolist(), col["z_vel"].tolist()
        ctl = cls(load_config(scenario))
        state = {"i": 0}

        def run(m, ctl=ctl, zp=zp, zv=zv, state=state):
            i = state["i"]
            for _ in range(m):
                j = i % len(zp)
                ctl.step(zp[j], zv[j])
                i += 1
            state["i"] = i

        res[f"numpy_{name}"] = timed_reps(run, reps, n)
    # EKF alone: our numpy port and filterpy, on the DSMC + EKF run's u and z.
    cfg = load_config("dsmc_ekf")
    col = read_csv(os.path.join(csv_dir, "dsmc_ekf_native.csv"))
    u, zp, zv = col["u"].tolist(), col["z_pos"].tolist(), col["z_vel"].tolist()
    ekf = Ekf(cfg, NonlinearEuler(cfg))
    fp = filterpy_ekf(cfg)
    st = {"numpy": 1, "filterpy": 1}

    def run_numpy(m):
        i = st["numpy"]
        for _ in range(m):
            j = i % len(zp)
            ekf.predict(u[j - 1])
            ekf.correct(zp[j], zv[j])
            i += 1
        st["numpy"] = i

    def run_filterpy(m):
        i = st["filterpy"]
        for _ in range(m):
            j = i % len(zp)
            fp(u[j - 1], zp[j], zv[j])
            i += 1
        st["filterpy"] = i

    res["numpy_ekf_predict_update"] = timed_reps(run_numpy, reps, n)
    res["filterpy_ekf_predict_update"] = timed_reps(run_filterpy, reps, n)
    res["steps_per_rep"] = n
    with open(out_path, "w") as f:
        json.dump(res, f, indent=1)


# ----- FMUs -------------------------------------------------------------------------------

def nullfmu(so, out_dir):
    """Our modelDescription.xml files with the do-nothing binary in place of
    ours: the same importer code path, variables and calls, no work."""
    os.makedirs(out_dir, exist_ok=True)
    for model in ("EhaController", "EhaPlant"):
        with zipfile.ZipFile(os.path.join(FMU_DIR, f"{model}.fmu")) as ours:
            md = ours.read("modelDescription.xml")
        with zipfile.ZipFile(os.path.join(out_dir, f"{model}.fmu"), "w", zipfile.ZIP_DEFLATED) as z:
            z.writestr("modelDescription.xml", md)
            z.write(so, f"binaries/linux64/{model}.so")


def fmpy_bench(null_dir, out_path, reps=15, n=5000, loop_reps=5):
    from eha_fmu import cosim

    res = {}
    ours_dir = FMU_DIR
    # The call triple: setReal(z_pos, z_vel, z_acc) + doStep + getReal(11 outputs).
    units = {"ours": cosim.Unit(os.path.join(ours_dir, "EhaController.fmu"), "controller", {}),
             "null": cosim.Unit(os.path.join(null_dir, "EhaController.fmu"), "controller", {})}
    col = read_csv(os.path.join(ROOT, "out", "bench", "default_native.csv"))
    zs = list(zip(col["z_pos"].tolist(), col["z_vel"].tolist(), col["x_acc"].tolist()))
    ins = [n for n in ("z_pos", "z_vel", "z_acc") if n in units["ours"].vars]
    h = 1e-3
    counters = {"ours": 0, "null": 0}
    triple = {"ours": [], "null": [], "ours_cpu": [], "null_cpu": []}
    for rep in range(reps + 1):
        for key in (("ours", "null") if rep % 2 else ("null", "ours")):
            u = units[key]
            fmu, z_in, c_out = u.fmu, u.refs(ins), u.refs(cosim.CTRL_OUT)
            k = counters[key]
            t0, c0 = time.perf_counter_ns(), time.thread_time_ns()
            for _ in range(n):
                fmu.setReal(z_in, list(zs[k % len(zs)][:len(z_in)]))
                fmu.doStep(currentCommunicationPoint=k * h, communicationStepSize=h)
                fmu.getReal(c_out)
                k += 1
            dt, dc = (time.perf_counter_ns() - t0) / n, (time.thread_time_ns() - c0) / n
            counters[key] = k
            if rep:  # repetition 0 is the warm-up
                triple[key].append(dt)
                triple[f"{key}_cpu"].append(dc)
    for u in units.values():
        u.close()
    res["triple"] = {"steps_per_rep": n, "ours_ns": triple["ours"], "null_ns": triple["null"],
                     "ours_cpu_ns": triple["ours_cpu"], "null_cpu_ns": triple["null_cpu"]}
    # eha_fmu.cosim run(): whole calls, and their loops alone (from the
    # end of the second Unit's set-up to the first close, see `loop_window`).
    loops = {}
    for scenario in ("default", "smcf_linear"):
        sc = cosim.load_scenario(os.path.join(ROOT, "scenarios", f"{scenario}.toml"))
        r = {"ours_run_s": [], "null_run_s": [], "ours_loop_s": [], "null_loop_s": [],
             "ours_loop_cpu_s": [], "null_loop_cpu_s": []}
        for rep in range(loop_reps):
            for key, d in ((("ours", ours_dir), ("null", null_dir)) if rep % 2 == 0
                           else (("null", null_dir), ("ours", ours_dir))):
                t0 = time.perf_counter()
                with loop_window(cosim) as win:
                    rows = cosim.run(sc, fmu_dir=d, progress=False)
                r[f"{key}_run_s"].append(time.perf_counter() - t0)
                r[f"{key}_loop_s"].append(win["end"] - win["start"])
                r[f"{key}_loop_cpu_s"].append(win["cpu_end"] - win["cpu_start"])
        r["steps"] = len(rows)
        loops[scenario] = r
    res["closed_loop"] = loops
    with open(out_path, "w") as f:
        json.dump(res, f, indent=1)


class loop_window:
    """Within the block, cosim.run's loop is timed: from the end of the
    second Unit's set-up (both FMUs instantiated and initialised) to the
    first close(). Times are CLOCK_MONOTONIC seconds, and this thread's CPU
    time (which does not count time other work held the CPU)."""

    def __init__(self, cosim):
        self.cosim, self.win = cosim, {}

    def __enter__(self):
        base, win = self.cosim.Unit, self.win
        self.base = base

        class Timed(base):
            def __init__(self, *a, **k):
                super().__init__(*a, **k)
                win["start"] = time.clock_gettime(time.CLOCK_MONOTONIC)
                win["cpu_start"] = time.thread_time()

            def close(self):
                if "end" not in win:
                    win["end"] = time.clock_gettime(time.CLOCK_MONOTONIC)
                    win["cpu_end"] = time.thread_time()
                super().close()

        self.cosim.Unit = Timed
        return win

    def __exit__(self, *exc):
        self.cosim.Unit = self.base
        return False


def rss_kb():
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    return 0


def scale(seconds):
    from eha_fmu import cosim

    sc = cosim.load_scenario(os.path.join(ROOT, "scenarios", "default.toml"))
    sc["stop_time"] = float(seconds)
    rss0 = rss_kb()
    t0 = time.perf_counter()
    with loop_window(cosim) as win:
        rows = cosim.run(sc, fmu_dir=FMU_DIR, progress=False)
    wall = time.perf_counter() - t0
    print(json.dumps({"mode": "fmpy", "seconds": float(seconds), "steps": len(rows), "total_s": wall,
                      "loop_s": win["end"] - win["start"], "loop_cpu_s": win["cpu_end"] - win["cpu_start"],
                      "rss_before_run_kb": rss0,
                      "trace_kb": rows.nbytes // 1024,
                      "peak_rss_kb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss}))


def profile(scenario, seconds, out_path):
    """One cosim.run and its loop window in CLOCK_MONOTONIC (perf record -k
    CLOCK_MONOTONIC stamps its samples on the same clock)."""
    from eha_fmu import cosim

    sc = cosim.load_scenario(os.path.join(ROOT, "scenarios", f"{scenario}.toml"))
    sc["stop_time"] = float(seconds)
    with loop_window(cosim) as win:
        rows = cosim.run(sc, fmu_dir=FMU_DIR, progress=False)
    with open(out_path, "w") as f:
        json.dump(dict(win, steps=len(rows)), f)


# ----- report -----------------------------------------------------------------------------

def stats(v):
    v = sorted(v)
    return {"min": v[0], "median": float(np.median(v)), "max": v[-1], "n": len(v)}


def fmt_ns(x):
    if x >= 1e6:
        return f"{x / 1e6:.2f} ms"
    if x >= 1e3:
        return f"{x / 1e3:.2f} µs"
    return f"{x:.0f} ns"


def cell(v, f=fmt_ns):
    s = stats(v)
    return f"{f(s['median'])} ({f(s['min'])} – {f(s['max'])})"


def criterion_samples(name):
    p = os.path.join(ROOT, "target", "criterion", name, "new", "sample.json")
    with open(p) as f:
        d = json.load(f)
    return [t / i for t, i in zip(d["times"], d["iters"])]


def machine():
    cpu, cores = "unknown", None
    with open("/proc/cpuinfo") as f:
        text = f.read()
    m = re.search(r"^model name\s*:\s*(.+)$", text, re.M)
    cpu = m.group(1).strip() if m else cpu
    logical = len(re.findall(r"^processor\s*:", text, re.M))
    m = re.search(r"^cpu MHz\s*:\s*(.+)$", text, re.M)
    mhz = m.group(1).strip() if m else "?"
    m = re.search(r"^cpu cores\s*:\s*(\d+)$", text, re.M)
    cores = m.group(1) if m else "?"

    def cmd(*a):
        try:
            return subprocess.run(a, capture_output=True, text=True, cwd=ROOT).stdout.strip()
        except OSError:
            return "?"

    import filterpy
    import fmpy

    dirty = cmd("git", "status", "--porcelain", "--untracked-files=no")
    return {
        "cpu": cpu, "logical": logical, "cores": cores, "mhz": mhz,
        "rustc": cmd("rustc", "--version"), "kernel": platform.release(),
        "python": platform.python_version(), "numpy": np.__version__, "fmpy": fmpy.__version__,
        "filterpy": filterpy.__version__, "commit": cmd("git", "rev-parse", "--short", "HEAD"),
        "dirty": bool(dirty), "load": os.getloadavg(),
    }


def perf_share(d, scenario):
    """Share of the fmpy loop's CPU samples in our binaries (perf, by DSO)."""
    data, window = os.path.join(d, f"perf_{scenario}.data"), os.path.join(d, f"profile_{scenario}.json")
    if not (os.path.exists(data) and os.path.exists(window)):
        return None
    with open(window) as f:
        w = json.load(f)
    out = subprocess.run(["perf", "report", "-i", data, "--time", f"{w['start']:.6f},{w['end']:.6f}",
                          "--sort", "dso", "--stdio", "-q"], capture_output=True, text=True).stdout
    rows = []
    for line in out.splitlines():
        m = re.match(r"\s*([\d.]+)%\s+(\S+)", line)
        if m:
            rows.append((float(m.group(1)), m.group(2)))
    if not rows:
        return None
    ours = sum(p for p, dso in rows if dso in ("EhaController.so", "EhaPlant.so"))
    libm = sum(p for p, dso in rows if dso.startswith("libm"))
    return {"rows": rows[:8], "ours": ours, "libm": libm, "window": w}


def perf_fmi_symbols(d):
    """Where our triple spends its time (perf of `fmi_master triple`)."""
    data = os.path.join(d, "perf_triple.data")
    if not os.path.exists(data):
        return None
    out = subprocess.run(["perf", "report", "-i", data, "--sort", "dso,symbol", "--stdio", "-q"],
                         capture_output=True, text=True).stdout
    rows = []
    for line in out.splitlines():
        m = re.match(r"\s*([\d.]+)%\s+(\S+)\s+\[\.\]\s+(.+?)\s*(-\s+-\s*)?$", line)
        if m and m.group(2) in ("libeha_fmu.so", "libm.so.6", "nullfmu.so") or (m and "fmi_master" in m.group(2)):
            rows.append((float(m.group(1)), m.group(2), m.group(3)))
    return rows


def report(d, out_md):
    mach = machine()
    with open(os.path.join(d, "check.json")) as f:
        chk = json.load(f)
    with open(os.path.join(d, "python_steps.json")) as f:
        py = json.load(f)
    with open(os.path.join(d, "fmi_master.json")) as f:
        nat = json.load(f)
    with open(os.path.join(d, "fmpy.json")) as f:
        fp = json.load(f)
    scale_rows = []
    with open(os.path.join(d, "scale.jsonl")) as f:
        for line in f:
            if line.strip():
                scale_rows.append(json.loads(line))
    with open(os.path.join(d, "allocation.txt")) as f:
        alloc = f.read()
    with open(os.path.join(d, "timing.json")) as f:
        timing = json.load(f)
    med = lambda v: stats(v)["median"]
    L = []
    w = L.append
    w("# Performance")
    w("")
    w("Generated by `scripts/bench.sh` (issue 6): every figure below comes from one run of that script, on")
    w("one machine, with the compared programs run side by side in that run; ratios are computed from")
    w("figures of the same run. Do not edit by hand: re-run the script.")
    w("")
    w("## Machine")
    w("")
    w(f"* CPU: {mach['cpu']}, {mach['logical']} logical CPUs ({mach['cores']} cores per socket as "
      f"/proc/cpuinfo reports them), {mach['mhz']} MHz")
    w(f"* {mach['rustc']}; Linux {mach['kernel']}; Python {mach['python']}, numpy {mach['numpy']}, "
      f"fmpy {mach['fmpy']}, filterpy {mach['filterpy']}")
    try:
        with open(os.path.join(d, "git.txt")) as f:
            git = f.read().split("\n")
        commit, changed = git[0].strip(), [ln[3:].strip() for ln in git[1:] if ln.strip()]
    except OSError:
        commit, changed = mach["commit"], []
    w(f"* source: commit {commit} at the start of the run"
      + (f", with changes in the work tree to {', '.join(changed)}" if changed else ", clean work tree"))
    w(f"* load average (1 / 5 / 15 min) at the start of the run: {timing.get('load_start', '?').replace(' ', ' / ')},"
      f" at the end: {mach['load'][0]:.2f} / {mach['load'][1]:.2f} / {mach['load'][2]:.2f};")
    w("  the machine is shared with other work (a load above the number of CPUs means the benchmarks")
    w("  competed for them), so repeated runs vary —")
    w("  read the min – max ranges, not only the medians.")
    w(f"* script wall time: {timing['total_s']:.0f} s")
    w("")
    w("Each cell: **median (min – max)** over repetitions. Native steps: criterion's 100 samples (each the")
    w("mean of many iterations). Everything else: the stated number of repetitions of a fixed number of")
    w("steps (the first, warm-up repetition is dropped).")
    w("")

    # 1. per step
    w("## 1. One control step: native vs the Python peers")
    w("")
    w("The native `peer_*` benchmarks (benches/step.rs) and the Python peers (benches/python/peers.py)")
    w("replay the same measurements: those of `target/release/eha run` on the scenario named (its CSV),")
    w("so every step does the work of that closed loop. The numpy ports were written from the Rust")
    w("sources and checked against the CSV on every sample of the 8 s run (below). The numpy ports skip")
    w("the unused model-reference velocity the Rust step also computes, which favours them slightly.")
    w("")
    rows = [
        ("SMCF (VSF + linear SMC), smcf_linear", "peer_smcf_step", "numpy_smcf", None),
        ("SSMCF (revised SVSF + Misawa DSMC), default", "peer_ssmcf_step", "numpy_ssmcf", None),
        ("DSMC + EKF, dsmc_ekf", "peer_dsmc_ekf_step", "numpy_dsmc_ekf", None),
        ("EKF alone, predict + update (dsmc_ekf)", "peer_ekf_predict_update", "numpy_ekf_predict_update",
         "filterpy_ekf_predict_update"),
    ]
    w("| step | native (criterion) | numpy port | numpy / native | filterpy EKF | filterpy / native |")
    w("|---|---|---|---|---|---|")
    per_step = {}
    for label, rn, pn, fpn in rows:
        r = criterion_samples(rn)
        p = py[pn]
        ratio = med(p) / med(r)
        worst = min(p) / max(r)
        per_step[rn] = (med(r), ratio, worst, min(r))
        fcell = fratio = "—"
        if fpn:
            fcell = cell(py[fpn])
            fratio = f"{med(py[fpn]) / med(r):.0f}× (worst {min(py[fpn]) / max(r):.0f}×)"
            per_step[rn] = (med(r), min(ratio, med(py[fpn]) / med(r)), min(worst, min(py[fpn]) / max(r)), min(r))
        w(f"| {label} | {cell(r)} | {cell(p)} | {ratio:.0f}× (worst {worst:.0f}×) | {fcell} | {fratio} |")
    w("")
    w("\"worst\" pairs the fastest Python repetition with the slowest native sample. The existing")
    w("benchmarks of benches/step.rs, same run (constant or synthetic inputs):")
    w("")
    w("| benchmark | time per iteration |")
    w("|---|---|")
    for b in ("vsf_step", "svsf_revised_step", "ekf_step", "smcf_step", "ssmcf_step", "dsmc_ekf_step",
              "closed_loop_step_ssmcf_nonlinear_rk4"):
        try:
            w(f"| `{b}` | {cell(criterion_samples(b))} |")
        except OSError:
            w(f"| `{b}` | (not run) |")
    w("")
    w(f"Python peers: {py['steps_per_rep']} steps per repetition, {len(py['numpy_smcf'])} repetitions.")
    w("")
    w("**Same numbers.** Largest |Python − Rust| over every sample, relative to the column's largest |value|")
    w("(columns u, s, x̂, K, x_d; filterpy: x̂):")
    w("")
    w("| peer | samples | max relative difference | same (< 1e-9) |")
    w("|---|---|---|---|")
    for k, v in chk.items():
        w(f"| {k} | {v['samples']} | {v['max_rel_error']:.1e} | {'yes' if v['same'] else '**no**'} |")
    w("")
    met_time = all(v[0] <= 200 for v in per_step.values())
    met_ratio = all(v[1] >= 100 for v in per_step.values())
    w("**Target: native step ≤ 200 ns and ≥ 100× faster than the Python peers.**")
    for rn, (t, ratio, _worst, _) in per_step.items():
        w(f"* `{rn}`: {t:.0f} ns — {'≤' if t <= 200 else '**>**'} 200 ns; slowest-peer ratio {ratio:.0f}× "
          f"({'met' if ratio >= 100 else '**not met**'})")
    met_for = [k.replace("peer_", "") for k, v in per_step.items() if v[0] <= 200]
    missed = [k.replace("peer_", "") for k, v in per_step.items() if v[0] > 200]
    w("* ≤ 200 ns: " + (f"**met** for {', '.join(met_for)}" if met_for else "")
      + ("; " if met_for and missed else "") + (f"**not met** for {', '.join(missed)}" if missed else "")
      + f". ≥ 100×: **{'met' if met_ratio else 'not met'}** for every step.")
    w("")

    # 2. FMI call cost
    t = nat["triple"]
    core, ours, null = med(t["core_ns"]), med(t["ours_ns"]), med(t["null_ns"])
    over = ours - core
    per_rep = [(o - c) / n for o, c, n in zip(t["ours_ns"], t["core_ns"], t["null_ns"])]
    raw_rep = [o / n for o, n in zip(t["ours_ns"], t["null_ns"])]
    ft = fp["triple"]
    f_ours, f_null = med(ft["ours_ns"]), med(ft["null_ns"])
    w("## 2. FMI call cost: our controller FMU vs a do-nothing FMU")
    w("")
    w("One call triple = `fmi2SetReal` (z_pos, z_vel, z_acc) + `fmi2DoStep` (h = Ts: one controller")
    w("sample) + `fmi2GetReal` (the 11 outputs eha_fmu.cosim reads), on the measurements of a recorded")
    w("default closed loop (SSMCF). The null FMU (benches/nullfmu/nullfmu.c, built by the script with")
    w("gcc -O2) copies values in and out of an array and does nothing else. *Overhead* of our FMU = (our")
    w("triple) − (our pure core step, `ControllerFilter::step_with` on the same inputs, same process):")
    w("what the FMI layer and adapter add. Native master: benches/fmi_master.rs (dlopen, C ABI),")
    w(f"{t['steps_per_rep']} triples per repetition, {len(t['ours_ns'])} repetitions interleaved. fmpy:")
    w(f"FMU2Slave's setReal / doStep / getReal, {ft['steps_per_rep']} per repetition, {len(ft['ours_ns'])} repetitions.")
    w("The *thread CPU time* rows time the same repetitions by the CPU time of the calling thread, which")
    w("does not count the time other work on the machine held the CPU.")
    w("")
    w("| master | our FMU triple | pure core step | overhead (ours − core) | null FMU triple | raw ratio ours / null | overhead ratio (ours − core) / null |")
    w("|---|---|---|---|---|---|---|")
    w(f"| native (C ABI) | {cell(t['ours_ns'])} | {cell(t['core_ns'])} | {fmt_ns(over)} | {cell(t['null_ns'])} | "
      f"{ours / null:.1f}× (per repetition {min(raw_rep):.1f} – {max(raw_rep):.1f}) | "
      f"{over / null:.1f}× (per repetition {min(per_rep):.1f} – {max(per_rep):.1f}) |")
    cc, oc, nc = med(t["core_cpu_ns"]), med(t["ours_cpu_ns"]), med(t["null_cpu_ns"])
    w(f"| native, thread CPU time | {cell(t['ours_cpu_ns'])} | {cell(t['core_cpu_ns'])} | {fmt_ns(oc - cc)} | "
      f"{cell(t['null_cpu_ns'])} | {oc / nc:.1f}× | {(oc - cc) / nc:.1f}× |")
    w(f"| fmpy | {cell(ft['ours_ns'])} | {fmt_ns(core)} (native) | {fmt_ns(f_ours - core)} | {cell(ft['null_ns'])} | "
      f"{f_ours / f_null:.2f}× | {(f_ours - core) / f_null:.2f}× |")
    fc_o, fc_n = med(ft["ours_cpu_ns"]), med(ft["null_cpu_ns"])
    w(f"| fmpy, thread CPU time | {cell(ft['ours_cpu_ns'])} | {fmt_ns(cc)} (native) | {fmt_ns(fc_o - cc)} | "
      f"{cell(ft['null_cpu_ns'])} | {fc_o / fc_n:.2f}× | {(fc_o - cc) / fc_n:.2f}× |")
    w("")
    if "ours_get_ns" in t:
        og, ng, os_, ns_ = (med(t[k]) for k in ("ours_get_ns", "null_get_ns", "ours_set_ns", "null_set_ns"))
        w("The triple's calls one at a time, on the same instances and in the same repetitions (each alone")
        w(f"{t['steps_per_rep']} times; the doStep row is the triple's overhead minus our Get and Set alone):")
        w("")
        w("| call | ours | null FMU | ours − null |")
        w("|---|---|---|---|")
        w(f"| `fmi2GetReal`, 11 outputs | {cell(t['ours_get_ns'])} | {cell(t['null_get_ns'])} | {fmt_ns(og - ng)} |")
        w(f"| `fmi2SetReal` (z_pos, z_vel, z_acc) | {cell(t['ours_set_ns'])} | {cell(t['null_set_ns'])} | {fmt_ns(os_ - ns_)} |")
        w(f"| `fmi2DoStep` above the pure core step | {fmt_ns(over - og - os_)} | "
          f"{fmt_ns(null - ng - ns_)} (whole call) | {fmt_ns(over - og - os_ - (null - ng - ns_))} |")
        w("")
    abl = os.path.join(d, "ablation", "ablation.json")
    if os.path.exists(abl):
        a = json.load(open(abl))
        rows = a["rows"]
        base = rows[0]["overhead_ns"]
        alone = next(r for r in rows if r["switches"] == ["NO_CORE"])
        in_situ = rows[0]["triple_ns"] - alone["triple_ns"]
        w("What the overhead is made of *inside the loop* (scripts/bench_ablation.sh: the same triple on a")
        w("scratch build of this commit with benches/ablation/switches.patch, whose environment switches each")
        w("remove one part of our path; never in a shipped library). A call's cost alone is not what the loop")
        w(f"pays for it. Median of {a['runs']} runs of 10 repetitions (min – max over the runs: one run's")
        w("load is not the next one's), one row per switch set, the sets' order rotated from run to run:")
        w("")
        w("| removed from our path | overhead | × null triple | change |")
        w("|---|---|---|---|")
        for r in rows:
            if r["switches"] == ["NO_CORE"]:
                continue
            spread = r.get("overhead_runs_ns", [r["overhead_ns"]])
            w(f"| {r['set']} | {r['overhead_ns']:.1f} ns ({min(spread):.1f} – {max(spread):.1f}) | "
              f"{r['overhead_ns'] / r['null_ns']:.2f}× | {r['overhead_ns'] - base:+.1f} ns |")
        w("")
        w(f"Our path without the core step costs {fmt_ns(alone['triple_ns'])} "
          f"({alone['triple_ns'] / alone['null_ns']:.2f}× the null triple), and the core step inside the loop")
        w(f"{fmt_ns(in_situ)} against {fmt_ns(rows[0]['core_ns'])} natively. The last row keeps only the three")
        w("calls, the copy of the inputs and the core step: that floor, with no check and no output read, is")
        w(f"{rows[-1]['overhead_ns'] / rows[-1]['null_ns']:.2f}× the null triple.")
        w("")
    w(f"The FMU computes exactly what the core computes (outputs compared after every repetition: "
      f"{'identical' if t['fmu_equals_core'] else '**different**'}).")
    w("")
    met_fmi = over / null <= FMI_OVERHEAD_TARGET
    w(f"**Target: overhead within {FMI_OVERHEAD_TARGET:g}× of the do-nothing FMU's triple — {'met' if met_fmi else 'not met'}** with the")
    w(f"native master: our FMI layer adds {fmt_ns(over)} per triple where the null FMU's whole triple costs")
    w(f"{fmt_ns(null)} ({over / null:.1f}×). Under fmpy the ctypes marshalling dominates both, so the")
    w(f"overhead ratio there is {(f_ours - core) / f_null:.2f}× "
      f"({'within' if (f_ours - core) / f_null <= FMI_OVERHEAD_TARGET else 'outside'} {FMI_OVERHEAD_TARGET:g}×).")
    sym = perf_fmi_symbols(d)
    if sym:
        w("")
        w("Where our triple's time goes (perf, `fmi_master triple`, share of all samples of that run, which")
        w("also runs the core step and the null FMU; top entries):")
        w("")
        w("| share | object | symbol |")
        w("|---|---|---|")
        for p, dso, s_ in sym[:14]:
            dso = "fmi_master (native core step)" if dso.startswith("fmi_master") else dso
            w(f"| {p:.1f} % | {dso} | `{s_}` |")
        lib = [(p, s_) for p, dso, s_ in sym if dso == "libeha_fmu.so"]
        layer = sum(p for p, s_ in lib if "fmi::" in s_ or s_.startswith("fmi2") or "panicking" in s_
                    or "catch_unwind" in s_)
        adapter = sum(p for p, s_ in lib if "fmus::" in s_)
        total = sum(p for p, _ in lib)
        if total:
            w("")
            w(f"Of the samples in libeha_fmu.so ({total:.1f} % of the run): FMI layer (`eha_fmu::fmi2`, the")
            w(f"`fmi2*` exports) {100 * layer / total:.0f} %, adapter (`eha_fmu::fmus`) {100 * adapter / total:.0f} %,")
            w(f"numerical core {100 * (total - layer - adapter) / total:.0f} % (libm, called by the core, is listed apart).")
            top = max((r for r in lib if "fmi::" in r[1] or "fmus::" in r[1] or r[1].startswith("fmi2")),
                      default=None)
            if top:
                w(f"The largest FMI-side item is `{top[1]}` ({top[0]:.1f} % of the run).")
    w("")

    # 3. closed loop
    w("## 3. Closed-loop throughput")
    w("")
    w("Closed-loop steps per second and real-time factor (simulated time / wall time) at Ts = 1 ms. The")
    w("native master runs the Gauss–Seidel order of eha_fmu.cosim over both FMUs through the C ABI;")
    w("the fmpy master is `eha_fmu.cosim run` (its per-step figure times the loop alone, from the end")
    w("of the second FMU's initialisation to the first `close`). Null rows: the same masters over two")
    w("null FMUs (our modelDescription.xml files with the null binary: the masters' own floor).")
    w("")
    w("| scenario | loop | time per step | steps/s (median) | real-time factor | CPU time per step |")
    w("|---|---|---|---|---|---|")
    thr = {}
    for sc, r in nat["closed_loop"].items():
        f = fp["closed_loop"][sc]
        n = f["steps"]
        fo = [a / n * 1e9 for a in f["ours_loop_s"]]
        fn = [a / n * 1e9 for a in f["null_loop_s"]]
        fo_c = [a / n * 1e9 for a in f["ours_loop_cpu_s"]]
        fn_c = [a / n * 1e9 for a in f["null_loop_cpu_s"]]
        for label, v, c in (("native `Loop::step`", r["native_ns"], r["native_cpu_ns"]),
                            ("native master, our FMUs", r["master_ours_ns"], r["master_ours_cpu_ns"]),
                            ("native master, null FMUs", r["master_null_ns"], r["master_null_cpu_ns"]),
                            ("fmpy `cosim.run`, our FMUs", fo, fo_c), ("fmpy `cosim.run`, null FMUs", fn, fn_c)):
            m = med(v)
            thr[(sc, label)] = m
            thr[(sc, label, "cpu")] = med(c)
            w(f"| {sc} | {label} | {cell(v)} | {1e9 / m:,.0f} | {1e6 / m:,.0f} | {fmt_ns(med(c))} |")
        w(f"| {sc} | fmpy `cosim.run` whole call ({n} steps, incl. set-up) | "
          f"{cell(f['ours_run_s'], lambda x: f'{x:.3f} s')} | | set-up (extract, load, "
          f"instantiate) {1e3 * med([a - b for a, b in zip(f['ours_run_s'], f['ours_loop_s'])]):.0f} ms | |")
    w("")
    same = all(r["fmu_equals_native"] for r in nat["closed_loop"].values())
    w(f"The native master's trajectory equals the native loop's bit for bit (checked after every repetition: "
      f"{'yes' if same else '**no**'}).")
    w("")
    d_nat = thr[("default", "native master, our FMUs")]
    l_nat = thr[("smcf_linear", "native master, our FMUs")]
    w("**Target: native master ≥ 1e6 steps/s** — default scenario (SSMCF, nonlinear plant with 10 RK4")
    w(f"substeps): {1e9 / d_nat:,.0f} steps/s, **{'met' if d_nat <= 1000 else 'not met'}**; smcf_linear (SMCF,")
    w(f"linear plant, exact ZOH): {1e9 / l_nat:,.0f} steps/s, **{'met' if l_nat <= 1000 else 'not met'}**.")
    w("")
    # share of our libraries in the fmpy master
    w("**Share of our libraries in the fmpy master**, three ways:")
    w("")
    w("* *native cost*: (native master over our FMUs − over null FMUs) / fmpy time per step, i.e. what")
    w("  the same calls cost when made from native code;")
    w("* *null substitution*: (fmpy over ours − fmpy over null FMUs) / fmpy over ours (a difference of")
    w("  two noisy figures);")
    w("* *perf*: CPU samples of one 30000-step `cosim.run`, restricted to its loop's time window, in")
    w("  EhaController.so + EhaPlant.so (our binary as fmpy extracts it); + libm counts all of libm too")
    w("  (our tanh/exp calls land there, but Python uses it as well).")
    w("")
    w("| scenario | native cost | null substitution | perf | perf + libm |")
    w("|---|---|---|---|---|")
    shares, perf_tables = {}, {}
    for sc in nat["closed_loop"]:
        f = fp["closed_loop"][sc]
        fo = med(f["ours_loop_s"]) / f["steps"] * 1e9
        fnull = med(f["null_loop_s"]) / f["steps"] * 1e9
        native_calls = thr[(sc, "native master, our FMUs")] - thr[(sc, "native master, null FMUs")]
        est = [100 * native_calls / fo, 100 * (fo - fnull) / fo]
        ps = perf_share(d, sc)
        if ps:
            est += [ps["ours"], ps["ours"] + ps["libm"]]
            perf_tables[sc] = ps
        cells = [f"{e:.1f} %" for e in est] + ["(no perf)"] * (4 - len(est))
        w(f"| {sc} | " + " | ".join(cells) + " |")
        shares[sc] = max(e for i, e in enumerate(est) if i != 1)  # the null substitution is the noisiest
    w("")
    for sc, ps in perf_tables.items():
        w(f"perf, {sc}, loop window ({ps['window']['steps']} steps): " +
          ", ".join(f"{dso} {p:.1f} %" for p, dso in ps["rows"]) + ".")
        w("")
    met_share = {sc: v < 5 for sc, v in shares.items()}
    w("**Target: our libraries < 5 % of the fmpy master's time** (judged on the largest of the native-cost")
    w("and perf estimates): " + "; ".join(f"{sc} **{'met' if ok else 'not met'}** ({shares[sc]:.1f} %)"
                                          for sc, ok in met_share.items()) + ".")
    w("")

    # 4. scaling
    w("## 4. Scaling with simulated time; memory; allocations")
    w("")
    w("Default scenario, each run in its own process (so peak RSS is that run's), 3 repetitions of each.")
    w("Wall time of the loop alone (after set-up; for fmpy the `cosim.run` loop window as in section 3,")
    w("with the whole call beside it). fmpy's `cosim.run` keeps its result array (17 columns × 8 bytes")
    w("per step) in memory, so its RSS grows by that array and nothing else.")
    w("")
    w("| loop | simulated | steps | wall time (loop) | per step, wall | per step, CPU | whole call | peak RSS | RSS growth |")
    w("|---|---|---|---|---|---|---|---|---|")
    groups = {}
    for r in scale_rows:
        groups.setdefault((r["mode"], r["seconds"]), []).append(r)
    order = {"native": 0, "master": 1, "fmpy": 2}
    per_step_scale = {}
    for (mode, secs), rs in sorted(groups.items(), key=lambda kv: (order[kv[0][0]], kv[0][1])):
        walls = [r["loop_s"] for r in rs]
        ps_ = [x / rs[0]["steps"] * 1e9 for x in walls]
        pc = [r["loop_cpu_s"] / rs[0]["steps"] * 1e9 for r in rs]
        per_step_scale.setdefault(mode, []).append(med(pc))
        rss = max(r["peak_rss_kb"] for r in rs)
        if mode == "fmpy":
            g = max(r["peak_rss_kb"] - r["rss_before_run_kb"] for r in rs)
            growth = f"{g / 1024:.1f} MiB (set-up, loop and result array of {rs[0]['trace_kb'] / 1024:.1f} MiB)"
        else:
            growth = f"{max(r['rss_after_loop_kb'] - r['rss_before_loop_kb'] for r in rs)} KiB during the loop"
        label = {"native": "native `Loop::step`", "master": "native master, our FMUs", "fmpy": "fmpy `cosim.run`"}[mode]
        w(f"| {label} | {secs:g} s | {rs[0]['steps']} | {cell(walls, lambda x: f'{x:.3f} s')} | {fmt_ns(med(ps_))} | "
          f"{fmt_ns(med(pc))} | {med([r['total_s'] for r in rs]):.3f} s | {rss / 1024:.1f} MiB | {growth} |")
    w("")
    lin = []
    for mode, v in sorted(per_step_scale.items(), key=lambda kv: order[kv[0]]):
        lin.append(f"{mode} {max(v) / min(v):.2f}×")
    w("Linear in steps if the per-step time is the same for 1, 10 and 100 s. Largest / smallest median")
    w("CPU time per step (CPU time of the looping thread, which unlike wall time does not count the time")
    w("other work held the CPU): " + ", ".join(lin) + ".")
    w("")
    alloc_ok = "test result: ok" in alloc
    m = re.findall(r"^test (\S+) \.\.\. (\w+)", alloc, re.M)
    w(f"**Heap allocations per step: {'zero' if alloc_ok else 'NOT shown to be zero'}** — `cargo test --release --test")
    w("allocation` (tests/allocation.rs: a counting global allocator around 2000 closed-loop steps of every")
    w("algorithm, natively and through the FMU adapters' set/doStep/get), run by this script:")
    w("")
    for name, res in m:
        w(f"* `{name}`: {res}")
    w("")
    w("## Targets")
    w("")
    w("Verdicts on the medians of this run; the best repetition (least disturbed by other work on the")
    w("machine) is shown beside them.")
    w("")
    w("| target | result (medians) | best repetition |")
    w("|---|---|---|")
    w(f"| native step ≤ 200 ns | {'met' if met_time else 'partly met'}: "
      + ", ".join(f"{k.replace('peer_', '')} {v[0]:.0f} ns ({'met' if v[0] <= 200 else 'not met'})"
                  for k, v in per_step.items()) + " | "
      + ", ".join(f"{k.replace('peer_', '')} {v[3]:.0f} ns" for k, v in per_step.items()) + " |")
    w(f"| ≥ 100× faster than the Python peers | {'met' if met_ratio else 'not met'}: slowest-peer ratios "
      + ", ".join(f"{v[1]:.0f}×" for v in per_step.values()) + " | worst pairing "
      + ", ".join(f"{v[2]:.0f}×" for v in per_step.values()) + " |")
    w(f"| FMI overhead within {FMI_OVERHEAD_TARGET:g}× of a null FMU's triple (native master) | {'met' if met_fmi else 'not met'}: "
      f"{over / null:.1f}× (raw {ours / null:.1f}×) | "
      f"{(min(t['ours_ns']) - min(t['core_ns'])) / min(t['null_ns']):.1f}× "
      f"(raw {min(t['ours_ns']) / min(t['null_ns']):.1f}×), from the fastest repetition of each |")
    best = {sc: min(r["master_ours_ns"]) for sc, r in nat["closed_loop"].items()}
    w(f"| native master ≥ 1e6 steps/s | default {'met' if d_nat <= 1000 else 'not met'} ({1e9 / d_nat:,.0f}/s); "
      f"smcf_linear {'met' if l_nat <= 1000 else 'not met'} ({1e9 / l_nat:,.0f}/s) | "
      + "; ".join(f"{sc} {1e9 / v:,.0f}/s" for sc, v in best.items()) + " |")
    w("| our libraries < 5 % of the fmpy master | " + "; ".join(
        f"{sc} {'met' if good else 'not met'} ({shares[sc]:.1f} %)" for sc, good in met_share.items()) + " | |")
    w(f"| zero heap allocations per step | {'met' if alloc_ok else 'not met'} (tests/allocation.rs) | |")
    w("")
    with open(out_md, "w") as f:
        f.write("\n".join(L))


def main():
    global FMU_DIR
    a = sys.argv[1:]
    if len(a) >= 2 and a[0] == "--fmu":
        FMU_DIR, a = os.path.abspath(a[1]), a[2:]
    if not a:
        raise SystemExit(__doc__)
    cmd = a[0]
    if cmd == "check":
        res = check(a[1])
        with open(os.path.join(a[1], "check.json"), "w") as f:
            json.dump(res, f, indent=1)
        for k, v in res.items():
            print(f"{k:>14}: {v['samples']} samples, max relative difference {v['max_rel_error']:.1e}"
                  f" ({'same' if v['same'] else 'DIFFERENT'})")
        if not all(v["same"] for v in res.values()):
            raise SystemExit("a Python port does not compute what the Rust step computes")
    elif cmd == "steps":
        steps(a[1], a[2])
    elif cmd == "nullfmu":
        nullfmu(a[1], a[2])
    elif cmd == "fmpy":
        fmpy_bench(a[1], a[2])
    elif cmd == "scale":
        scale(a[1])
    elif cmd == "profile":
        profile(a[1], a[2], a[3])
    elif cmd == "report":
        report(a[1], a[2])
    else:
        raise SystemExit(__doc__)


if __name__ == "__main__":
    main()
