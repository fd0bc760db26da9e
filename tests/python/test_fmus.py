"""Each FMU alone: validation, checkers, binaries, simulate_fmu."""
import os
import shutil
import subprocess
import zipfile

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu

from conftest import per_fmu

FMPY = dict(importer="fmpy", fmi_version="2.0", platform="linux64")


@pytest.mark.parametrize("name", per_fmu("fmpy", "fmpy validate (FMI 2.0 schema and rules): no problem"))
def test_fmpy_validation_reports_nothing(fmus, name):
    assert validate_fmu(fmus[name]) == []


@pytest.mark.parametrize("name", per_fmu("fmutool", "fmutool -check: compliant with FMI 2.0, no semantic error, no warning"))
def test_fmutool_check_reports_no_problem(fmus, name):
    exe = shutil.which("fmutool") or os.path.join(os.path.dirname(os.sys.executable), "fmutool")
    r = subprocess.run([exe, "-input", fmus[name], "-check"], capture_output=True, text=True)
    text = (r.stdout + r.stderr).lower()
    assert r.returncode == 0, text
    assert "seems to be compliant with fmi-2.0" in text, text
    assert "no semantic error" in text, text
    assert "warning" not in text, text


@pytest.mark.parametrize("name", ["EhaController", "EhaPlant"])
def test_archive_layout_libraries_and_symbols(fmus, name, tmp_path):
    with zipfile.ZipFile(fmus[name]) as z:
        names = sorted(z.namelist())
        assert names == ["binaries/linux64/%s.so" % name, "modelDescription.xml"]
        z.extractall(tmp_path)
    so = tmp_path / "binaries" / "linux64" / f"{name}.so"
    ldd = subprocess.run(["ldd", str(so)], capture_output=True, text=True, check=True).stdout
    allowed = ("linux-vdso", "libc.so", "libm.so", "libpthread", "libdl", "ld-linux", "libgcc_s")
    for line in ldd.strip().splitlines():
        assert any(a in line for a in allowed), line
    syms = subprocess.run(["nm", "-D", "--defined-only", str(so)], capture_output=True, text=True, check=True).stdout.split()
    exported = {s for s in syms if s.startswith("fmi2")}
    ours = {s for i, s in enumerate(syms) if i % 3 == 2 and syms[i - 1] in ("T", "t")}
    assert {"fmi2Instantiate", "fmi2DoStep", "fmi2GetFMUstate", "fmi2DeSerializeFMUstate", "fmi2GetRealStatus", "fmi2CancelStep"} <= exported
    assert ours <= exported | {"_init", "_fini"}, ours - exported
    # 25 common + 9 co-simulation functions of FMI 2.0
    assert len(exported) == 34


@pytest.mark.compat(fmu="EhaPlant", check="simulate_fmu with an input signal: the linear plant's DC gain", **FMPY)
def test_plant_alone_with_an_input_signal(fmus):
    t = np.linspace(0, 1, 11)
    sig = np.array(list(zip(t, np.where(t < 0.5, 20.0, -20.0))), dtype=[("time", float), ("u", float)])
    r = simulate_fmu(fmus["EhaPlant"], stop_time=1.0, output_interval=1e-3, input=sig,
                     start_values={"model": 1, "process_noise": 0, "measurement_noise": 0})
    # the linear plant's DC velocity gain is 13.1/39165 per rad/s
    v = r["x_vel"]
    assert v[400] == pytest.approx(20 * 13.1 / 39165, rel=0.02)
    assert v[-1] == pytest.approx(-20 * 13.1 / 39165, rel=0.02)


@pytest.mark.compat(fmu="EhaController", check="simulate_fmu open loop: finite outputs, reference runs", **FMPY)
def test_controller_alone_open_loop(fmus):
    r = simulate_fmu(fmus["EhaController"], stop_time=0.5, output_interval=1e-3)
    assert np.all(np.isfinite(r["u"]))
    assert r["ref_pos"][-1] > 0
