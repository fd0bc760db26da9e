"""The FMI 3.0 Co-Simulation FMUs (fmu/fmi3/) from fmpy: schema validation,
the closed loop through FMU3Slave against the FMI 2.0 loop and the native
loop, FMU-state rollback and serialization, h = Ts/2 and 3 Ts."""
import os

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi3 import FMU3Slave
from fmpy.validation import validate_fmu

from conftest import ROOT, native
from eha_fmu import cosim

FMU3_DIR = os.path.join(ROOT, "fmu", "fmi3")
SCENARIOS = os.path.join(ROOT, "scenarios")
NAMES = ("EhaController", "EhaPlant")


def fmu3(name):
    p = os.path.join(FMU3_DIR, f"{name}.fmu")
    assert os.path.exists(p), f"{p} missing: run scripts/build_fmus.sh"
    return p


class Unit3:
    """One FMI 3.0 instance with name-based access (cosim.Unit for FMI 3.0)."""

    def __init__(self, path, name, params):
        self.md = read_model_description(path)
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.dir = extract(path)
        self.fmu = FMU3Slave(guid=self.md.guid, unzipDirectory=self.dir,
                             modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=name)
        self.fmu.instantiate()
        self.fmu.enterInitializationMode(startTime=0.0)
        for k, v in params.items():
            self.set(k, v)
        self.fmu.exitInitializationMode()

    def set(self, name, value):
        var = self.vars[name]
        if var.type == "Float64":
            self.fmu.setFloat64([var.valueReference], [float(value)])
        elif var.type == "Int32":
            self.fmu.setInt32([var.valueReference], [int(value)])
        else:
            self.fmu.setBoolean([var.valueReference], [bool(value)])

    def refs(self, names):
        return [self.vars[n].valueReference for n in names]

    def step(self, t, h):
        event, terminate, early, last = self.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        assert not (event or terminate or early), (event, terminate, early)
        assert last == t + h
        return last

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()


def run3(scenario, step=None):
    """cosim.run's master (Gauss-Seidel, controller first) over the FMI 3.0 FMUs."""
    ctrl = Unit3(fmu3("EhaController"), "controller", scenario["controller"])
    plant = Unit3(fmu3("EhaPlant"), "plant", scenario["plant"])
    ts = float(scenario["controller"].get("Ts", 1e-3))
    h = ts if step is None else step
    n = int(np.ceil(scenario["stop_time"] / h - 1e-9))
    z_in, c_out = ctrl.refs(["z_pos", "z_vel", "z_acc"]), ctrl.refs(cosim.CTRL_OUT)
    u_in, p_out = plant.refs(["u"]), plant.refs(cosim.PLANT_OUT)
    rows = np.empty((n, len(cosim.COLUMNS)))
    try:
        for k in range(n):
            t = k * h
            x = plant.fmu.getFloat64(p_out)
            ctrl.fmu.setFloat64(z_in, [x[3], x[4], x[2]])
            ctrl.step(t, h)
            c = ctrl.fmu.getFloat64(c_out)
            plant.fmu.setFloat64(u_in, c[:1])
            plant.step(t, h)
            rows[k] = [t, c[0], *x, *c[1:]]
    finally:
        ctrl.close()
        plant.close()
    return rows


def _short(stop=0.6):
    sc = cosim.load_scenario(os.path.join(SCENARIOS, "default.toml"))
    sc["stop_time"] = stop
    return sc


@pytest.mark.compat(importer="fmpy", fmu="both", fmi_version="3.0", platform="x86_64-linux",
                    check="fmpy validate: zero problems")
@pytest.mark.parametrize("name", NAMES)
def test_fmpy_validates_the_fmi3_fmus(name):
    problems = validate_fmu(fmu3(name))
    assert problems == [], problems


@pytest.mark.parametrize("name", NAMES)
def test_fmi3_description_has_the_fmi2_variables(name):
    # same names, value references, causalities, variabilities and starts
    v2 = {v.name: v for v in read_model_description(os.path.join(ROOT, "fmu", f"{name}.fmu")).modelVariables}
    md3 = read_model_description(fmu3(name))
    v3 = {v.name: v for v in md3.modelVariables if v.causality != "independent"}
    t = [v for v in md3.modelVariables if v.causality == "independent"]
    assert [(v.name, v.type, v.valueReference) for v in t] == [("time", "Float64", 0)]
    assert md3.fmiVersion == "3.0" and list(v2) == list(v3)
    kind = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean"}
    for n, a in v2.items():
        b = v3[n]
        assert (a.valueReference, a.causality, a.variability) == (b.valueReference, b.causality, b.variability), n
        assert kind[a.type] == b.type, n
        assert a.start == b.start, n
        if a.unit:
            assert b.declaredType.unit == a.unit, n
    assert md3.guid == read_model_description(os.path.join(ROOT, "fmu", f"{name}.fmu")).guid


@pytest.mark.compat(importer="fmpy", fmu="both", fmi_version="3.0", platform="x86_64-linux",
                    check="closed loop (FMU3Slave) equals the FMI 2.0 loop and the native loop bit for bit")
@pytest.mark.parametrize("name", ["default", "smcf_linear"])
def test_fmi3_loop_equals_fmi2_loop_and_native_loop_bit_for_bit(name, tmp_path):
    path = os.path.join(SCENARIOS, f"{name}.toml")
    sc = cosim.load_scenario(path)
    rows3 = run3(sc)
    rows2 = cosim.run(sc, progress=False)
    ref = native(path, str(tmp_path))
    assert np.array_equal(rows3, rows2), np.max(np.abs(rows3 - rows2))
    assert np.array_equal(rows3, ref[:, :17]), np.max(np.abs(rows3 - ref[:, :17]))
    assert cosim.metrics(rows3)["u_max"] > 1.0


@pytest.mark.compat(importer="fmpy", fmu="both", fmi_version="3.0", platform="x86_64-linux",
                    check="h = Ts/2 and h = 3 Ts equal the FMI 2.0 loop bit for bit")
@pytest.mark.parametrize("factor", [0.5, 3.0])
def test_other_step_sizes_equal_the_fmi2_loop(factor):
    h = factor * 1e-3
    rows3 = run3(_short(), step=h)
    rows2 = cosim.run(_short(), step=h, progress=False)
    assert np.array_equal(rows3, rows2), np.max(np.abs(rows3 - rows2))
    if factor == 0.5:
        full = run3(_short(), step=1e-3)
        assert np.array_equal(rows3[::2, 1:], full[:, 1:])


@pytest.mark.compat(importer="fmpy", fmu="both", fmi_version="3.0", platform="x86_64-linux",
                    check="FMU state rollback and serialization reproduce the trajectory bit for bit")
@pytest.mark.parametrize("name", NAMES)
def test_fmu_state_rollback_and_serialization(name):
    u = Unit3(fmu3(name), "s", {})
    outs = [v.valueReference for v in u.md.modelVariables if v.causality == "output" and v.type == "Float64"]
    ins = [v.valueReference for v in u.md.modelVariables if v.causality == "input" and v.type == "Float64"]
    h = 1e-3

    def go(k0, n):
        ys = []
        for k in range(k0, k0 + n):
            u.fmu.setFloat64(ins, [1e-3 * np.sin(0.01 * k + i) for i in range(len(ins))])
            u.step(k * h, h)
            ys.append(u.fmu.getFloat64(outs))
        return np.array(ys)

    try:
        go(0, 50)
        state = u.fmu.getFMUState()
        blob = u.fmu.serializeFMUState(state)
        first = go(50, 100)
        u.fmu.setFMUState(state)
        again = go(50, 100)
        assert np.array_equal(first, again)
        restored = u.fmu.deserializeFMUState(blob)
        go(150, 10)
        u.fmu.setFMUState(restored)
        third = go(50, 100)
        assert np.array_equal(first, third)
        assert np.any(first != 0.0)
        u.fmu.freeFMUState(state)
        u.fmu.freeFMUState(restored)
    finally:
        u.close()


def test_illegal_calls_are_refused_with_a_message():
    msgs = []
    md = read_model_description(fmu3("EhaController"))
    d = extract(fmu3("EhaController"))
    fmu = FMU3Slave(guid=md.guid, unzipDirectory=d, modelIdentifier="EhaController", instanceName="x")
    fmu.instantiate(logMessage=lambda env, status, cat, msg: msgs.append(msg.decode()))
    with pytest.raises(Exception, match="status 3"):
        fmu.doStep(0.0, 1e-3)  # Instantiated: not yet in Step Mode
    assert any("fmi3DoStep: illegal call sequence in state Instantiated" in m for m in msgs), msgs
    fmu.freeInstance()
