"""Robustness through a real importer (fmpy): illegal calls are refused and
explained, a serialized FMU state restored in another process continues to
the bit (fmpy#811 was a crash there), a diverging loop ends a simulate_fmu
run early and honestly, and fmi2Reset makes an instance reusable."""
import os
import subprocess
import sys

import numpy as np
import pytest
from fmpy import calloc, extract, free, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
    fmi2Error,
)


class Unit:
    """One instance with a logger that keeps every message."""

    def __init__(self, path, name="u"):
        self.md = read_model_description(path)
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=extract(path),
                             modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=name)
        self.messages = []

        def log(env, instance, status, category, message):
            self.messages.append((status, category.decode(), message.decode()))

        cb = fmi2CallbackFunctions()
        cb.logger = fmi2CallbackLoggerTYPE(log)
        cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        self._cb = cb
        self.fmu.instantiate(callbacks=cb)

    def init(self, **params):
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        for k, v in params.items():
            var = next(x for x in self.md.modelVariables if x.name == k)
            if var.type == "Real":
                self.fmu.setReal([var.valueReference], [float(v)])
            elif var.type == "Integer":
                self.fmu.setInteger([var.valueReference], [int(v)])
            else:
                self.fmu.setBoolean([var.valueReference], [bool(v)])
        self.fmu.exitInitializationMode()

    def errors(self):
        return [m for s, _, m in self.messages if s == fmi2Error]


@pytest.mark.compat(importer="fmpy", fmu="both", fmi_version="2.0", platform="linux64", check="illegal calls raise FMICallException with the FMU's message")
def test_illegal_calls_raise_and_are_explained(fmus):
    for name in ("EhaController", "EhaPlant"):
        u = Unit(fmus[name])
        with pytest.raises(FMICallException) as e:
            u.fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e-3)
        assert e.value.status == fmi2Error
        assert any("fmi2DoStep: illegal call sequence in state Instantiated" in m for m in u.errors()), u.messages
        # After fmi2Error: reset works, and the instance runs normally.
        u.fmu.reset()
        u.init()
        u.fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e-3)
        # A fixed parameter after initialization, an output, an unknown reference.
        output = next(v for v in u.md.modelVariables if v.causality == "output")
        for vr, word in ((u.vr["Ts"], '"Ts"'), (u.vr["Ts"], "fixed parameter"),
                         (output.valueReference, f'"{output.name}"'), (output.valueReference, "is an output"),
                         (9999, "unknown value reference 9999")):
            u.fmu.reset()
            u.init()
            u.messages.clear()
            with pytest.raises(FMICallException):
                u.fmu.setReal([vr], [1.0])
            assert any(word in m for m in u.errors()), u.messages
        u.fmu.terminate()
        u.fmu.freeInstance()


def _loop(c, p, n, trace):
    vz = [p.vr["z_pos"], p.vr["z_vel"]]
    cz = [c.vr["z_pos"], c.vr["z_vel"]]
    out = [c.vr[x] for x in ("u", "xhat_pos", "xhat_vel", "xhat_acc", "s")]
    pout = [p.vr[x] for x in ("x_pos", "x_vel", "x_acc", "z_pos", "z_vel")]
    t0 = c.fmu.getRealStatus(2)  # fmi2LastSuccessfulTime
    for k in range(n):
        t = round(t0 / 1e-3 + k) * 1e-3
        c.fmu.setReal(cz, p.fmu.getReal(vz))
        c.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=1e-3)
        p.fmu.setReal([p.vr["u"]], c.fmu.getReal([c.vr["u"]]))
        p.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=1e-3)
        trace.append(c.fmu.getReal(out) + p.fmu.getReal(pout))
    return trace


CHILD = r"""
import sys, numpy as np
sys.path.insert(0, sys.argv[1])
from test_fmi_robustness import Unit, _loop
c, p = Unit(sys.argv[2], "c"), Unit(sys.argv[3], "p")
for u, f in ((c, sys.argv[4]), (p, sys.argv[5])):
    s = u.fmu.deSerializeFMUstate(open(f, "rb").read())
    u.fmu.setFMUstate(s)
    u.fmu.freeFMUstate(s)
np.save(sys.argv[6], np.array(_loop(c, p, 300, [])))
"""


@pytest.mark.compat(importer="fmpy", fmu="both", fmi_version="2.0", platform="linux64", check="FMU state serialized, restored in another process: bit for bit")
def test_a_serialized_state_continues_bit_for_bit_in_another_process(fmus, tmp_path):
    c, p = Unit(fmus["EhaController"], "c"), Unit(fmus["EhaPlant"], "p")
    c.init()
    p.init()
    _loop(c, p, 500, [])
    states = [u.fmu.getFMUstate() for u in (c, p)]
    files = []
    for u, s, n in ((c, states[0], "c.bin"), (p, states[1], "p.bin")):
        f = tmp_path / n
        f.write_bytes(u.fmu.serializeFMUstate(s))
        files.append(str(f))
    here = np.array(_loop(c, p, 300, []))
    # The same continuation after a rollback in this process ...
    for u, s in zip((c, p), states):
        u.fmu.setFMUstate(s)
        u.fmu.freeFMUstate(s)
    assert np.array_equal(np.array(_loop(c, p, 300, [])), here)
    # ... and in a fresh process that never ran the loop.
    out = tmp_path / "child.npy"
    subprocess.run([sys.executable, "-c", CHILD, os.path.dirname(__file__), fmus["EhaController"],
                    fmus["EhaPlant"], *files, str(out)], check=True, timeout=120)
    there = np.load(out)
    assert there.shape == here.shape and np.array_equal(there.view(np.uint64), here.view(np.uint64))


@pytest.mark.compat(importer="fmpy", fmu="both", fmi_version="2.0", platform="linux64", check="bad FMU-state bytes raise and are explained; the process survives")
def test_bad_state_bytes_raise_in_fmpy_and_the_process_survives(fmus):
    u = Unit(fmus["EhaPlant"])
    u.init()
    good = u.fmu.serializeFMUstate(u.fmu.getFMUstate())
    other = Unit(fmus["EhaController"])
    other.init()
    foreign = other.fmu.serializeFMUstate(other.fmu.getFMUstate())
    for bad in (good[:-1], good[:20], b"", b"x" * 500, foreign, good[:40] + bytes([good[40] ^ 1]) + good[41:]):
        u.messages.clear()
        with pytest.raises(FMICallException):
            u.fmu.deSerializeFMUstate(bad)
        assert any(m.startswith("fmi2DeSerializeFMUstate: ") for m in u.errors()), u.messages


@pytest.mark.compat(importer="fmpy", fmu="EhaPlant", fmi_version="2.0", platform="linux64", check="a diverging plant ends simulate_fmu with fmi2Discard and a message")
def test_a_diverging_plant_ends_simulate_fmu_early_and_says_so(fmus, capsys):
    # A linear, open-loop unstable custom reduced plant: a3 < 0 without the friction
    # terms that would bound it; x grows like exp(3000 t) past any physical range.
    r = simulate_fmu(fmus["EhaPlant"], stop_time=2.0, output_interval=1e-3,
                     start_values={"model": 2, "param_set": 0, "a3": -3000.0, "a11": 0.0, "a12": 0.0, "a13": 0.0,
                                   "x0_acc": 1.0})
    t = r["time"]
    assert 0.001 < t[-1] < 1.0, "the run must stop where the plant diverged"
    assert np.all(np.isfinite(r["x_acc"])) and abs(r["x_acc"][-1]) > 1e6
    out = capsys.readouterr().out
    assert "[DISCARD] fmi2DoStep: step from" in out and "diverged" in out, out


@pytest.mark.compat(importer="fmpy", fmu="EhaPlant", fmi_version="2.0", platform="linux64", check="fmi2Reset makes an instance reusable like a fresh one")
def test_reset_makes_an_instance_reusable_like_a_fresh_one(fmus):
    path = fmus["EhaPlant"]
    md = read_model_description(path)
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(path),
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="sweep")
    fmu.instantiate()
    runs = []
    for seed in (3, 4, 3):
        r = simulate_fmu(path, stop_time=0.2, output_interval=1e-3, fmu_instance=fmu,
                         start_values={"seed": seed, "u": 30.0})
        runs.append(r["z_pos"].copy())
        fmu.reset()
    fmu.freeInstance()
    assert np.array_equal(runs[0], runs[2]) and not np.array_equal(runs[0], runs[1])
    fresh = simulate_fmu(path, stop_time=0.2, output_interval=1e-3, start_values={"seed": 3, "u": 30.0})
    assert np.array_equal(fresh["z_pos"], runs[0])
