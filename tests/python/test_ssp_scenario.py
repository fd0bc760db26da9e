"""`fmu_package ssp-scenario` (src/ssp/scenario.rs): one scenario's loop as
an SSP 1.0 package, foreign FMUs of its [fmus] included, checked against the
Rust FMU engine (`eha cosim`) it shares its checks with.

fmpy's SSP runner (fmpy.ssp.simulation.simulate_ssp, fmpy 0.3.32) is a
Jacobi master. It does one thing unlike `eha cosim --master jacobi`: its
connector values start at 0 (False for a Boolean), where the engine hands
each input its source's output after initialisation. Patched to start as the
engine does (`engine_start`, below), fmpy's run of every package equals the
engine's rows bit for bit; unpatched, the foreign plant's loop (whose
outputs after initialisation are 0) still does, and our noisy default loop
differs within a bound measured here (its first measurement is 5e-8 m of
noise, and both valid flags read false at the first sample). fmpy runs FMI
1.0 and 2.0 FMUs only, so the FMI 3.0 foreign plant's package is checked
for its structure, not run.
"""
import os
import re
import subprocess
import zipfile

import fmpy.ssp.simulation as fmpy_ssp
import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.ssp.ssd import read_ssd, read_ssv
from lxml import etree

from conftest import EHA, FMU_DIR, ROOT
from eha_fmu import cosim

PACKAGER = os.path.join(ROOT, "target", "release", "fmu_package")
SCHEMA_DIR = os.path.join(os.path.dirname(__import__("fmpy").__file__), "ssp", "schema")
NS = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
      "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
      "oms": "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd"}
THEIR_PLANT = os.path.join(ROOT, "scenarios", "foreign", "their_plant.toml")
# the plant outputs of eha cosim's rows (the rest are the controller's)
PLANT_COLUMNS = ("x_pos", "x_vel", "x_acc", "z_pos", "z_vel")
# SSC 1.0's type of an FMI 2.0 / 3.0 variable type (scenario.rs, ssc_type)
SSC_TYPE = {"Real": "Real", "Float64": "Real", "Float32": "Real", "Integer": "Integer", "Int32": "Integer",
            "Int16": "Integer", "UInt16": "Integer", "Int8": "Integer", "UInt8": "Integer", "Boolean": "Boolean",
            "String": "String", "Binary": "Binary"}
# the default loop, fmpy as it is against eha cosim: x_pos differed by 3.6e-6 m
# over 8 s when measured (print below); the bound leaves a factor of about 3
START_BOUND = 1e-5


@pytest.fixture(scope="module")
def foreign():
    """tests/foreign/build.py: target/foreign/ForeignPlant.fmu (where their_plant.toml
    expects it), ForeignPlantME.fmu and ForeignPlant3.fmu."""
    import importlib.util
    spec = importlib.util.spec_from_file_location("foreign_build", os.path.join(ROOT, "tests", "foreign", "build.py"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod.build()


def loaded(tmp_path):
    """Our controller and plant with EhaLoad on the load port (test_fmu_engine's loop)."""
    p = tmp_path / "loaded.toml"
    p.write_text(f'name = "loaded"\nstop_time = 0.5\n[controller]\nalgorithm = 2\n[plant]\nmodel = 3\n'
                 f'stiction = true\n[load]\nforce = 200.0\n[fmus]\nload = "{os.path.join(FMU_DIR, "EhaLoad.fmu")}"\n')
    return str(p)


def their_plant3(tmp_path, foreign):
    """their_plant.toml on the FMI 3.0 build of the foreign plant."""
    text = open(THEIR_PLANT).read().replace('plant = "../../target/foreign/ForeignPlant.fmu"', f'plant = "{foreign["cs3"]}"')
    assert foreign["cs3"] in text
    p = tmp_path / "their_plant3.toml"
    p.write_text(text)
    return str(p)


CASES = {
    "default": lambda tmp, f: os.path.join(ROOT, "scenarios", "default.toml"),
    "smcf_linear": lambda tmp, f: os.path.join(ROOT, "scenarios", "smcf_linear.toml"),
    "loaded": lambda tmp, f: loaded(tmp),
    "their_plant": lambda tmp, f: THEIR_PLANT,
    "their_plant3": their_plant3,
}
RUNNABLE = ["default", "smcf_linear", "loaded", "their_plant"]  # FMI 2.0 only


def package(scenario, out):
    r = subprocess.run([PACKAGER, "ssp-scenario", scenario, str(out), "--fmu-dir", FMU_DIR],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return connections(r.stderr)


def connections(text):
    """(from role, their output, to role, their input) of each line 'a.x (X) -> b.y (Y)'."""
    return {(a, x, b, y) for a, x, b, y in re.findall(r"^(\w+)\.\w+ \((\S+)\) -> (\w+)\.\w+ \((\S+)\)$", text, re.M)}


def eha_cosim(scenario, out, master="jacobi"):
    r = subprocess.run([EHA, "cosim", scenario, "--master", master, "--out", str(out), "--fmu-dir", FMU_DIR],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    name = cosim.load_scenario(scenario)["name"]
    return np.loadtxt(os.path.join(out, f"{name}_fmu.csv"), delimiter=",", skiprows=1), connections(r.stderr)


def their(scenario, role, ours):
    """Their name for one of our names: through the scenario's map."""
    return cosim.load_scenario(scenario).get("fmus", {}).get(f"{role}_map", {}).get(ours, ours)


@pytest.fixture
def engine_start(monkeypatch):
    """fmpy.ssp starting as the engine does: before the first step, every
    connection carries its source's output after initialisation (fmpy: 0).
    simulate_ssp's connections are recorded from get_connections (component
    to component, so the trace-back to system connectors leaves them as
    they are) and applied once, before the first component steps."""
    conns = []
    get_connections, do_step = fmpy_ssp.get_connections, fmpy_ssp.do_step

    def recorded(system):
        conns[:] = get_connections(system)
        return conns

    def first_exchanged(component, time, step_size):
        if conns:
            for start, end in conns:
                end.value = fmpy_ssp.get_value(start.parent, start.name)
            conns.clear()
        do_step(component, time, step_size)

    monkeypatch.setattr(fmpy_ssp, "get_connections", recorded)
    monkeypatch.setattr(fmpy_ssp, "do_step", first_exchanged)


def simulate(ssp):
    """simulate_ssp as the package says: its stop time, its fixed step (the
    OMSimulator annotation) and the parameter set its system binds (Booleans
    as bool: fmpy would set the text "false" as true)."""
    with zipfile.ZipFile(ssp) as z:
        root = etree.fromstring(z.read("SystemStructure.ssd"))
    step = float(root.find("ssd:System/ssd:Annotations/ssc:Annotation/oms:Annotations/oms:SimulationInformation/"
                           "oms:FixedStepMaster", NS).get("stepSize"))
    stop = float(root.find("ssd:DefaultExperiment", NS).get("stopTime"))
    (binding,) = root.findall("ssd:System/ssd:ParameterBindings/ssd:ParameterBinding", NS)
    ps = read_ssv(ssp, resource=binding.get("source"))
    for p in ps.parameters:
        if p.type == "Boolean":
            p.value = p.value == "true"
    return fmpy_ssp.simulate_ssp(ssp, stop_time=stop, step_size=step, parameter_set=ps), step


def compare(res, rows, scenario):
    """fmpy's rows against eha cosim's: {column: max |difference|}. fmpy's row
    k holds the plant outputs after its step (eha cosim's row k + 1) and the
    controller outputs of step k (eha cosim's row k)."""
    n = len(rows)
    assert len(res) >= n
    # fmpy accumulates t += h, the engine computes k h
    assert np.max(np.abs(res["time"][:n] - rows[:, 0])) < 1e-9
    diff = {}
    for i, c in enumerate(cosim.COLUMNS[1:], start=1):
        role = "plant" if c in PLANT_COLUMNS else "controller"
        name = f"{role}.{their(scenario, role, c)}"
        if np.all(np.isnan(rows[:, i])):
            assert name not in res.dtype.names, name  # a column the FMU lacks
            continue
        got, want = (res[name][:n - 1], rows[1:, i]) if role == "plant" else (res[name][:n], rows[:, i])
        diff[c] = (float(np.max(np.abs(got - want))), bool(np.array_equal(got, want)))
    return diff


@pytest.mark.parametrize("case", list(CASES))
def test_the_package_is_valid_ssp_and_holds_the_engines_loop(case, tmp_path, fmus, foreign):
    scenario = CASES[case](tmp_path, foreign)
    ssp = tmp_path / "loop.ssp"
    made = package(scenario, ssp)
    schemas = {ext: etree.XMLSchema(file=os.path.join(SCHEMA_DIR, xsd)) for ext, xsd in
               ((".ssd", "SystemStructureDescription.xsd"), (".ssv", "SystemStructureParameterValues.xsd"))}
    sc = cosim.load_scenario(scenario)
    stem = os.path.splitext(os.path.basename(scenario))[0]
    with zipfile.ZipFile(ssp) as z:
        assert [i.compress_type for i in z.infolist()] == [zipfile.ZIP_STORED] * len(z.infolist())
        assert {i.date_time for i in z.infolist()} == {(1980, 1, 1, 0, 0, 0)}
        names = z.namelist()
        assert names[0] == "SystemStructure.ssd" and names[-1] == f"resources/{stem}.ssv"
        for n in (names[0], names[-1]):
            schema = schemas[os.path.splitext(n)[1]]
            assert schema.validate(etree.fromstring(z.read(n))), f"{case} {n}: {schema.error_log}"
        ssd = read_ssd(str(ssp))
        root = etree.fromstring(z.read("SystemStructure.ssd"))
        roles = ["controller", "load", "plant"] if "load" in sc.get("fmus", {}) else ["controller", "plant"]
        assert [c.name for c in ssd.system.elements] == roles
        assert ssd.system.connectors == []  # no system inputs: an unfed input keeps its start value
        # the connections are the engine's, in the FMUs' names
        _, engine = eha_cosim(scenario, tmp_path)
        assert made == engine and len(made) >= 5
        assert {(c.startElement, c.startConnector, c.endElement, c.endConnector) for c in ssd.system.connections} == made
        units = {u.name for u in ssd.units}
        for comp in root.findall("ssd:System/ssd:Elements/ssd:Component", NS):
            role = comp.get("name")
            path = fmu_path(sc, role)
            with open(path, "rb") as f:
                assert z.read(comp.get("source")) == f.read(), role  # the FMU as it is
            md = read_model_description(path)
            fed = {y for _, _, b, y in made if b == role}
            want = {v.name: v for v in md.modelVariables
                    if v.type in SSC_TYPE
                    and (v.causality in ("output", "parameter", "calculatedParameter")
                         or (v.causality == "input" and v.name in fed))}
            got = {}
            for k in comp.findall("ssd:Connectors/ssd:Connector", NS):
                (t,) = list(k)
                got[k.get("name")] = (k.get("kind"), etree.QName(t).localname, t.get("unit"))
            assert set(got) == set(want), (role, set(got) ^ set(want))
            for name, (kind, ty, unit) in got.items():
                v = want[name]
                assert (kind, ty) == (v.causality, SSC_TYPE[v.type]), (role, name)
                declared = v.unit or (v.declaredType.unit if v.declaredType is not None else None)
                assert unit == (declared if ty == "Real" else None), (role, name, unit)
                if unit:
                    assert unit in units
    # the parameter set: the scenario's values by their names
    ps = read_ssv(str(ssp), resource=f"resources/{stem}.ssv")
    got = {p.name: p.value for p in ps.parameters}
    want = {f"{r}.{their(scenario, r, k)}": v for r in ("controller", "plant", "load") for k, v in sc.get(r, {}).items()}
    assert set(got) == set(want), case
    for name, v in want.items():
        if isinstance(v, bool):
            assert got[name] == ("true" if v else "false"), name
        else:
            assert float(got[name]) == float(v), name


def fmu_path(sc, role):
    p = sc.get("fmus", {}).get(role)
    if p is None:
        return os.path.join(FMU_DIR, {"controller": "EhaController.fmu", "plant": "EhaPlant.fmu"}[role])
    return p if os.path.isabs(p) else os.path.normpath(os.path.join(sc["_dir"], p))


@pytest.mark.parametrize("case", RUNNABLE)
def test_simulate_ssp_equals_eha_cosim_jacobi_bit_for_bit(case, tmp_path, fmus, foreign, engine_start):
    scenario = CASES[case](tmp_path, foreign)
    ssp = tmp_path / "loop.ssp"
    package(scenario, ssp)
    res, step = simulate(ssp)
    rows, _ = eha_cosim(scenario, tmp_path)
    assert len(rows) == round(cosim.load_scenario(scenario)["stop_time"] / step)
    diff = compare(res, rows, scenario)
    assert {c for c, (_, same) in diff.items() if not same} == set(), diff
    assert "x_pos" in diff and "u" in diff
    # eha cosim is eha_fmu.cosim (fmpy) bit for bit (test_fmu_engine); once here too
    if case == "their_plant":
        assert np.array_equal(cosim.run(cosim.load_scenario(scenario), progress=False, master="jacobi"), rows)


def test_simulate_ssp_as_it_is(tmp_path, fmus, foreign):
    # the foreign plant's outputs after initialisation are 0, and its missing first
    # sample (sensor.ok starts false in fmpy) leaves the loop as it is: bit for bit
    ssp = tmp_path / "their.ssp"
    package(THEIR_PLANT, ssp)
    res, _ = simulate(ssp)
    rows, _ = eha_cosim(THEIR_PLANT, tmp_path)
    diff = compare(res, rows, THEIR_PLANT)
    assert all(same for _, same in diff.values()), diff
    # our default loop: fmpy's zero start moves it, within the measured bound
    default = os.path.join(ROOT, "scenarios", "default.toml")
    package(default, tmp_path / "default.ssp")
    res, _ = simulate(tmp_path / "default.ssp")
    rows, _ = eha_cosim(default, tmp_path)
    dx, same = compare(res, rows, default)["x_pos"]
    print(f"default loop: max |x_pos(fmpy.ssp) - x_pos(eha cosim --master jacobi)| = {dx:.3e} m")
    assert not same and dx <= START_BOUND


def foreign_text(foreign, kind="cs"):
    return open(THEIR_PLANT).read().replace('"../../target/foreign/ForeignPlant.fmu"', f'"{foreign[kind]}"')


@pytest.mark.parametrize("what, edit, named", [
    ("unknown variable", lambda t: t.replace('u = "pump_speed"', 'u = "pump_sped"'), "pump_sped"),
    ("required missing", lambda t: t.replace('u = "pump_speed"\n', ""), "'u' (required"),
    ("causality", lambda t: t.replace('u = "pump_speed"', 'u = "rod.velocity"'), "causality is output"),
    ("type", lambda t: t.replace('x_vel = "rod.velocity"', 'x_vel = "sensor.ok"'), "'sensor.ok' is Boolean"),
    ("unit", lambda t: t.replace('x_pos = "rod.position"', 'x_pos = "rod.position_mm"'), "unit mm"),
    ("unknown parameter", lambda t: t.replace("substeps = 4", "model = 1"), "has no variable 'model'"),
    ("not a parameter", lambda t: t.replace("substeps = 4", '"rod.position" = 1.0'), "only parameters and inputs"),
    ("Model Exchange only", None, "does not support Co-Simulation"),
])
def test_mismatches_are_refused_with_the_engines_message(what, edit, named, tmp_path, foreign):
    text = foreign_text(foreign, "me") if edit is None else edit(foreign_text(foreign))
    sc = tmp_path / "bad.toml"
    sc.write_text(text)
    out = tmp_path / "bad.ssp"
    r = subprocess.run([PACKAGER, "ssp-scenario", str(sc), str(out), "--fmu-dir", FMU_DIR], capture_output=True, text=True)
    e = subprocess.run([EHA, "cosim", str(sc), "--out", str(tmp_path), "--fmu-dir", FMU_DIR], capture_output=True, text=True)
    assert (r.returncode, e.returncode) == (1, 2), (r.stderr, e.stderr)
    assert r.stderr.startswith("error: ssp-scenario: ") and e.stderr.startswith("error: cosim: ")
    message = r.stderr[len("error: ssp-scenario: "):]
    assert message == e.stderr[len("error: cosim: "):], (r.stderr, e.stderr)
    assert named in message and "plant FMU" in message, (what, message)
    assert ("ForeignPlantME.fmu" if edit is None else foreign["cs"]) in message
    assert not out.exists()


def test_two_writes_are_byte_identical(tmp_path, fmus, foreign):
    for scenario in (THEIR_PLANT, os.path.join(ROOT, "scenarios", "default.toml")):
        a, b = tmp_path / "a.ssp", tmp_path / "b" / "b.ssp"
        b.parent.mkdir(exist_ok=True)
        package(scenario, a)
        package(scenario, b)
        assert a.read_bytes() == b.read_bytes(), scenario
