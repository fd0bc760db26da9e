import json
import os
import re
import subprocess

import pytest

from eha_fmu import paths

ROOT = paths.root()
EHA = paths.eha_bin(required=False)
FMU_DIR = paths.fmu_dir()


@pytest.fixture(scope="session")
def fmus():
    """The FMUs, built by scripts/build_fmus.sh before the suite runs."""
    paths = {n: os.path.join(FMU_DIR, f"{n}.fmu") for n in ("EhaController", "EhaPlant", "EhaLoad")}
    for p in paths.values():
        assert os.path.exists(p), f"{p} missing: run scripts/build_fmus.sh"
    return paths


def native(scenario_path, out):
    """Run the native closed loop; return its trace as an array."""
    import numpy as np
    subprocess.run([EHA, "run", scenario_path, "--out", out], check=True, capture_output=True)
    name = os.path.splitext(os.path.basename(scenario_path))[0]
    import tomllib
    with open(scenario_path, "rb") as f:
        name = tomllib.load(f).get("name", name)
    return np.loadtxt(os.path.join(out, f"{name}_native.csv"), delimiter=",", skiprows=1)


# --- Compatibility records (docs/compatibility.md) -------------------------
# A test that exercises an importer x FMU x FMI version x platform carries
#   @pytest.mark.compat(importer=..., fmu=..., fmi_version=..., platform=..., check=...)
# (several marks for several cells); its outcome is appended as one JSON line
# per mark to target/compat/pytest-<module>-<function>.jsonl, which
# eha-report compatibility turns into the table.

COMPAT_DIR = os.path.join(ROOT, "target", "compat")
COMPAT_KEYS = ("importer", "fmu", "fmi_version", "platform", "check")
# Python distributions behind the importers the marks name.
IMPORTER_DISTRIBUTIONS = {"fmpy": "fmpy", "fmpy.ssp": "fmpy", "fmutool": "fmu-manipulation-toolbox"}
_compat_files_this_session = set()


def pytest_configure(config):
    config.addinivalue_line(
        "markers",
        "compat(importer, fmu, fmi_version, platform, check, importer_version=None): "
        "record this test's outcome as a cell of docs/compatibility.md",
    )


def importer_version(importer):
    from importlib import metadata
    dist = IMPORTER_DISTRIBUTIONS.get(importer)
    if dist is None:
        return ""
    try:
        return metadata.version(dist)
    except metadata.PackageNotFoundError:
        return "not installed"


def compat_record(mark, outcome, detail):
    missing = [k for k in COMPAT_KEYS if k not in mark.kwargs]
    unknown = set(mark.kwargs) - set(COMPAT_KEYS) - {"importer_version"}
    if missing or unknown or mark.args:
        raise pytest.UsageError(f"compat mark: missing {missing}, unknown {sorted(unknown)}, "
                                f"positional {mark.args}: use keywords {COMPAT_KEYS}")
    rec = {k: str(mark.kwargs[k]) for k in COMPAT_KEYS}
    rec["importer_version"] = mark.kwargs.get("importer_version") or importer_version(rec["importer"])
    rec["outcome"] = outcome
    rec["detail"] = detail
    return rec


def _compat_write(item, outcome, detail):
    marks = list(item.iter_markers(name="compat"))
    if not marks:
        return
    module = os.path.splitext(os.path.basename(str(item.fspath)))[0]
    func = getattr(item, "originalname", None) or item.name
    path = os.path.join(COMPAT_DIR, re.sub(r"[^A-Za-z0-9_.-]", "_", f"pytest-{module}-{func}") + ".jsonl")
    os.makedirs(COMPAT_DIR, exist_ok=True)
    # The first record of a session replaces the file's earlier runs.
    mode = "a" if path in _compat_files_this_session else "w"
    _compat_files_this_session.add(path)
    params = getattr(item, "callspec", None)
    prefix = f"[{item.name[len(func) + 1:-1]}] " if params is not None else ""  # the case, e.g. [EhaPlant]
    with open(path, mode) as f:
        for mark in marks:
            f.write(json.dumps(compat_record(mark, outcome, prefix + detail)) + "\n")


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    report = (yield).get_result()
    if report.when == "call" or (report.when == "setup" and not report.passed):
        if report.passed:
            outcome, detail = "pass", ""
        elif report.skipped:
            outcome = "skip"
            lr = report.longrepr
            detail = lr[2] if isinstance(lr, tuple) and len(lr) == 3 else str(lr)
        else:
            outcome = "fail"
            crash = getattr(report.longrepr, "reprcrash", None)
            detail = crash.message.splitlines()[0] if crash and crash.message else "failed"
        _compat_write(item, outcome, detail[:300])


def per_fmu(importer, check, platform="linux64", fmi_version="2.0"):
    """Parameters "EhaController", "EhaPlant", "EhaLoad", each carrying its compat mark."""
    return [pytest.param(n, marks=pytest.mark.compat(importer=importer, fmu=n, fmi_version=fmi_version,
                                                     platform=platform, check=check))
            for n in ("EhaController", "EhaPlant", "EhaLoad")]
