"""Foreign FMUs in the loop and in campaigns (eha_fmu.components): an FMU this
project does not build (tests/python/foreign/ThirdPartyActuator.py, built
with pythonfmu) as the plant, with a connection map from our names to its
own; every misfit refused before anything runs, naming it."""
import os
import shutil
import subprocess
import sys
import textwrap
import zipfile

import numpy as np
import pytest

from conftest import ROOT
from eha_fmu import components, cosim
from eha_fmu.campaign.spec import Campaign, CampaignError

BIN = os.path.dirname(sys.executable)
SOURCE = os.path.join(ROOT, "tests", "python", "foreign", "ThirdPartyActuator.py")
MAP = {"u": "pump_speed", "x_pos": "rod_position", "x_vel": "rod_velocity", "x_acc": "rod_acceleration",
       "z_pos": "rod_position", "z_vel": "rod_velocity"}
# our linear plant without noise, quantisation or pump limit: the equation the foreign FMU integrates
QUIET = {"model": 1, "process_noise": 0, "measurement_noise": 0, "quantum": 0.0, "u_max": 1e9}


@pytest.fixture(scope="module")
def foreign(tmp_path_factory):
    out = tmp_path_factory.mktemp("foreign")
    shutil.copy(SOURCE, out)
    subprocess.run([os.path.join(BIN, "pythonfmu"), "build", "-f", "ThirdPartyActuator.py", "-d", str(out)],
                   cwd=out, check=True, capture_output=True)
    path = out / "ThirdPartyActuator.fmu"
    assert path.exists()
    return str(path)


def edited(src, dst, edit):
    """A copy of the FMU with its modelDescription.xml passed through edit(text)."""
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w", zipfile.ZIP_DEFLATED) as zout:
        for item in zin.infolist():
            data = zin.read(item.filename)
            if item.filename == "modelDescription.xml":
                data = edit(data.decode()).encode()
            zout.writestr(item, data)
    return str(dst)


def scenario(plant_fmu, mapping=MAP, plant=None, stop=1.0, **extra):
    sc = cosim.load_scenario(os.path.join(ROOT, "scenarios", "smcf_linear.toml"))
    sc.update(stop_time=stop, **extra)
    sc["plant"] = dict(plant or {})
    sc["fmus"] = {"plant": plant_fmu, "plant_map": dict(mapping)}
    return sc


@pytest.mark.compat(importer="fmpy", fmu="ThirdPartyActuator (pythonfmu)", fmi_version="2.0",
                    platform="x86_64-linux", check="foreign plant with a connection map in our loop")
@pytest.mark.parametrize("master", cosim.MASTERS)
def test_foreign_plant_follows_our_plant(foreign, master):
    # The same linear EHA as our EhaPlant model 1, under another name and integrator:
    # the loop through the map must reproduce our plant's loop to RK4's error.
    rows = cosim.run(scenario(foreign), progress=False, master=master)
    sc = scenario(foreign)
    del sc["fmus"]
    sc["plant"] = QUIET
    ref = cosim.run(sc, progress=False, master=master)
    col = {n: i for i, n in enumerate(cosim.COLUMNS)}
    assert rows.shape == ref.shape == (1000, len(cosim.COLUMNS))
    dx = np.max(np.abs(rows[:, col["x_pos"]] - ref[:, col["x_pos"]]))
    assert dx < 1e-10, dx
    # and the loop tracks: SMCF's error on this plant, far below the reference's 1 mm amplitude
    assert 0 < cosim.metrics(rows)["tracking_max_pos"] < 5e-5
    # the mapped measurement is the rod position itself
    assert np.array_equal(rows[:, col["z_pos"]], rows[:, col["x_pos"]])


def test_foreign_parameters_by_their_name_and_ours(foreign):
    base = cosim.run(scenario(foreign), progress=False)
    slower = cosim.run(scenario(foreign, plant={"gain": 13.1 * 0.8}), progress=False)
    via_map = cosim.run(scenario(foreign, mapping={**MAP, "b": "gain"}, plant={"b": 13.1 * 0.8}), progress=False)
    assert not np.array_equal(base, slower)
    assert np.array_equal(slower, via_map)


@pytest.mark.parametrize("what,mapping,plant,message", [
    ("unknown name", {**MAP, "u": "pump"}, {}, "has no variable 'pump' (mapped from our 'u')"),
    ("required missing", {k: v for k, v in MAP.items() if k not in ("x_pos", "z_pos")}, {},
     "has no variable 'x_pos', which the plant must have"),
    ("causality", {**MAP, "u": "rod_velocity"}, {}, "'rod_velocity' (our 'u') has causality output; the plant's 'u' must be an input"),
    ("type", {**MAP, "z_pos_valid": "rod_position"}, {}, "'rod_position' (our 'z_pos_valid') is of type Real; the plant's 'z_pos_valid' is Boolean"),
    ("unknown parameter", MAP, {"stiction": True}, "[plant] sets 'stiction', and ThirdPartyActuator has no variable 'stiction'"),
    ("output as parameter", MAP, {"rod_position": 1.0}, "only parameters and inputs can be set"),
])
def test_mismatches_are_named(foreign, what, mapping, plant, message):
    with pytest.raises(components.Mismatch) as e:
        cosim.run(scenario(foreign, mapping=mapping, plant=plant), progress=False)
    assert message in str(e.value), (what, str(e.value))
    assert "plant (ThirdPartyActuator.fmu)" in str(e.value)


def test_unit_mismatch_and_model_exchange_are_refused(foreign, tmp_path):
    def in_mm(t):
        t = t.replace('<ScalarVariable name="rod_position" valueReference="1" causality="output">\n\t\t\t<Real/>',
                      '<ScalarVariable name="rod_position" valueReference="1" causality="output">\n\t\t\t<Real unit="mm"/>')
        return t.replace("\t<LogCategories>", '\t<UnitDefinitions><Unit name="mm"><BaseUnit m="1" factor="0.001"/></Unit>'
                         "</UnitDefinitions>\n\t<LogCategories>")
    mm = edited(foreign, tmp_path / "mm.fmu", in_mm)
    assert 'unit="mm"' in zipfile.ZipFile(mm).read("modelDescription.xml").decode()
    with pytest.raises(components.Mismatch) as e:
        cosim.run(scenario(mm), progress=False)
    assert "'rod_position' (our 'x_pos') is in 'mm'; the plant's 'x_pos' is in 'm' (units are not converted" in str(e.value)

    def to_me(t):
        start = t.index("<CoSimulation")
        end = t.index("/>", start) + 2
        return t[:start] + '<ModelExchange modelIdentifier="ThirdPartyActuator"/>' + t[end:]
    me = edited(foreign, tmp_path / "me.fmu", to_me)
    with pytest.raises(components.Mismatch, match="has no Co-Simulation interface"):
        cosim.run(scenario(me), progress=False)


def test_bad_fmus_tables(foreign):
    with pytest.raises(components.Mismatch, match="unknown key 'plnt'"):
        cosim.run({**scenario(foreign), "fmus": {"plnt": foreign}}, progress=False)
    with pytest.raises(components.Mismatch, match="no FMU at"):
        cosim.run({**scenario(foreign), "fmus": {"plant": foreign + ".missing"}}, progress=False)


def _campaign(tmp_path, foreign, top=""):
    base = tmp_path / "base.toml"
    base.write_text(textwrap.dedent(f"""
        name = "foreign_base"
        stop_time = 0.5
        [controller]
        algorithm = 1
        surface = 0
        c_pos = 358.0318
        c_vel = 196.2450
        c_acc = 35.8423
        smc_kc = 10.0
        smc_psi_c = 10.0
        friction_comp = 0.0
        [plant]
        substeps = 8.0
        [fmus]
        plant = "vendor/{os.path.basename(foreign)}"
        [fmus.plant_map]
        """) + "\n".join(f'{k} = "{v}"' for k, v in MAP.items()) + "\nb = \"gain\"\n")
    os.makedirs(tmp_path / "vendor", exist_ok=True)
    shutil.copy(foreign, tmp_path / "vendor")
    camp = tmp_path / "c.toml"
    camp.write_text(textwrap.dedent("""
        name = "foreign_campaign"
        base = "base.toml"
        master = ["gauss-seidel", "jacobi"]
        TOP
        [uncertain]
        "plant.b" = { relative = [0.8, 1.2] }
        "plant.omega_n2" = { relative = [0.8, 1.2] }
        [design]
        plan = "corners"
        """).replace("TOP", top))
    return str(camp)


def test_campaign_on_a_foreign_plant(foreign, tmp_path):
    c = Campaign(_campaign(tmp_path, foreign))
    assert len(c.runs) == 8 and set(c.foreign) == {"plant"}
    assert sorted({r["plant"]["b"] for r in c.runs}) == pytest.approx([13.1 * 0.8, 13.1 * 1.2])
    out = tmp_path / "out"
    # the native engine runs our models only: refused, naming the FMU
    r = subprocess.run([os.path.join(BIN, "eha-campaign"), c.path, "--out", str(out), "--no-progress"],
                       capture_output=True, text=True)
    assert r.returncode == 2 and "ThirdPartyActuator.fmu" in r.stderr and "--engine fmu" in r.stderr
    r = subprocess.run([os.path.join(BIN, "eha-campaign"), c.path, "--out", str(out), "--no-progress",
                        "--engine", "fmu", "--workers", "2"], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    import pyarrow.parquet as pq
    t = pq.read_table(out / "results.parquet").to_pandas()
    assert len(t) == 8 and set(t.status) == {"ok"}, t[["status", "message"]]
    # each run is the loop on that corner: the first run again, by hand
    first = t.sort_values("run_id").iloc[0]
    sc = scenario(foreign, mapping={**MAP, "b": "gain"}, stop=0.5,
                  plant={"substeps": 8.0, "b": float(first["plant.b"]), "omega_n2": float(first["plant.omega_n2"])},
                  master=first["master"])
    m = cosim.metrics(cosim.run(sc, progress=False))
    assert m["tracking_max_pos"] == first["tracking_max_pos"]


def test_campaign_refuses_our_shorthands_on_a_foreign_plant(foreign, tmp_path):
    with pytest.raises(CampaignError, match="noise: sets our plant's parameters, and the base's plant is ThirdPartyActuator.fmu"):
        Campaign(_campaign(tmp_path, foreign, top='noise = "none"'))


def test_connector_table_is_our_modelDescription():
    import xml.etree.ElementTree as ET
    for role, model in (("controller", "EhaController"), ("plant", "EhaPlant"), ("load", "EhaLoad")):
        md = ET.parse(os.path.join(ROOT, "modelDescription", f"{model}.xml")).getroot()
        ours = {sv.get("name"): (sv.get("causality"), sv[0].tag, sv[0].get("unit")) for sv in md.iter("ScalarVariable")}
        for name, spec in components.CONNECTORS[role].items():
            if name in ours:
                assert ours[name] == spec, (role, name)
            else:
                raise AssertionError(f"{role}.{name} is not a variable of {model}")


def test_readme_example_runs(tmp_path):
    # README "Your own plant FMU in the loop": the C plant of tests/foreign/ where the
    # example scenario expects it, the loop from Rust and from fmpy, the campaign file valid.
    import importlib.util
    spec = importlib.util.spec_from_file_location("foreign_build", os.path.join(ROOT, "tests", "foreign", "build.py"))
    build = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(build)
    built = build.build()
    assert os.path.samefile(built["cs"], os.path.join(ROOT, "target", "foreign", "ForeignPlant.fmu"))
    scen = os.path.join(ROOT, "scenarios", "foreign", "their_plant.toml")
    r = subprocess.run([os.path.join(ROOT, "target", "release", "eha"), "cosim", scen, "--out", str(tmp_path)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "controller.u (u) -> plant.u (pump_speed)" in r.stdout + r.stderr
    rust = np.loadtxt(tmp_path / "their_plant_fmu.csv", delimiter=",", skiprows=1)
    rows = cosim.run(cosim.load_scenario(scen), progress=False)
    assert np.array_equal(rows, rust)
    assert cosim.metrics(rows)["tracking_max_pos"] < 5e-5
    c = Campaign(os.path.join(ROOT, "scenarios", "foreign", "their_box.toml"))
    assert len(c.runs) == 202 and set(c.foreign) == {"plant"}
    # the loop as an SSP package (its runs: test_ssp_scenario.py), into a folder it makes
    ssp = tmp_path / "out" / "their_plant.ssp"
    r = subprocess.run([os.path.join(ROOT, "target", "release", "fmu_package"), "ssp-scenario", scen, str(ssp)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "controller.u (u) -> plant.u (pump_speed)" in r.stderr
    assert "resources/ForeignPlant.fmu" in zipfile.ZipFile(ssp).namelist()
