import os
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "scripts"))
EHA = os.path.join(ROOT, "target", "release", "eha")
FMU_DIR = os.path.join(ROOT, "fmu")


@pytest.fixture(scope="session")
def fmus():
    """Both FMUs, built by scripts/build_fmus.sh before the suite runs."""
    paths = {n: os.path.join(FMU_DIR, f"{n}.fmu") for n in ("EhaController", "EhaPlant")}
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
