"""scripts/valgrind.sh: no memory error and no definite leak with a frame in
our library, neither in the fmpy co-simulation (load, run, free, unload
both FMUs) nor in the Rust robustness tests (every function in every state,
hundreds of dlopen/dlclose cycles). About a minute."""
import os
import shutil
import subprocess

import pytest

from conftest import ROOT


@pytest.mark.skipif(shutil.which("valgrind") is None, reason="valgrind is not installed")
def test_valgrind_finds_nothing_in_our_library(fmus):
    # The suite has built the FMUs (conftest's fmus fixture checks them).
    r = subprocess.run([os.path.join(ROOT, "scripts", "valgrind.sh"), "--rust", "--no-build"], cwd=ROOT,
                       capture_output=True, text=True, timeout=600)
    out = r.stdout + r.stderr
    assert r.returncode == 0, out
    assert "0 with a frame in our library" in out, out
