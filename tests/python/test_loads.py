"""The plant's load port and EhaLoad.fmu through fmpy: the loaded loop
(EhaPlant's test load) equals the native loop bit for bit under both
orders, the three-component loop (controller, plant, load) runs and the
load's force reaches the plant, a force on a model without a force balance
is refused naming f_ext, and EhaLoad validates in both FMI versions."""
import os

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu

from conftest import FMU_DIR, native
from eha_fmu import cosim

FMPY = dict(importer="fmpy", fmu="both", fmi_version="2.0", platform="linux64")
LOADS = """
[plant]
model = 3
stiction = true
load_step_force = 200.0
load_step_time = 0.3
load_ramp_rate = -500.0
load_ramp_start = 0.6
load_ramp_duration = 0.2
load_sine_amplitude = 100.0
load_sine_freq = 3.0
load_sine_start = 0.9
"""


@pytest.mark.parametrize("master", cosim.MASTERS)
@pytest.mark.compat(check="load forces on EhaPlant (test load step, ramp, sine): the FMU loop equals the native loop bit for bit", **FMPY)
def test_loaded_loop_through_the_fmus_equals_the_native_loop(master, tmp_path):
    path = tmp_path / "loads.toml"
    path.write_text(f'name = "loads"\nstop_time = 1.5\nmaster = "{master}"\n[controller]\nalgorithm = 2\n' + LOADS)
    ref = native(str(path), str(tmp_path))
    rows = cosim.run(cosim.load_scenario(str(path)), progress=False)
    assert rows.shape[0] == ref.shape[0]
    assert np.array_equal(rows, ref[:, :17])
    # the load moved the loop: the step's error is far above the load-free loop's
    e = np.abs(rows[:, cosim.COLUMNS.index("x_pos")] - rows[:, cosim.COLUMNS.index("ref_pos")])
    assert np.max(e[300:500]) > 1e-4 > np.max(e[200:300])


def three(stop=2.0, step=None, master=None, **load):
    sc = {"name": "loaded", "stop_time": stop, "controller": {"algorithm": 2},
          "plant": {"model": 3, "stiction": True}, "fmus": {"load": os.path.join(FMU_DIR, "EhaLoad.fmu")},
          "load": load}
    return cosim.run_loaded(sc, step=step, progress=False, master=master)


@pytest.mark.parametrize("master", cosim.MASTERS)
@pytest.mark.compat(check="three components (controller, plant, EhaLoad): x_pos, x_vel -> load, f_ext -> plant; the load's force reaches the plant", importer="fmpy", fmu="EhaLoad", fmi_version="2.0", platform="linux64")
def test_the_three_component_loop_carries_the_load_force(master):
    rows, extra = three(master=master, force=200.0)
    f = extra[:, cosim.LOAD_COLUMNS.index("f_ext")]
    # 200 N on the load mass reaches the rod through the coupling
    assert abs(np.mean(f[1000:]) - 200.0) < 10.0, np.mean(f[1000:])
    # and the oil holds it: A dP pushes back (within the Coulomb friction)
    fh = extra[:, cosim.LOAD_COLUMNS.index("f_hyd")]
    assert abs(np.mean(fh[1000:] + f[1000:])) < 50.0
    e = np.abs(rows[:, cosim.COLUMNS.index("x_pos")] - rows[:, cosim.COLUMNS.index("ref_pos")])
    assert np.max(e[1000:]) < 5e-5
    # a scenario naming the load FMU in [fmus] runs the same loop from run()
    sc = {"name": "loaded", "stop_time": 0.2, "controller": {"algorithm": 2}, "plant": {"model": 3},
          "fmus": {"load": os.path.join(FMU_DIR, "EhaLoad.fmu")}, "load": {"force": 200.0}, "master": master}
    assert np.array_equal(cosim.run(sc, progress=False), three(stop=0.2, master=master, force=200.0)[0])


def test_a_coupling_too_stiff_for_the_step_diverges_and_a_shorter_step_runs():
    # 1e7 N/m: omega_c = 1225 rad/s; h = 1 ms (omega_c h = 1.2) is unstable,
    # h = 0.25 ms runs (docs/robustness.md, "The coupled load loop")
    rows, extra = three(stop=1.0, step=2.5e-4, coupling_stiffness=1e7)
    assert np.max(np.abs(extra[:, 0])) < 50.0
    try:
        rows, extra = three(stop=1.0, coupling_stiffness=1e7)
        assert np.max(np.abs(extra[:, 0])) > 1e3
    except cosim.Diverged:
        pass


@pytest.mark.compat(check="a non-zero f_ext on the reduced model is refused at doStep, naming f_ext and the model", importer="fmpy", fmu="EhaPlant", fmi_version="2.0", platform="linux64")
def test_a_force_on_the_reduced_model_is_refused_naming_f_ext():
    u = cosim.Unit(os.path.join(FMU_DIR, "EhaPlant.fmu"), "plant", {"model": 2}, echo=False)
    try:
        u.fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e-3)
        u.set("f_ext", 10.0)
        with pytest.raises(FMICallException):
            u.fmu.doStep(currentCommunicationPoint=1e-3, communicationStepSize=1e-3)
        assert "'f_ext'" in u.errors() and "model = 2" in u.errors(), u.errors()
    finally:
        u.fmu.freeInstance()


@pytest.mark.compat(check="fmpy validate: zero problems", importer="fmpy", fmu="EhaLoad", fmi_version="3.0", platform="x86_64-linux")
def test_fmpy_validates_the_fmi3_load():
    assert validate_fmu(os.path.join(FMU_DIR, "fmi3", "EhaLoad.fmu")) == []
