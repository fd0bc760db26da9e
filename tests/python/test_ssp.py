"""fmu/EhaLoop.ssp (src/ssp.rs): SSP 1.0 schemas, structure against the
embedded FMUs, one parameter set per scenario with the scenario's values,
and fmpy's SSP runner against our own master.

fmpy's runner (fmpy.ssp.simulation.simulate_ssp) is a Jacobi master: at each
step every component gets its inputs from the connector values of the
previous step, steps, and only then are the connections applied; connector
values start at 0. Our master (eha_fmu.cosim) is Gauss-Seidel by default,
so the plant there gets the u of the current sample. The runner is checked
three ways: bit for bit against fmpy's loop rebuilt from our master's FMU
wrapper (cosim.Unit) with parameters taken from the TOML file, not from the
.ssv, for every parameter set; against cosim.run(master="jacobi"), equal bit
for bit when the plant starts at zero outputs; and within a measured bound
against the default Gauss-Seidel cosim.run, the difference being the
one-sample delay of u.
"""
import os
import tomllib
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.ssp.simulation import simulate_ssp
from fmpy.ssp.ssd import read_ssd, read_ssv
from lxml import etree

from conftest import ROOT
from eha_fmu import cosim

SSP = os.path.join(ROOT, "fmu", "EhaLoop.ssp")
SCENARIOS = os.path.join(ROOT, "scenarios")
STEMS = sorted(os.path.splitext(f)[0] for f in os.listdir(SCENARIOS) if f.endswith(".toml"))
SCHEMA_DIR = os.path.join(os.path.dirname(__import__("fmpy").__file__), "ssp", "schema")
COMPONENTS = {"controller": "EhaController", "plant": "EhaPlant"}
WITH_LOAD = {**COMPONENTS, "load": "EhaLoad"}
LOOP = {("plant", "z_pos", "controller", "z_pos"), ("plant", "z_vel", "controller", "z_vel"),
        ("plant", "z_pos_valid", "controller", "z_pos_valid"),
        ("plant", "z_vel_valid", "controller", "z_vel_valid"),
        ("controller", "u", "plant", "u")}
# the plant's load port as the system's input (0 unless a larger system connects it)
PORT = ("", "f_ext", "plant", "f_ext")
FULL_STATE = LOOP | {("plant", "x_acc", "controller", "z_acc")}
VARIANT = "EhaLoopFullState.ssd"
# the three-component variant: the load on the plant's load port
LOAD_VARIANT = "EhaLoopLoad.ssd"
LOADED = LOOP | {("plant", "x_pos", "load", "x_pos"), ("plant", "x_vel", "load", "x_vel"),
                 ("load", "f_ext", "plant", "f_ext")}
COMPAT = dict(importer="fmpy.ssp", fmu="EhaLoop.ssp", fmi_version="2.0", platform="linux64")


@pytest.fixture(scope="module")
def ssp():
    assert os.path.exists(SSP), f"{SSP} missing: run scripts/build_fmus.sh"
    return SSP


@pytest.fixture(scope="module")
def model_descriptions(ssp):
    return {c: read_model_description(os.path.join(ROOT, "fmu", f"{m}.fmu")) for c, m in WITH_LOAD.items()}


def scenario(stem):
    with open(os.path.join(SCENARIOS, f"{stem}.toml"), "rb") as f:
        return tomllib.load(f)


def needs_full_state(stem):
    return scenario(stem).get("controller", {}).get("algorithm") == 7


@pytest.mark.compat(check="every .ssd and .ssv validates against the SSP 1.0 XSD schemas fmpy ships", **COMPAT)
def test_every_file_validates_against_the_ssp_1_0_schemas(ssp):
    schemas = {ext: etree.XMLSchema(file=os.path.join(SCHEMA_DIR, xsd)) for ext, xsd in
               ((".ssd", "SystemStructureDescription.xsd"), (".ssv", "SystemStructureParameterValues.xsd"))}
    with zipfile.ZipFile(ssp) as z:
        names = [n for n in z.namelist() if os.path.splitext(n)[1] in schemas]
        assert "SystemStructure.ssd" in names and VARIANT in names
        # SSP 1.0: variants are further .ssd files in the package root
        assert {n for n in names if n.endswith(".ssd")} == {"SystemStructure.ssd", VARIANT, LOAD_VARIANT}
        for n in names:
            schema = schemas[os.path.splitext(n)[1]]
            doc = etree.fromstring(z.read(n))
            assert schema.validate(doc), f"{n}: {schema.error_log}"
    # and the schema does reject a broken document (the check can fail)
    bad = etree.fromstring(zipfile.ZipFile(ssp).read("SystemStructure.ssd"))
    bad.find("{*}System/{*}Connections/{*}Connection").attrib.pop("endConnector")
    assert not schemas[".ssd"].validate(bad)


def ssd_of(ssp, variant, tmp_path):
    """fmpy reads only SystemStructure.ssd: repackage with `variant` in its place."""
    if variant == "SystemStructure.ssd":
        return ssp
    out = os.path.join(tmp_path, "variant.ssp")
    with zipfile.ZipFile(ssp) as src, zipfile.ZipFile(out, "w") as dst:
        for n in src.namelist():
            if n != "SystemStructure.ssd":
                dst.writestr("SystemStructure.ssd" if n == variant else n, src.read(n))
    return out


@pytest.mark.parametrize("variant", ["SystemStructure.ssd", VARIANT, LOAD_VARIANT])
@pytest.mark.compat(check="read_ssd: components, typed connectors with units, connections, bindings", **COMPAT)
def test_structure_matches_the_embedded_fmus(ssp, model_descriptions, variant, tmp_path):
    ssd = read_ssd(ssd_of(ssp, variant, tmp_path))
    units = {u.name for u in ssd.units}
    comps = {c.name: c for c in ssd.system.elements}
    components = WITH_LOAD if variant == LOAD_VARIANT else COMPONENTS
    assert set(comps) == set(components)
    with zipfile.ZipFile(ssp) as z:
        for name, model in components.items():
            c = comps[name]
            assert c.source == f"resources/{model}.fmu"
            # the package carries exactly the FMUs scripts/build_fmus.sh built
            with open(os.path.join(ROOT, "fmu", f"{model}.fmu"), "rb") as f:
                assert z.read(c.source) == f.read()
            md = model_descriptions[name]
            got = {k.name: k.kind for k in c.connectors}
            assert got == {v.name: v.causality for v in md.modelVariables}
        root = etree.fromstring(z.read(variant))
    ns = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
          "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
          "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
          "oms": "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd"}
    for comp in root.findall("ssd:System/ssd:Elements/ssd:Component", ns):
        md_vars = {v.name: v for v in model_descriptions[comp.get("name")].modelVariables}
        for k in comp.findall("ssd:Connectors/ssd:Connector", ns):
            (t,) = list(k)
            v = md_vars[k.get("name")]
            assert etree.QName(t).localname == v.type
            assert t.get("unit") == v.unit, k.get("name")
            if v.unit:
                assert v.unit in units
    conns = {(c.startElement or "", c.startConnector, c.endElement, c.endConnector) for c in ssd.system.connections}
    assert conns == {"SystemStructure.ssd": LOOP | {PORT}, VARIANT: FULL_STATE | {PORT}, LOAD_VARIANT: LOADED}[variant]
    # the system's own connector, typed as the plant's input
    system = {k.name: k.kind for k in ssd.system.connectors}
    assert system == ({} if variant == LOAD_VARIANT else {"f_ext": "input"})
    (binding, *inline) = ssd.system.parameterBindings
    assert binding.source == "resources/default.ssv"
    fixed = {p.name: p.value for b in inline for s in b.parameterValues for p in s.parameters}
    assert fixed == ({"controller.algorithm": "7"} if variant == VARIANT else {})
    # fixed-step co-simulation at the controller's period, for OMSimulator;
    # the load variant at the step its coupling needs (docs/robustness.md)
    master = root.find("ssd:System/ssd:Annotations/ssc:Annotation/oms:Annotations/"
                       "oms:SimulationInformation/oms:FixedStepMaster", ns)
    assert master.get("description") == "oms-ma"
    step = model_descriptions["controller"].defaultExperiment.stepSize
    assert float(step) == 1e-3
    assert float(master.get("stepSize")) == (5e-4 if variant == LOAD_VARIANT else 1e-3)
    exp = root.find("ssd:DefaultExperiment", ns)
    assert float(exp.get("startTime")) == 0.0
    assert float(exp.get("stopTime")) == scenario("default").get("stop_time", 8.0)


@pytest.mark.compat(check="every scenario has its .ssv; every value, type and unit equals the scenario's", **COMPAT)
def test_every_scenario_has_its_parameter_set_with_its_values(ssp, model_descriptions):
    with zipfile.ZipFile(ssp) as z:
        ssvs = sorted(n[len("resources/"):-4] for n in z.namelist() if n.endswith(".ssv"))
    assert ssvs == STEMS, "a scenario without its .ssv, or an .ssv without its scenario"
    for stem in STEMS:
        sc = scenario(stem)
        ps = read_ssv(ssp, resource=f"resources/{stem}.ssv")  # validates too
        assert ps.name == sc.get("name", stem)
        got = {p.name: p for p in ps.parameters}
        want = {f"{c}.{k}": v for c in COMPONENTS for k, v in sc.get(c, {}).items()}
        assert set(got) == set(want), stem
        for name, value in want.items():
            comp, var = name.split(".", 1)
            v = next(x for x in model_descriptions[comp].modelVariables if x.name == var)
            p = got[name]
            assert v.causality == "parameter" and p.type == v.type, name
            if v.type == "Real":
                # exact: the text parses back to the scenario's double
                assert float(p.value) == float(value) and p.unit == v.unit, (stem, name, p.value)
            elif v.type == "Integer":
                assert int(p.value) == value, (stem, name)
            else:
                assert p.value == ("true" if value else "false"), (stem, name)
        # the description tells which system the set belongs to
        with zipfile.ZipFile(ssp) as z:
            desc = etree.fromstring(z.read(f"resources/{stem}.ssv")).get("description")
        assert (VARIANT if needs_full_state(stem) else "SystemStructure.ssd") in desc


def parameter_set(ssp, stem):
    ps = read_ssv(ssp, resource=f"resources/{stem}.ssv")
    for p in ps.parameters:
        # fmpy.ssp sets a Boolean as `value != 0.0` on the attribute text,
        # so "false" would become true: hand it a bool (none of the committed
        # scenarios sets a Boolean today).
        if p.type == "Boolean":
            p.value = p.value == "true"
    return ps


def jacobi(sc, h, stop):
    """fmpy.ssp's loop with our master's FMU wrapper: connector values start
    at 0, every component steps on the values of the previous step, then the
    connections are applied; time accumulates as t += h. Boolean connectors
    start at 0 too: the controller's first sample has z_*_valid false, so it
    starts on its initial estimate, as it would with z = 0."""
    units = {"controller": cosim.Unit(os.path.join(ROOT, "fmu", "EhaController.fmu"), "controller", sc["controller"]),
             "plant": cosim.Unit(os.path.join(ROOT, "fmu", "EhaPlant.fmu"), "plant", sc["plant"])}
    conns = FULL_STATE if sc["controller"].get("algorithm") == 7 else LOOP
    ins = {"controller": ["z_pos", "z_vel", "z_acc"], "plant": ["u"]}
    flags = {"controller": cosim.VALID, "plant": []}
    val = {(c, n): 0.0 for c in units for n in ins[c]}
    val.update({(c, n): False for c in units for n in flags[c]})
    outs = {"controller": cosim.CTRL_OUT, "plant": cosim.PLANT_OUT}
    flag_outs = {"controller": [], "plant": cosim.VALID}
    rows, t = [], 0.0
    try:
        while t < stop:
            out = {}
            for c in ("controller", "plant"):  # the order of the .ssd's Elements
                u = units[c]
                # only the connected inputs change; the others stay 0 = their start
                u.fmu.setReal(u.refs(ins[c]), [val[(c, n)] for n in ins[c]])
                if flags[c]:
                    u.fmu.setBoolean(u.refs(flags[c]), [val[(c, n)] for n in flags[c]])
                u.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
                out.update({(c, n): x for n, x in zip(outs[c], u.fmu.getReal(u.refs(outs[c])))})
                if flag_outs[c]:
                    got = u.fmu.getBoolean(u.refs(flag_outs[c]))
                    out.update({(c, n): bool(x) for n, x in zip(flag_outs[c], got)})
            for se, sc_, ee, ec in conns:
                val[(ee, ec)] = out[(se, sc_)]
            rows.append((t, out))
            t += h
    finally:
        for u in units.values():
            u.close()
    return rows


def short(stem, limit):
    sc = cosim.load_scenario(os.path.join(SCENARIOS, f"{stem}.toml"))
    sc["stop_time"] = min(sc["stop_time"], limit)
    return sc


def run_ssp(ssp, stem, sc, tmp_path):
    variant = VARIANT if needs_full_state(stem) else "SystemStructure.ssd"
    h = float(sc["controller"].get("Ts", 1e-3))
    return simulate_ssp(ssd_of(ssp, variant, tmp_path), stop_time=sc["stop_time"], step_size=h,
                        parameter_set=parameter_set(ssp, stem)), h


@pytest.mark.parametrize("stem", STEMS)
@pytest.mark.compat(check="simulate_ssp with each scenario's .ssv equals a Jacobi replay through cosim.Unit bit for bit", **COMPAT)
def test_simulate_ssp_runs_every_parameter_set_like_our_jacobi_loop(ssp, stem, tmp_path):
    sc = short(stem, 0.25)
    res, h = run_ssp(ssp, stem, sc, tmp_path)
    ref = jacobi(sc, h, sc["stop_time"])
    assert len(res) == len(ref) >= round(sc["stop_time"] / h)
    assert np.array_equal(res["time"], [t for t, _ in ref])
    for (c, n) in ref[0][1]:
        col = res[f"{c}.{n}"]
        want = np.array([o[(c, n)] for _, o in ref])
        assert np.array_equal(col, want), (stem, c, n, np.max(np.abs(col - want)))
    # the loop is alive: the command moves (not a pair of zero traces)
    assert np.max(np.abs(res["controller.u"])) > 0.0


@pytest.mark.compat(check="default loop for 8 s: fmpy.ssp (Jacobi) vs our Gauss-Seidel master within the one-sample-delay bound", **COMPAT)
def test_simulate_ssp_default_loop_is_our_master_delayed_by_one_sample(ssp, tmp_path):
    """Over the full default scenario, the Jacobi run differs from cosim.run
    only by the delay of u: both track the reference, and the position
    traces stay within a bound measured for this loop (see the README)."""
    sc = short("default", 8.0)
    res, h = run_ssp(ssp, "default", sc, tmp_path)
    gs = cosim.run(sc, progress=False)
    n = len(gs)
    assert len(res) >= n
    col = {c: i for i, c in enumerate(cosim.COLUMNS)}
    x_ssp, x_gs = res["plant.x_pos"][:n], gs[:, col["x_pos"]]
    ref = gs[:, col["ref_pos"]]
    # plant output at row k: fmpy records it after the plant's step, i.e. at
    # t_{k+1}; cosim's row k holds it at t_k
    diff = np.max(np.abs(x_ssp[:-1] - x_gs[1:]))
    track_ssp = np.max(np.abs(ref[1:] - x_ssp[:-1]))
    track_gs = np.max(np.abs(ref - x_gs))
    print(f"max |x_pos(ssp) - x_pos(cosim)| = {diff:.3e} m; tracking max {track_ssp:.3e} m vs {track_gs:.3e} m")
    assert diff > 0.0, "Jacobi and Gauss-Seidel cannot agree bit for bit with a one-sample delay"
    assert diff <= DELAY_BOUND_POS
    assert track_ssp <= JACOBI_TRACK_BOUND


# Measured on the default loop (8 s, h = Ts = 1 ms, the robust defaults on the
# physical plant with stiction; printed by the test). The controller
# estimates the master's one-sample delay and compensates it
# (controller_filter/delay.rs): under Jacobi it tracks to 9.5e-6 m (native
# loop, master = "jacobi"; 1.6e-4 m before the compensation), under
# Gauss-Seidel to 6.8e-6 m, so the two traces differ by about as much. The
# bounds leave a factor of about 2-3.
DELAY_BOUND_POS = 5e-5
JACOBI_TRACK_BOUND = 3e-5


PACKAGER = os.path.join(ROOT, "target", "release", "fmu_package")


def test_the_packager_reproduces_the_package_byte_for_byte(ssp, tmp_path):
    import subprocess
    out = tmp_path / "again.ssp"
    subprocess.run([PACKAGER, "ssp", os.path.join(ROOT, "fmu"), SCENARIOS, str(out)], check=True, capture_output=True)
    with open(ssp, "rb") as f:
        assert out.read_bytes() == f.read(), "fmu/EhaLoop.ssp is not what the packager generates"


@pytest.mark.parametrize("text, named", [
    ("[controller]\nalgorithm = 2\nnot_a_parameter = 1\n", "not_a_parameter"),
    ("[plant]\nmodel = 1.5\n", "model"),
    ("[controller]\nu = 1.0\n", "u"),
    ("[extra]\nx = 1\n", "extra"),
])
def test_the_packager_refuses_a_bad_scenario_and_names_it(tmp_path, text, named):
    import shutil
    import subprocess
    d = tmp_path / "scenarios"
    d.mkdir()
    shutil.copy(os.path.join(SCENARIOS, "default.toml"), d)
    (d / "broken.toml").write_text(text)
    r = subprocess.run([PACKAGER, "ssp", os.path.join(ROOT, "fmu"), str(d), str(tmp_path / "x.ssp")],
                       capture_output=True, text=True)
    assert r.returncode == 1 and "broken.toml" in r.stderr and named in r.stderr, r.stderr


@pytest.mark.parametrize("stem", ["b2_smc_periodic", "default"])
@pytest.mark.compat(check="full scenario: fmpy.ssp follows cosim.py's Jacobi master within the bound of its first sample (fmpy's connectors start at 0 and false)", **COMPAT)
def test_simulate_ssp_equals_our_jacobi_master(ssp, stem, tmp_path):
    """cosim.run(master="jacobi") is our master in fmpy's order. The one
    difference left: fmpy's connector values start at 0 (False for the
    Boolean z_*_valid), cosim hands the controller the plant's outputs after
    initialisation. So the controller's first sample is a missing
    measurement under fmpy.ssp (it starts on its initial estimate, reported
    in fault) and a measured one under cosim: the runs differ from there by
    a bound measured here. After the first sample both see the same
    measurements, so the difference is the loop's response to one sample."""
    sc = short(stem, 100.0)
    res, h = run_ssp(ssp, stem, sc, tmp_path)
    jac = cosim.run(dict(sc), progress=False, master="jacobi")
    n = len(jac)
    assert len(res) >= n
    col = {c: i for i, c in enumerate(cosim.COLUMNS)}
    # fmpy's row k holds the plant outputs after its step (t_{k+1}); cosim's at t_k
    x_ssp, x_jac = res["plant.x_pos"][:n - 1], jac[1:, col["x_pos"]]
    initial = jac[0, [col["z_pos"], col["z_vel"], col["x_acc"]]]
    diff = np.max(np.abs(x_ssp - x_jac))
    print(f"{stem}: initial outputs {initial}, max |x_pos(ssp) - x_pos(cosim jacobi)| = {diff:.3e} m")
    # the first sample moves the trace by about as much as the loop's
    # tracking error under Jacobi (1.0e-5 m with the delay compensated;
    # 1.6e-4 m before); bound about 3x
    assert 0.0 < diff <= 3e-5
