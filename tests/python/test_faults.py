"""Faults through the FMUs from fmpy: the plant's injected sensor faults and
the controller's z_*_valid inputs, fault outputs and logFaults messages,
against the native loop bit for bit (NaN where a dropout blanks a sensor)."""
import os

import numpy as np
import pytest

from conftest import ROOT, native
from eha_fmu import cosim

FMPY = dict(importer="fmpy", fmu="both", fmi_version="2.0", platform="linux64")
FAULTS = """
[plant]
model = 3
stiction = true
fault_dropout_start = 0.30
fault_dropout_duration = 0.05
fault_spike_time = 0.50
fault_spike_pos = 1e-3
fault_spike_vel = 0.1
fault_freeze_start = 0.70
fault_freeze_duration = 0.05
fault_bias_start = 0.90
fault_bias_duration = 0.02
fault_bias_pos = 2e-4
fault_burst_start = 1.0
fault_burst_duration = 0.05
fault_burst_vel = 5e-3
"""


@pytest.mark.parametrize("master", cosim.MASTERS)
@pytest.mark.compat(check="sensor faults injected in EhaPlant (dropout, spike, freeze, bias, burst): the FMU loop equals the native loop bit for bit, fault status included", **FMPY)
def test_faulty_loop_through_the_fmus_equals_the_native_loop(master, tmp_path):
    path = tmp_path / "faults.toml"
    path.write_text(f'name = "faults"\nstop_time = 1.2\nmaster = "{master}"\n[controller]\nalgorithm = 2\n' + FAULTS)
    ref = native(str(path), str(tmp_path))
    faults = []
    rows = cosim.run(cosim.load_scenario(str(path)), progress=False, faults=faults)
    assert rows.shape[0] == ref.shape[0]
    assert np.array_equal(rows, ref[:, :17], equal_nan=True)
    fault = np.array(faults)
    assert np.array_equal(fault, ref[:, 19].astype(int))
    z = cosim.COLUMNS.index("z_pos")
    # the dropout blanks the plant's sensors for 50 samples, and the
    # controller reports missing measurements and coasting for each
    out = np.isnan(rows[:, z])
    assert out.sum() == 50 and np.all(fault[out] & 1) and np.all(fault[out] & 16)
    # the spike is rejected; the loop tracks through the dropout, the spike
    # and the freeze (a bias, after it, is a sensor that lies consistently:
    # once the gate has widened the loop follows it, 2e-4 m off)
    assert fault[500] & 4 and fault[500] & 8
    e = np.abs(rows[:, cosim.COLUMNS.index("x_pos")] - rows[:, cosim.COLUMNS.index("ref_pos")])
    assert np.max(e[:900]) < 1e-4 and np.max(e) < 3e-4


def controller(tmp_path, logging=False):
    unit = cosim.Unit(os.path.join(ROOT, "fmu", "EhaController.fmu"), "controller", {}, echo=False)
    if logging:
        unit.fmu.setDebugLogging(True, ["logFaults"])
    return unit


@pytest.mark.compat(check="z_pos_valid = false: a NaN measurement is ignored, counted and reported (fault, fault_missing, logFaults)", importer="fmpy", fmu="EhaController", fmi_version="2.0", platform="linux64")
def test_an_invalid_measurement_is_ignored_counted_and_logged(tmp_path):
    c = controller(tmp_path, logging=True)
    z = c.refs(["z_pos", "z_vel"])
    valid = c.refs(["z_pos_valid", "z_vel_valid"])
    fault, missing = c.refs(["fault"]), c.refs(["fault_missing"])
    try:
        assert c.fmu.getBoolean(valid) == [True, True]
        for k in range(10):
            c.fmu.doStep(currentCommunicationPoint=k * 1e-3, communicationStepSize=1e-3)
        assert c.fmu.getInteger(fault) == [0]
        c.fmu.setReal(z, [float("nan"), float("nan")])
        c.fmu.setBoolean(valid, [False, False])
        for k in range(10, 13):
            c.fmu.doStep(currentCommunicationPoint=k * 1e-3, communicationStepSize=1e-3)
        status = c.fmu.getInteger(fault)[0]
        assert status & 1 and status & 2 and status & 16, status
        assert c.fmu.getInteger(missing) == [3]
        assert np.all(np.isfinite(c.fmu.getReal(c.refs(["u", "xhat_pos"]))))
        logged = [m for _, cat, m in c.messages if cat == "logFaults"]
        assert len(logged) == 1 and "position missing" in logged[0], logged
    finally:
        c.close()


@pytest.mark.compat(check="a NaN measurement with z_pos_valid = true is refused at doStep, naming the input", importer="fmpy", fmu="EhaController", fmi_version="2.0", platform="linux64")
def test_a_nan_measurement_marked_valid_is_an_error_naming_it(tmp_path):
    c = controller(tmp_path)
    try:
        c.fmu.setReal(c.refs(["z_vel"]), [float("nan")])
        with pytest.raises(Exception):  # noqa: B017 (fmpy raises its own class per FMI version)
            c.fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e-3)
        assert "z_vel_valid" in c.errors(), c.errors()
    finally:
        c.fmu.freeInstance()
