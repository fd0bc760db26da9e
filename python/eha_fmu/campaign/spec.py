"""Uncertainty campaigns as data: parse and validate a campaign TOML file and
expand it into runs (base scenario + overrides), before anything runs.

A campaign file (scenarios/campaigns/*.toml):

    name = "reduced_box"                 # default: the file name
    description = "..."
    base = "../default.toml"             # base scenario, relative to this file
    stop_time = 8.0                      # optional: overrides the base's
    master = "gauss-seidel"              # or "jacobi", or a list of both (crossed)
    algorithms = ["ssmcf", "pid"]        # optional: controller.algorithm, crossed
    reference = "periodic"               # optional: periodic | sine | quasi-step | constant
    noise = "low"                        # optional: none | low (the base's) | a number (x the base's bounds)

    [fixed]                              # overrides of every run
    plant = { model = 3, stiction = true }

    [cross]                              # further factors crossed with the design
    "controller.dsmc_kc" = [20.0, 60.0]

    [uncertain]                          # by FMU variable name, SECTION.NAME
    "plant.a2" = { relative = [0.8, 1.2] }     # x the nominal (the base's value in effect)
    "plant.u_max" = { range = [5000.0, 10000.0] }   # absolute; log = true samples log-uniformly
    "plant.stiction" = { choices = [true, false] }  # integers and booleans: choices only

    [design]
    plan = "lhs"                         # corners | grid | lhs | sobol | saltelli | nominal
    n = 64                               # lhs, sobol: points; saltelli: base samples
    seed = 1                             # lhs, sobol, saltelli
    levels = 3                           # grid: levels per continuous parameter
    include_nominal = true               # prepend the nominal point
    include_corners = false              # lhs, sobol: append every corner

Every error names the key it is about. The nominal values, the parameter
types and the ranges the FMUs accept come from the core's parameter tables
(`eha campaign --describe`, `eha campaign --check`), the names also from the
FMUs' modelDescription.xml.
"""
import hashlib
import itertools
import json
import math
import os
import subprocess
import tempfile
import tomllib
import xml.etree.ElementTree as ET
from typing import Any

import numpy as np

from eha_fmu import paths

ROOT = paths.root()
SECTIONS = {"controller": "EhaController", "plant": "EhaPlant"}
PLANS = ("corners", "grid", "lhs", "sobol", "saltelli", "nominal")
MASTERS = ("gauss-seidel", "jacobi")
ALGORITHMS = {"smcf": 1, "ssmcf": 2, "smc_kf": 3, "dsmc_ekf": 4, "pid": 5, "spc": 6, "dsmc_full_state": 7}
REFERENCES = {"external": 0, "periodic": 1, "sine": 2, "quasi-step": 3, "constant": 4}
NOISE_BOUNDS = ("w_pos", "w_vel", "w_acc", "v_pos", "v_vel")
COEFFS = ("a3", "a2", "a11", "a12", "a13", "b")
MAX_RUNS = 1_000_000

# Which configuration reads a parameter, from the parameter descriptions:
# varying a parameter no run reads would be ignored silently, so it is an
# error. Parameters not listed here are read by every configuration.
PLANT_MODEL_READS = {  # plant.model -> parameters only that model reads
    1: {"lin_omega_n2", "lin_two_zeta_omega_n", "lin_gain"},
    2: {"param_set", *COEFFS, "friction", "tanh_lambda"},
    3: {"mass", "area", "displacement", "volume", "bulk_modulus", "leakage", "a1f", "a2f", "a3f", "stiction"},
}
CONTROLLER_ALGORITHM_READS = {  # controller parameter -> algorithms that read it
    **{n: {1, 3} for n in ("lin_omega_n2", "lin_two_zeta_omega_n", "lin_gain", "smc_kc", "smc_psi_c")},
    **{n: {2, 4, 7} for n in ("param_set", *COEFFS, "tanh_lambda", "beta", "mu", "dsmc_kc", "phi_sigma",
                              "phi_eps")},
    **{n: {2, 4} for n in ("gain_feedforward", "velocity_source")},
    **{n: {1} for n in ("vsf_y", "vsf_w_pos", "vsf_w_vel", "vsf_w_acc", "vsf_v", "vsf_psi")},
    **{n: {2} for n in ("svsf_gamma_pos", "svsf_gamma_vel", "svsf_gamma_acc", "svsf_psi_pos", "svsf_psi_vel",
                        "svsf_psi_acc", "svsf_revised", "svsf_acc_scale")},
    **{n: {3, 4} for n in ("ekf_p0", "ekf_q_pos", "ekf_q_vel", "ekf_q_acc", "ekf_r_pos", "ekf_r_vel")},
    **{n: {5} for n in ("pid_kp", "pid_ki", "pid_kd", "pid_filter_hz")},
    **{n: {6} for n in ("spc_p_far", "spc_p_near", "spc_threshold")},
}


class CampaignError(ValueError):
    """A campaign file that cannot run; the message names the key."""


def describe(scenario_path):
    """The core's view of a scenario: every parameter's type, value, value in effect."""
    r = subprocess.run([paths.eha_bin(), "campaign", "--describe", scenario_path], capture_output=True, text=True)
    if r.returncode != 0:
        raise CampaignError(f"base: {r.stderr.strip()}")
    return json.loads(r.stdout)


def fmu_variables(section, fmu_dir=None):
    """Parameter names and types of an FMU (its modelDescription.xml)."""
    model = SECTIONS[section]
    fmu = os.path.join(fmu_dir or os.path.join(ROOT, "fmu"), f"{model}.fmu")
    if os.path.exists(fmu):
        from fmpy import read_model_description
        md = read_model_description(fmu)
        return {v.name: (v.causality, v.type) for v in md.modelVariables}
    path = os.path.join(ROOT, "modelDescription", f"{model}.xml")
    out = {}
    for sv in ET.parse(path).getroot().iter("ScalarVariable"):
        ty = next(c.tag for c in sv if c.tag in ("Real", "Integer", "Boolean", "String"))
        out[sv.get("name")] = (sv.get("causality", "local"), ty)
    return out


def foreign_components(base, fmu_dir=None):
    """The base scenario's foreign components (section -> eha_fmu.components.Component), checked."""
    from eha_fmu import components
    from eha_fmu.cosim import load_scenario
    try:
        sc = load_scenario(base)
        if not sc.get("fmus"):
            return {}
        comps = components.components(sc, fmu_dir)
        components.connections(comps)
    except components.Mismatch as e:
        raise CampaignError(f"base: {e}") from None
    foreign = {s: c for s, c in comps.items() if not c.ours}
    if "load" in comps:
        raise CampaignError("base: a campaign varies the controller and the plant; a base with a load FMU "
                            "is not supported by campaigns yet")
    return foreign


def foreign_table(comp):
    """A foreign FMU's settable variables as the core's table and as fmu_variables gives them."""
    core, names = {}, {}
    for v in comp.md.modelVariables:
        from eha_fmu.components import kind
        ty = kind(v)
        names[v.name] = ("parameter" if v.causality in ("parameter", "structuralParameter") else v.causality, ty)
        if v.causality not in ("parameter", "structuralParameter") or ty not in ("Real", "Integer", "Boolean"):
            continue
        start = v.start
        value = (float(start) if ty == "Real" else int(start) if ty == "Integer"
                 else start in ("true", "1")) if start is not None else None
        core[v.name] = {"type": ty, "value": value, "effective": value}
    # our names through the map
    for ours, theirs in comp.mapping.items():
        if theirs in core:
            core[ours], names[ours] = core[theirs], names[theirs]
    return core, names


def _toml(doc):
    """A scenario dict as TOML: top-level scalars, then one table per section."""
    def val(v):
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, str):
            return json.dumps(v)
        if isinstance(v, float):
            return repr(v) if math.isfinite(v) else ("inf" if v > 0 else "-inf") if math.isinf(v) else "nan"
        if isinstance(v, list):
            return "[" + ", ".join(val(x) for x in v) + "]"
        return str(v)
    lines = [f"{k} = {val(v)}" for k, v in doc.items() if not isinstance(v, dict)]
    for k, v in doc.items():
        if isinstance(v, dict):
            lines.append(f"[{k}]")
            lines += [f"{n} = {val(x)}" for n, x in v.items()]
    return "\n".join(lines) + "\n"


def _num(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _check_keys(table, allowed, where):
    for k in table:
        if k not in allowed:
            raise CampaignError(f"{where}: unknown key '{k}' (expected one of {', '.join(allowed)})")


def _check_value(ty, v, key):
    if ty == "Real":
        if not _num(v) or not math.isfinite(v):
            raise CampaignError(f"{key}: {v!r} is not a finite number (Real)")
        return float(v)
    if ty == "Integer":
        if isinstance(v, bool) or not isinstance(v, int):
            raise CampaignError(f"{key}: {v!r} is not an integer (Integer)")
        return v
    if not isinstance(v, bool):
        raise CampaignError(f"{key}: {v!r} is not a boolean (Boolean)")
    return v


class Param:
    """One uncertain parameter: continuous [lo, hi] (linear or log) or choices."""

    def __init__(self, key, section, name, ty, nominal, lo=None, hi=None, log=False, choices=None):
        self.key, self.section, self.name, self.ty, self.nominal = key, section, name, ty, nominal
        self.lo, self.hi, self.log, self.choices = lo, hi, log, choices

    @property
    def continuous(self):
        return self.choices is None

    def at(self, u):
        """The value at the unit coordinate u in [0, 1)."""
        if self.choices is not None:
            return self.choices[min(int(u * len(self.choices)), len(self.choices) - 1)]
        if self.log:
            return float(math.exp(math.log(self.lo) + u * (math.log(self.hi) - math.log(self.lo))))
        return float(self.lo + u * (self.hi - self.lo))

    def bounds(self):
        return list(self.choices) if self.choices is not None else [self.lo, self.hi]

    def levels(self, n):
        if self.choices is not None:
            return list(self.choices)
        if n == 1:
            return [self.nominal]
        if self.log:
            return [float(x) for x in np.geomspace(self.lo, self.hi, n)]
        return [float(x) for x in np.linspace(self.lo, self.hi, n)]


class Campaign:
    """A validated campaign: `runs` is the list of every run, in run-id order.

    A base scenario whose [fmus] table puts a foreign FMU in a role (see
    eha_fmu.components) is varied by that FMU's own variables: their names
    (or ours through the map), types and start values come from its
    modelDescription.xml; its value ranges are its own to check (a value it
    refuses is a run with status "refused")."""

    # the design table (set by _design, validated there)
    n: int | None
    seed: int
    levels: int
    include_nominal: bool
    include_corners: bool

    def __init__(self, path, fmu_dir=None, check_ranges=True):
        self.path = os.path.abspath(path)
        try:
            with open(self.path, "rb") as f:
                self.text = f.read()
            doc = tomllib.loads(self.text.decode())
        except OSError as e:
            raise CampaignError(f"{path}: {e}") from None
        except (tomllib.TOMLDecodeError, UnicodeDecodeError) as e:
            raise CampaignError(f"{path}: not valid TOML: {e}") from None
        try:
            self._parse(doc, fmu_dir, check_ranges)
        except CampaignError as e:
            raise CampaignError(f"{os.path.basename(path)}: {e}") from None

    # -- parsing ---------------------------------------------------------
    def _parse(self, doc, fmu_dir, check_ranges):
        _check_keys(doc, ("name", "description", "base", "stop_time", "master", "algorithms", "reference",
                          "noise", "fixed", "cross", "uncertain", "design"), "campaign")
        self.name = doc.get("name", os.path.splitext(os.path.basename(self.path))[0])
        if not isinstance(self.name, str) or not self.name:
            raise CampaignError("name: must be a non-empty string")
        self.description = doc.get("description", "")
        base = doc.get("base")
        if base is None:
            raise CampaignError("base: missing (the base scenario, a path relative to the campaign file)")
        if not isinstance(base, str):
            raise CampaignError("base: must be a path string")
        self.base = os.path.normpath(os.path.join(os.path.dirname(self.path), base))
        if not os.path.exists(self.base):
            raise CampaignError(f"base: scenario '{base}' not found")
        self.foreign = foreign_components(self.base, fmu_dir)
        self.core = describe(self._ours_only(self.base))
        self.fmu_vars = {s: fmu_variables(s, fmu_dir) for s in SECTIONS}
        for s, comp in self.foreign.items():
            self.core[s], self.fmu_vars[s] = foreign_table(comp)
        self.stop_time = doc.get("stop_time", self.core["stop_time"])
        if not _num(self.stop_time) or not (0 < self.stop_time < math.inf):
            raise CampaignError(f"stop_time: {self.stop_time!r} must be a number > 0")
        self.stop_time = float(self.stop_time)
        self.fixed: dict[str, dict[str, Any]] = {"controller": {}, "plant": {}}
        fixed = doc.get("fixed", {})
        if not isinstance(fixed, dict):
            raise CampaignError("fixed: must be a table with controller and plant tables")
        _check_keys(fixed, tuple(SECTIONS), "fixed")
        for section, table in fixed.items():
            if not isinstance(table, dict):
                raise CampaignError(f"fixed.{section}: must be a table")
            for name, v in table.items():
                ty = self._param_type(section, name, f"fixed.{section}.{name}")
                self.fixed[section][name] = _check_value(ty, v, f"fixed.{section}.{name}")
        # shorthands for fixed values
        for key, role in (("reference", "controller"), ("noise", "plant"), ("algorithms", "controller")):
            if key in doc and role in self.foreign:
                raise CampaignError(f"{key}: sets our {role}'s parameters, and the base's {role} is "
                                    f"{os.path.basename(self.foreign[role].path)}: set its own variables in [fixed]")
        if "reference" in doc:
            r = doc["reference"]
            if r not in REFERENCES:
                raise CampaignError(f"reference: {r!r} is not one of {', '.join(REFERENCES)}")
            self.fixed["controller"]["reference"] = REFERENCES[r]
        if "noise" in doc:
            self._noise(doc["noise"])
        # crossed factors
        self.cross = []  # [(key, section, name, [values])]
        masters = doc.get("master", self.core["master"])
        masters = masters if isinstance(masters, list) else [masters]
        for m in masters:
            if m not in MASTERS:
                raise CampaignError(f"master: {m!r} is not one of {', '.join(MASTERS)}")
        if not masters:
            raise CampaignError("master: empty list")
        self.masters = masters
        if "algorithms" in doc:
            algs = doc["algorithms"]
            if not isinstance(algs, list) or not algs:
                raise CampaignError("algorithms: must be a non-empty list of names or numbers")
            codes = []
            for a in algs:
                if isinstance(a, str) and a in ALGORITHMS:
                    codes.append(ALGORITHMS[a])
                elif isinstance(a, int) and not isinstance(a, bool) and a in ALGORITHMS.values():
                    codes.append(a)
                else:
                    raise CampaignError(f"algorithms: {a!r} is not one of {', '.join(ALGORITHMS)} (or 1..7)")
            self.cross.append(("controller.algorithm", "controller", "algorithm", codes))
        cross = doc.get("cross", {})
        if not isinstance(cross, dict):
            raise CampaignError("cross: must be a table of SECTION.NAME = [values]")
        for key, values in cross.items():
            section, name = self._split(key, "cross")
            ty = self._param_type(section, name, f"cross.'{key}'")
            if not isinstance(values, list) or not values:
                raise CampaignError(f"cross.'{key}': must be a non-empty list of values")
            self.cross.append((key, section, name, [_check_value(ty, v, f"cross.'{key}'") for v in values]))
        # uncertain parameters
        unc = doc.get("uncertain", {})
        if not isinstance(unc, dict):
            raise CampaignError("uncertain: must be a table of SECTION.NAME = { ... }")
        self.params = [self._param(key, spec) for key, spec in unc.items()]
        keys = [c[0] for c in self.cross] + [p.key for p in self.params]
        for k in set(keys):
            if keys.count(k) > 1:
                raise CampaignError(f"'{k}' is both crossed and uncertain (or crossed twice)")
        self._design(doc.get("design"))
        self._check_applicable()
        self.runs = self._expand()
        if check_ranges:
            self._check_ranges()

    def _ours_only(self, base):
        """The base scenario as the core reads it: without [fmus] and the foreign roles'
        sections (a temporary copy when there are any)."""
        if not self.foreign:
            return base
        with open(base, "rb") as f:
            doc = tomllib.load(f)
        doc.pop("fmus", None)
        doc.pop("load", None)
        for s in self.foreign:
            doc[s] = {}
        fd, path = tempfile.mkstemp(prefix="eha-campaign-ours-", suffix=".toml")
        with os.fdopen(fd, "w") as f:
            f.write(_toml(doc))
        self._tmp_base = path
        return path

    def native_base(self):
        """A scenario file the core (the native engine, the range checks) can read."""
        return getattr(self, "_tmp_base", self.base)

    def _split(self, key, where):
        if not isinstance(key, str) or key.count(".") != 1:
            raise CampaignError(f"{where}: '{key}' must be SECTION.NAME with SECTION controller or plant")
        section, name = key.split(".")
        if section not in SECTIONS:
            raise CampaignError(f"{where}.'{key}': unknown section '{section}' (controller or plant)")
        return section, name

    def _param_type(self, section, name, key):
        core = self.core[section]
        if name not in core:
            raise CampaignError(f"{key}: {SECTIONS[section]} has no parameter '{name}'")
        fv = self.fmu_vars[section].get(name)
        if fv is None:
            raise CampaignError(f"{key}: '{name}' is not a variable of {SECTIONS[section]}.fmu's modelDescription")
        if fv[0] != "parameter":
            raise CampaignError(f"{key}: '{name}' is an {fv[0]} of {SECTIONS[section]}, not a parameter")
        return core[name]["type"]

    def _noise(self, noise):
        if noise == "low":
            return
        if noise == "none":
            self.fixed["plant"].update(process_noise=0, measurement_noise=0, quantum=0.0)
        elif _num(noise) and noise >= 0 and math.isfinite(noise):
            for n in NOISE_BOUNDS:
                self.fixed["plant"][n] = float(noise) * self._value("plant", n)
        else:
            raise CampaignError(f"noise: {noise!r} is not 'none', 'low' or a scale >= 0 of the base's bounds")

    def _value(self, section, name):
        """The value in effect for a run before its uncertain parameters are applied."""
        if name in self.fixed[section]:
            return self.fixed[section][name]
        if name in COEFFS and section not in self.foreign and self.fixed[section].get("param_set", 1) == 0:
            return self.core[section][name]["value"]
        return self.core[section][name]["effective"]

    def _param(self, key, spec):
        section, name = self._split(key, "uncertain")
        where = f"uncertain.'{key}'"
        ty = self._param_type(section, name, where)
        if not isinstance(spec, dict):
            raise CampaignError(f"{where}: must be a table such as {{ relative = [0.8, 1.2] }}")
        _check_keys(spec, ("relative", "range", "choices", "log"), where)
        kinds = [k for k in ("relative", "range", "choices") if k in spec]
        if len(kinds) != 1:
            raise CampaignError(f"{where}: give exactly one of relative, range, choices")
        nominal = self._value(section, name)
        log = spec.get("log", False)
        if not isinstance(log, bool):
            raise CampaignError(f"{where}.log: must be true or false")
        if kinds[0] == "choices":
            ch = spec["choices"]
            if not isinstance(ch, list) or not ch:
                raise CampaignError(f"{where}.choices: must be a non-empty list")
            return Param(key, section, name, ty, nominal, choices=[_check_value(ty, v, f"{where}.choices") for v in ch])
        if ty != "Real":
            raise CampaignError(f"{where}: '{name}' is an {ty}: give choices = [...], not a range")
        r = spec[kinds[0]]
        if not (isinstance(r, list) and len(r) == 2 and all(_num(x) and math.isfinite(x) for x in r)):
            raise CampaignError(f"{where}.{kinds[0]}: must be [low, high], two finite numbers")
        if kinds[0] == "relative":
            if nominal == 0:
                raise CampaignError(f"{where}.relative: the nominal value is 0; give an absolute range")
            r = [nominal * r[0], nominal * r[1]]
        lo, hi = sorted(float(x) for x in r)
        if not lo < hi:
            raise CampaignError(f"{where}.{kinds[0]}: empty range [{lo}, {hi}]")
        if log and lo <= 0:
            raise CampaignError(f"{where}.log: a log range needs low > 0 (got {lo})")
        return Param(key, section, name, ty, nominal, lo=lo, hi=hi, log=log)

    def _design(self, d):
        if d is None:
            raise CampaignError("design: missing (plan = corners | grid | lhs | sobol | saltelli | nominal)")
        if not isinstance(d, dict):
            raise CampaignError("design: must be a table")
        _check_keys(d, ("plan", "n", "seed", "levels", "include_nominal", "include_corners"), "design")
        plan = d.get("plan")
        if plan not in PLANS:
            raise CampaignError(f"design.plan: {plan!r} is not one of {', '.join(PLANS)}")
        self.plan = plan
        for k, default in (("n", None), ("seed", 0), ("levels", 3)):
            v = d.get(k, default)
            if v is not None and (isinstance(v, bool) or not isinstance(v, int) or v < (0 if k == "seed" else 1)):
                raise CampaignError(f"design.{k}: {v!r} must be an integer >= {0 if k == 'seed' else 1}")
            setattr(self, k, v)
        for k in ("include_nominal", "include_corners"):
            v = d.get(k, False)
            if not isinstance(v, bool):
                raise CampaignError(f"design.{k}: must be true or false")
            setattr(self, k, v)
        if plan in ("lhs", "sobol", "saltelli") and self.n is None:
            raise CampaignError(f"design.n: plan '{plan}' needs the number of points n")
        if plan in ("lhs", "sobol", "saltelli") and not self.params:
            raise CampaignError(f"design: plan '{plan}' samples the uncertain parameters, and none are given")
        if plan == "saltelli" and any(not p.continuous for p in self.params):
            bad = next(p.key for p in self.params if not p.continuous)
            raise CampaignError(f"uncertain.'{bad}': plan 'saltelli' needs continuous ranges, not choices")
        if plan == "saltelli" and len(self.params) < 2:
            raise CampaignError("design: plan 'saltelli' needs at least 2 uncertain parameters")
        if plan == "sobol" and self.n is not None and self.n & (self.n - 1):
            raise CampaignError(f"design.n: a Sobol design needs a power of 2 (got {self.n})")

    def _check_applicable(self):
        """Every uncertain, crossed or fixed parameter must be read by every run's configuration."""
        combos = self._cross_combos()
        ours = [s for s in SECTIONS if s not in self.foreign]  # the model/algorithm tables are our FMUs'
        fixed = [(f"fixed.{s}.{n}", s, n) for s in ours for n in self.fixed[s]
                 if not (s == "plant" and n in NOISE_BOUNDS + ("process_noise", "measurement_noise", "quantum"))]
        for s in ours:
            ps = self.fixed[s].get("param_set")
            varied = [p.key for p in self.params if p.section == s and p.name in COEFFS]
            if ps not in (None, 0, self.core[s]["param_set"]["value"]) and varied:
                raise CampaignError(f"fixed.{s}.param_set = {ps} with '{varied[0]}' varied: the nominal "
                                    f"coefficients are the base scenario's; set param_set in the base scenario")
        for key, section, name in [(p.key, p.section, p.name) for p in self.params] + \
                                  [(c[0], c[1], c[2]) for c in self.cross] + fixed:
            if section in self.foreign:
                continue
            for combo in combos:
                cfg = {s: {n: self._value(s, n) for n in ("model", "algorithm") if n in self.core[s]}
                       for s in ours}
                for (_k, s, n), v in zip([(c[0], c[1], c[2]) for c in self.cross], combo):
                    cfg[s][n] = v
                if section == "plant":
                    model = cfg["plant"]["model"]
                    readers = [m for m, names in PLANT_MODEL_READS.items() if name in names]
                    if readers and model not in readers:
                        raise CampaignError(f"'{key}' is not read by plant model {model} (only by model "
                                            f"{' or '.join(map(str, readers))}): it would be ignored")
                else:
                    alg = cfg["controller"]["algorithm"]
                    algs = CONTROLLER_ALGORITHM_READS.get(name)
                    if algs and alg not in algs:
                        raise CampaignError(f"'{key}' is not read by controller algorithm {alg} (only by "
                                            f"{', '.join(map(str, sorted(algs)))}): it would be ignored")

    # -- the design --------------------------------------------------------
    def _cross_combos(self):
        return list(itertools.product(*[c[3] for c in self.cross])) if self.cross else [()]

    def points(self):
        """The design: a list of value tuples, one value per uncertain parameter."""
        ps = self.params
        nominal = tuple(p.nominal for p in ps)
        pts = []
        if self.plan == "nominal":
            pts = [nominal]
        elif self.plan == "corners":
            pts = list(itertools.product(*[p.bounds() for p in ps]))
        elif self.plan == "grid":
            pts = list(itertools.product(*[p.levels(self.levels) for p in ps]))
        elif self.plan in ("lhs", "sobol"):
            from scipy.stats import qmc
            eng = (qmc.LatinHypercube(d=len(ps), seed=self.seed) if self.plan == "lhs"
                   else qmc.Sobol(d=len(ps), scramble=True, seed=self.seed))
            u = eng.random(self.n)
            pts = [tuple(p.at(x) for p, x in zip(ps, row)) for row in u]
            if self.include_corners:
                pts += list(itertools.product(*[p.bounds() for p in ps]))
        elif self.plan == "saltelli":
            pts = [tuple(float(v) for v in row) for row in self.saltelli_sample()]
        if self.include_nominal and self.plan != "nominal":
            pts = [nominal] + pts
        return pts

    def salib_problem(self):
        """The SALib problem of a saltelli design (log ranges in log space)."""
        return {"num_vars": len(self.params), "names": [p.key for p in self.params],
                "bounds": [[math.log(p.lo), math.log(p.hi)] if p.log else [p.lo, p.hi] for p in self.params]}

    def saltelli_sample(self):
        from SALib.sample import sobol as sobol_sample
        x = sobol_sample.sample(self.salib_problem(), self.n, calc_second_order=False, seed=self.seed)
        for j, p in enumerate(self.params):
            if p.log:
                x[:, j] = np.exp(x[:, j])
        return x

    def _expand(self):
        pts = self.points()
        combos = self._cross_combos()
        total = len(pts) * len(combos) * len(self.masters)
        if total == 0:
            raise CampaignError("design: the design is empty (no runs)")
        if total > MAX_RUNS:
            raise CampaignError(f"design: {total} runs exceed the limit of {MAX_RUNS}")
        runs: list[dict[str, Any]] = []
        # the six coefficients a3..b are read only with param_set = 0: a run
        # that varies one of them sets param_set = 0 and all six to the values
        # in effect, so the others keep their nominal values
        coeff_sections = ({p.section for p in self.params if p.name in COEFFS} |
                          {c[1] for c in self.cross if c[2] in COEFFS}) - set(self.foreign)
        for master in self.masters:
            for combo in combos:
                for i, pt in enumerate(pts):
                    ov = {s: dict(self.fixed[s]) for s in SECTIONS}
                    for s in coeff_sections:
                        for c in COEFFS:
                            ov[s].setdefault(c, self._value(s, c))
                        ov[s]["param_set"] = 0
                    for (_k, s, n, _), v in zip(self.cross, combo):
                        ov[s][n] = v
                    for p, v in zip(self.params, pt):
                        ov[p.section][p.name] = v
                    runs.append({"run_id": len(runs), "point": i, "master": master,
                                 "stop_time": self.stop_time, "controller": ov["controller"],
                                 "plant": ov["plant"]})
        return runs

    def _check_ranges(self):
        """Each bound of each parameter (others nominal) through the core's own
        validation, which is the FMUs' validation at initialisation. A foreign
        FMU's values are its own to refuse, at run time."""
        probes: list[dict[str, Any]] = []
        what: list[tuple] = []
        ours = [s for s in SECTIONS if s not in self.foreign]
        for combo in self._cross_combos():
            base = {s: dict(self.fixed[s]) if s in ours else {} for s in SECTIONS}
            for (_k, s, n, _), v in zip(self.cross, combo):
                if s in ours:
                    base[s][n] = v
            for p in self.params:
                if p.section not in ours:
                    continue
                for v in p.bounds():
                    ov = {s: dict(base[s]) for s in SECTIONS}
                    if p.name in COEFFS:
                        for c in COEFFS:
                            ov[p.section].setdefault(c, self._value(p.section, c))
                        ov[p.section]["param_set"] = 0
                    ov[p.section][p.name] = v
                    probes.append({"run_id": len(probes), "stop_time": self.stop_time, **ov})
                    what.append((p.key, v, combo))
            if not self.params:
                probes.append({"run_id": len(probes), "stop_time": self.stop_time, **base})
                what.append((None, None, combo))
        from eha_fmu.campaign.engines import native_check
        for out, (key, v, combo) in zip(native_check(self.native_base(), probes), what):
            if out["status"] != "ok":
                at = ", ".join(f"{c[0]} = {x}" for c, x in zip(self.cross, combo))
                if key is None:
                    raise CampaignError(f"fixed/cross{(' (' + at + ')') if at else ''}: refused: {out['message']}")
                raise CampaignError(f"uncertain.'{key}': the value {v} is refused"
                                    f"{(' (with ' + at + ')') if at else ''}: {out['message']}")

    # -- identity ----------------------------------------------------------
    def digest(self):
        """Identifies the expanded runs: a resumed campaign must have the same."""
        # the base's parameters as the core reads them: a change of defaults changes the digest
        h = hashlib.sha256(json.dumps({"base": open(self.base, "rb").read().decode(), "core": self.core,
                                       "runs": self.runs}, sort_keys=True).encode())
        return h.hexdigest()[:16]

    def columns(self):
        """The parameter columns of the result table: crossed then uncertain."""
        return [c[0] for c in self.cross] + [p.key for p in self.params]
