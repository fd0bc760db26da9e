"""fmpy loads the packaged linux64 binary (built against glibc 2.17 by
scripts/build_fmus.sh) and its closed loop reproduces the committed golden
traces (tests/golden/traces.toml) bit for bit, as the native loop, the C
master, Wine and qemu do (tests/golden_traces.rs, tests/platform.rs)."""
import hashlib
import os
import tomllib

import numpy as np
import pytest

from conftest import ROOT
from eha_fmu import cosim


def goldens():
    with open(os.path.join(ROOT, "tests", "golden", "traces.toml"), "rb") as f:
        return {t["scenario"]: t for t in tomllib.load(f)["trace"]}


# Two scenarios keep this quick: the default loop (nonlinear plant, RK4, SSMCF,
# uniform noise) and the physical plant with Gaussian noise and a sine reference.
@pytest.mark.parametrize("scenario", ["scenarios/default.toml", "tests/golden/scenarios/physical_sine_gaussian.toml"])
@pytest.mark.compat(importer="fmpy", fmu="both", fmi_version="2.0", platform="linux64",
                    check="closed loop reproduces the golden trace bit for bit")
def test_fmpy_linux64_reproduces_the_golden_trace(fmus, scenario):
    golden = goldens()[scenario]
    rows = cosim.run(cosim.load_scenario(os.path.join(ROOT, scenario)), progress=False)
    data = np.ascontiguousarray(rows, dtype="<f8").tobytes()
    assert rows.shape == (golden["rows"], 17)
    for s in golden["samples"]:
        got = rows[s["row"], cosim.COLUMNS.index(s["column"])]
        assert got == s["value"], (s, got)
    assert hashlib.sha256(data).hexdigest() == golden["sha256"]
