"""The components of the loop: which FMU plays the controller, the plant and
(optionally) the load, how our connector names map to its variables, and the
checks that run before anything is instantiated.

A scenario names its FMUs in `[fmus]` (default: the project's own, from the
FMU folder) and maps our variable names to theirs:

    [fmus]
    plant = "vendor/TheirPlant.fmu"    # relative to the scenario file, or absolute
    load = "fmu/EhaLoad.fmu"           # optional third component
    [fmus.plant_map]                   # our name = their name
    u = "pump_speed"
    x_pos = "rod.s"
    z_pos = "rod.s"

Any FMI 2.0 or 3.0 Co-Simulation FMU can play any role. The connections are
those of CONNECTIONS, by our names; a connection is made when both ends
exist after mapping. REQUIRED names what each role must have. Before the
loop starts, every mapped or required name is checked: it exists, its
causality is the one the role needs, its type matches (Real = FMI 3.0
Float64, Integer = Int32, Boolean) and its unit, where it declares
one, is ours (no silent conversion: a variable in mm where we send m is an
error naming both units). Parameter overrides (`[plant]`, `[controller]`,
`[load]`) name the FMU's variables, by our name through the map or by their
own; an unknown name, or one that is not a parameter or input, is an error.
"""
from __future__ import annotations

import os
from dataclasses import dataclass, field

from fmpy import read_model_description

from eha_fmu import paths

ROLES = ("controller", "plant", "load")
# Our FMU of each role, in the FMU folder.
OURS = {"controller": "EhaController", "plant": "EhaPlant", "load": "EhaLoad"}

# Our connectors per role: name -> (causality, type, unit or None). The
# controller and plant entries are our modelDescription's inputs and outputs
# that the loop exchanges (tests/python/test_components.py checks them
# against the committed modelDescription files).
CONNECTORS: dict[str, dict[str, tuple[str, str, str | None]]] = {
    "controller": {
        "z_pos": ("input", "Real", "m"), "z_vel": ("input", "Real", "m/s"), "z_acc": ("input", "Real", "m/s2"),
        "z_pos_valid": ("input", "Boolean", None), "z_vel_valid": ("input", "Boolean", None),
        "u": ("output", "Real", "rad/s"),
        "xhat_pos": ("output", "Real", "m"), "xhat_vel": ("output", "Real", "m/s"), "xhat_acc": ("output", "Real", "m/s2"),
        "ref_pos": ("output", "Real", "m"), "ref_vel": ("output", "Real", "m/s"), "ref_acc": ("output", "Real", "m/s2"),
        "s": ("output", "Real", None),
        "k_pos": ("output", "Real", "m"), "k_vel": ("output", "Real", "m/s"), "k_acc": ("output", "Real", "m/s2"),
        "fault": ("output", "Integer", None),
    },
    "plant": {
        "u": ("input", "Real", "rad/s"), "f_ext": ("input", "Real", "N"),
        "x_pos": ("output", "Real", "m"), "x_vel": ("output", "Real", "m/s"), "x_acc": ("output", "Real", "m/s2"),
        "z_pos": ("output", "Real", "m"), "z_vel": ("output", "Real", "m/s"),
        "z_pos_valid": ("output", "Boolean", None), "z_vel_valid": ("output", "Boolean", None),
    },
    "load": {
        "x_pos": ("input", "Real", "m"), "x_vel": ("input", "Real", "m/s"), "f_ext": ("output", "Real", "N"),
    },
}
# What each role must have for the loop to mean anything.
REQUIRED = {"controller": ("z_pos", "u"), "plant": ("u", "x_pos", "z_pos"), "load": ("x_pos", "f_ext")}
# (from role, output, to role, input), our names. The full-state DSMC's
# acceleration input is the plant's true acceleration.
CONNECTIONS = (
    ("plant", "z_pos", "controller", "z_pos"),
    ("plant", "z_vel", "controller", "z_vel"),
    ("plant", "x_acc", "controller", "z_acc"),
    ("plant", "z_pos_valid", "controller", "z_pos_valid"),
    ("plant", "z_vel_valid", "controller", "z_vel_valid"),
    ("controller", "u", "plant", "u"),
    ("plant", "x_pos", "load", "x_pos"),
    ("plant", "x_vel", "load", "x_vel"),
    ("load", "f_ext", "plant", "f_ext"),
)

# The types the loop exchanges: FMI 2.0's and their FMI 3.0 equals (64-bit floats,
# 32-bit integers; other widths are their own types and do not connect).
_TYPES = {"Real": "Real", "Float64": "Real", "Integer": "Integer", "Int32": "Integer", "Boolean": "Boolean"}
_SETTABLE = ("parameter", "input", "structuralParameter")


class Mismatch(ValueError):
    """A component does not fit its role: the message names the component, the FMU, our name and theirs."""


@dataclass
class Component:
    """One FMU in one role, its map (our name -> theirs) and its parameter overrides."""

    role: str
    path: str
    mapping: dict[str, str] = field(default_factory=dict)
    params: dict = field(default_factory=dict)
    ours: bool = True
    md: object = None
    # our connector name -> their variable (fmpy ModelVariable), for the connectors it has
    connectors: dict = field(default_factory=dict)

    def where(self) -> str:
        return f"{self.role} ({os.path.basename(self.path)})"

    def var(self, our_name: str):
        return self.connectors.get(our_name)

    def param_name(self, name: str) -> str:
        return self.mapping.get(name, name)


def kind(var) -> str:
    """Real, Integer or Boolean (FMI 3.0's sized types folded), or the type's own name."""
    return _TYPES.get(var.type, var.type)


def unit_of(var) -> str | None:
    if var.unit:
        return var.unit
    dt = getattr(var, "declaredType", None)
    return getattr(dt, "unit", None) if dt is not None else None


# The top-level keys of a scenario the FMU loops read (src/cosim/master.rs accepts the same);
# `_dir` is the folder load_scenario read it from.
SCENARIO_KEYS = ("name", "description", "stop_time", "controller", "plant", "load", "master", "report", "fmus",
                 "step", "external_reference", "_dir")


def components(scenario: dict, fmu_dir: str | None = None) -> dict[str, Component]:
    """The scenario's components (role -> Component), read and checked; raises Mismatch."""
    for key in scenario:
        if key not in SCENARIO_KEYS:
            raise Mismatch(f"unknown scenario key '{key}'")
    if "external_reference" in scenario:
        raise Mismatch("external_reference is not supported by the FMU loop (the native loop, eha run, runs it): "
                       "feed the controller's xd_pos, xd_vel, xd_acc inputs from your master instead")
    spec = scenario.get("fmus", {}) or {}
    if not isinstance(spec, dict):
        raise Mismatch("[fmus] must be a table of role = path and role_map tables")
    for key in spec:
        if key not in ROLES and not (key.endswith("_map") and key[:-4] in ROLES):
            raise Mismatch(f"[fmus]: unknown key '{key}' (roles: {', '.join(ROLES)}; maps: controller_map, "
                           f"plant_map, load_map)")
    base = scenario.get("_dir") or os.getcwd()
    folder = fmu_dir or paths.fmu_dir()
    out = {}
    for role in ROLES:
        mapping = spec.get(f"{role}_map", {}) or {}
        if not isinstance(mapping, dict) or not all(isinstance(v, str) for v in mapping.values()):
            raise Mismatch(f"[fmus.{role}_map] must map our names to their variable names (strings)")
        if role in spec:
            path = spec[role]
            if not isinstance(path, str):
                raise Mismatch(f"[fmus] {role}: the FMU's path must be a string")
            path = path if os.path.isabs(path) else os.path.join(base, path)
            ours = False
        elif role == "load":
            if mapping or scenario.get("load"):
                raise Mismatch("[fmus]: a load map or [load] parameters without a load FMU (set fmus.load)")
            continue
        else:
            path, ours = os.path.join(folder, f"{OURS[role]}.fmu"), True
        if not os.path.isfile(path):
            raise Mismatch(f"{role}: no FMU at {path}")
        c = Component(role, os.path.abspath(path), dict(mapping), dict(scenario.get(role, {}) or {}), ours)
        _check(c)
        out[role] = c
    return out


_MD: dict[tuple[str, float], object] = {}  # (path, mtime) -> model description: read once per process


def model_description(path: str):
    key = (path, os.path.getmtime(path))
    if key not in _MD:
        _MD[key] = read_model_description(path)
    return _MD[key]


def _check(c: Component) -> None:
    """Read c's modelDescription and fill c.connectors; every misfit is a Mismatch naming it."""
    try:
        md = model_description(c.path)
    except Exception as e:
        raise Mismatch(f"{c.where()}: not a readable FMU: {e}") from e
    if md.coSimulation is None:
        raise Mismatch(f"{c.where()}: {md.modelName} has no Co-Simulation interface (FMI {md.fmiVersion}); "
                       f"the loop runs Co-Simulation FMUs only")
    if md.fmiVersion not in ("2.0", "3.0"):
        raise Mismatch(f"{c.where()}: FMI {md.fmiVersion} is not supported (FMI 2.0 or 3.0)")
    c.md = md
    by_name = {v.name: v for v in md.modelVariables}
    table = CONNECTORS[c.role]
    for ours in c.mapping:
        if ours not in table and c.mapping[ours] not in by_name:
            raise Mismatch(f"{c.where()}: the map names '{ours}' -> '{c.mapping[ours]}', and {md.modelName} "
                           f"has no variable '{c.mapping[ours]}'")
    for ours, (causality, ty, unit) in table.items():
        theirs = c.mapping.get(ours, ours)
        v = by_name.get(theirs)
        if v is None:
            if ours in c.mapping:
                raise Mismatch(f"{c.where()}: {md.modelName} has no variable '{theirs}' (mapped from our '{ours}')")
            if ours in REQUIRED[c.role]:
                raise Mismatch(f"{c.where()}: {md.modelName} has no variable '{ours}', which the {c.role} must "
                               f"have ({causality}, {ty}{', ' + unit if unit else ''}); map it in "
                               f"[fmus.{c.role}_map]: {ours} = \"THEIR_NAME\"")
            continue
        label = f"'{theirs}'" + (f" (our '{ours}')" if theirs != ours else "")
        if v.causality != causality:
            raise Mismatch(f"{c.where()}: {label} has causality {v.causality}; the {c.role}'s '{ours}' must be "
                           f"an {causality}")
        if kind(v) != ty:
            raise Mismatch(f"{c.where()}: {label} is of type {v.type}; the {c.role}'s '{ours}' is {ty}")
        u = unit_of(v)
        if unit is not None and u is not None and u != unit:
            raise Mismatch(f"{c.where()}: {label} is in '{u}'; the {c.role}'s '{ours}' is in '{unit}' "
                           f"(units are not converted: give the FMU's variable in '{unit}')")
        c.connectors[ours] = v
    for name in c.params:
        theirs = c.param_name(name)
        v = by_name.get(theirs)
        if v is None:
            raise Mismatch(f"{c.where()}: [{c.role}] sets '{name}', and {md.modelName} has no variable "
                           f"'{theirs}'")
        if v.causality not in _SETTABLE:
            raise Mismatch(f"{c.where()}: [{c.role}] sets '{name}' ('{theirs}'), whose causality is "
                           f"{v.causality}: only parameters and inputs can be set")


def connections(comps: dict[str, Component]) -> list[tuple[str, str, str, str]]:
    """The connections made between the components present (our names)."""
    made = []
    for src, out, dst, inp in CONNECTIONS:
        if src in comps and dst in comps and comps[src].var(out) is not None and comps[dst].var(inp) is not None:
            made.append((src, out, dst, inp))
    need = [("controller", "u", "plant", "u"), ("plant", "z_pos", "controller", "z_pos")]
    if "load" in comps:
        need.append(("load", "f_ext", "plant", "f_ext"))
    for n in need:
        if n not in made:
            raise Mismatch(f"the loop needs {n[0]}.{n[1]} -> {n[2]}.{n[3]}, and the {n[2]} has no '{n[3]}' input")
    return made
