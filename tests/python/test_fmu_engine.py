"""The Rust FMU engine (src/cosim/, `eha cosim`, `eha campaign --engine fmu`,
campaign engine "fmu-native") against the fmpy master on the same FMUs: the
same rows and the same metrics, bit for bit, under both master orders; and
the foreign test plant (tests/foreign/) in the loop through it."""
import importlib.util
import os
import subprocess

import numpy as np
import pyarrow.parquet as pq
import pytest

from conftest import EHA, FMU_DIR, ROOT
from eha_fmu import cosim
from eha_fmu.campaign.engines import METRICS, run_batch
from eha_fmu.campaign.run import run_campaign
from eha_fmu.campaign.spec import Campaign

CI16 = os.path.join(ROOT, "scenarios", "campaigns", "ci_16.toml")
SCENARIOS = ["default", "smcf_linear", "dsmc_ekf"]


def foreign_fmus():
    """The foreign test FMUs (tests/foreign/build.py): {"cs": path, "me": path}."""
    spec = importlib.util.spec_from_file_location("foreign_build", os.path.join(ROOT, "tests", "foreign", "build.py"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod.build()


def rust_cosim(scenario, out, master):
    p = subprocess.run([EHA, "cosim", scenario, "--master", master, "--out", str(out), "--fmu-dir", FMU_DIR],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    return p


@pytest.mark.parametrize("master", cosim.MASTERS)
@pytest.mark.parametrize("name", SCENARIOS)
def test_rust_master_rows_equal_fmpy(fmus, tmp_path, name, master):
    path = os.path.join(ROOT, "scenarios", f"{name}.toml")
    sc = cosim.load_scenario(path)
    rows = cosim.run(sc, fmu_dir=FMU_DIR, progress=False, master=master)
    p = rust_cosim(path, tmp_path, master)
    assert "controller.u (u) -> plant.u (u)" in p.stderr  # the connections made are printed
    csv = tmp_path / f"{sc['name']}_fmu.csv"
    with open(csv) as f:
        assert f.readline().strip() == ",".join(cosim.COLUMNS)
    r = np.loadtxt(csv, delimiter=",", skiprows=1)
    assert r.shape == rows.shape
    assert np.array_equal(r, rows)  # %.18e round-trips every double: the same bits
    assert cosim.metrics(r) == cosim.metrics(rows)


def test_fmu_native_campaign_equals_fmpy_bit_for_bit(fmus):
    c = Campaign(CI16)
    base = os.path.join(ROOT, "scenarios", "default.toml")
    runs = [{k: r[k] for k in ("run_id", "master", "stop_time", "controller", "plant") if k in r} for r in c.runs]
    rust = run_batch("fmu-native", base, runs, fmu_dir=FMU_DIR)
    fmpy = run_batch("fmu", base, runs, fmu_dir=FMU_DIR)
    native = run_batch("native", base, runs)
    assert [o["status"] for o in rust] == ["ok"] * 16 == [o["status"] for o in fmpy]
    for m in METRICS:
        assert [o[m] for o in rust] == [o[m] for o in fmpy] == [o[m] for o in native], m
    assert [o["samples"] for o in rust] == [o["samples"] for o in fmpy]


def test_fmu_native_engine_in_a_campaign(fmus, tmp_path):
    from eha_fmu.campaign.run import client_for
    client, cluster = client_for(workers=2)
    try:
        c = Campaign(CI16)
        a = run_campaign(c, str(tmp_path / "rust"), engine="fmu-native", client=client, progress=False, fmu_dir=FMU_DIR)
        b = run_campaign(c, str(tmp_path / "native"), engine="native", client=client, progress=False)
    finally:
        client.close()
        cluster.close()
    ta, tb = pq.read_table(a["path"]).sort_by("run_id"), pq.read_table(b["path"]).sort_by("run_id")
    assert ta.num_rows == tb.num_rows == 16
    for m in ["status", *METRICS]:
        assert ta.column(m).to_pylist() == tb.column(m).to_pylist(), m


FOREIGN = """
name = "foreign_smcf"
stop_time = 1.0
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
substeps = 4
[fmus]
plant = "{plant}"
controller = "{controller}"
[fmus.plant_map]
u = "pump_speed"
x_pos = "rod.position"
x_vel = "rod.velocity"
x_acc = "rod.acceleration"
z_pos = "rod.position"
z_vel = "rod.velocity"
z_pos_valid = "sensor.ok"
"""


def test_foreign_plant_through_the_rust_engine(fmus, tmp_path):
    plant = foreign_fmus()["cs"]
    sc = tmp_path / "foreign.toml"
    sc.write_text(FOREIGN.format(plant=plant, controller=fmus["EhaController"]))
    for master in cosim.MASTERS:
        p = rust_cosim(str(sc), tmp_path, master)
        assert "controller.u (u) -> plant.u (pump_speed)" in p.stderr
        r = np.loadtxt(tmp_path / "foreign_smcf_fmu.csv", delimiter=",", skiprows=1)
        assert r.shape == (1000, 17) and np.all(np.isfinite(r))
        # the linear plant tracks the reference within a millimetre
        assert np.max(np.abs(r[:, 10] - r[:, 2])) < 1e-3
    # a unit that is not ours is refused before anything runs, naming both
    sc.write_text(FOREIGN.format(plant=plant, controller=fmus["EhaController"]).replace(
        'x_pos = "rod.position"', 'x_pos = "rod.position_mm"'))
    p = subprocess.run([EHA, "cosim", str(sc), "--out", str(tmp_path)], capture_output=True, text=True)
    assert p.returncode == 2
    assert "x_pos" in p.stderr and "rod.position_mm" in p.stderr and "mm" in p.stderr and plant in p.stderr


def test_foreign_fmus_are_valid_for_fmpy():
    from fmpy import read_model_description
    f = foreign_fmus()
    versions = {k: read_model_description(p).fmiVersion for k, p in f.items()}  # validates each
    assert versions == {"cs": "2.0", "me": "2.0", "cs3": "3.0"}
    assert read_model_description(f["me"]).coSimulation is None
    assert read_model_description(f["cs"]).coSimulation.modelIdentifier == "ForeignPlant"


@pytest.mark.parametrize("kind", ["cs", "cs3"])
def test_foreign_plant_rust_engine_equals_fmpy(fmus, tmp_path, kind):
    """The foreign plant (FMI 2.0 and 3.0) with our controller: eha cosim's
    rows equal eha_fmu.cosim's (fmpy) bit for bit, both orders; and a batch
    on it through both campaign engines gives the same metrics."""
    plant = foreign_fmus()[kind]
    sc_path = tmp_path / "foreign.toml"
    sc_path.write_text(FOREIGN.format(plant=plant, controller=fmus["EhaController"]))
    for master in cosim.MASTERS:
        rows = cosim.run(cosim.load_scenario(str(sc_path)), fmu_dir=FMU_DIR, progress=False, master=master)
        rust_cosim(str(sc_path), tmp_path, master)
        r = np.loadtxt(tmp_path / "foreign_smcf_fmu.csv", delimiter=",", skiprows=1)
        assert r.shape == rows.shape and np.array_equal(r, rows), master
    runs = [{"run_id": 0, "plant": {"gain": 12.0}}, {"run_id": 1, "master": "jacobi", "plant": {"substeps": 2}},
            {"run_id": 2, "plant": {"substeps": 0}}, {"run_id": 3, "stop_time": 0.25, "controller": {"smc_kc": 20.0}}]
    rust = run_batch("fmu-native", str(sc_path), runs, fmu_dir=FMU_DIR, base_dir=str(tmp_path))
    fmpy = run_batch("fmu", str(sc_path), runs, fmu_dir=FMU_DIR, base_dir=str(tmp_path))
    assert [o["status"] for o in rust] == ["ok", "ok", "refused", "ok"] == [o["status"] for o in fmpy]
    for m in METRICS:
        assert [o[m] for o in rust] == [o[m] for o in fmpy], m


@pytest.mark.parametrize("master", cosim.MASTERS)
def test_three_components_rust_engine_equals_fmpy(fmus, tmp_path, master):
    """Controller, plant and EhaLoad (the load port exchanged at t_k in both
    orders): eha cosim's rows equal eha_fmu.cosim's bit for bit."""
    load = os.path.join(FMU_DIR, "EhaLoad.fmu")
    sc_path = tmp_path / "loaded.toml"
    sc_path.write_text(f'name = "loaded"\nstop_time = 0.5\n[controller]\nalgorithm = 2\n[plant]\nmodel = 3\n'
                       f'stiction = true\n[load]\nforce = 200.0\n[fmus]\nload = "{load}"\n')
    rows = cosim.run(cosim.load_scenario(str(sc_path)), fmu_dir=FMU_DIR, progress=False, master=master)
    p = rust_cosim(str(sc_path), tmp_path, master)
    assert "load.f_ext (f_ext) -> plant.f_ext (f_ext)" in p.stderr and "plant.x_pos (x_pos) -> load.x_pos" in p.stderr
    r = np.loadtxt(tmp_path / "loaded_fmu.csv", delimiter=",", skiprows=1)
    assert r.shape == rows.shape and np.array_equal(r, rows)
