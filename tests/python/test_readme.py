"""The README's variable tables are the generated ones, and its two commands exist."""
import os
import subprocess
import sys

from conftest import ROOT


def test_variable_tables_are_current():
    generated = subprocess.run([os.path.join(os.path.dirname(sys.executable), "eha-report"), "variables"],
                               check=True, capture_output=True, text=True).stdout
    page = open(os.path.join(ROOT, "docs", "variables.md")).read()
    assert generated.strip() in page, "docs/variables.md tables are stale: regenerate them with eha-report variables"
    assert "(docs/variables.md)" in open(os.path.join(ROOT, "README.md")).read(), "README.md does not link docs/variables.md"


def test_first_lines_name_the_two_commands():
    head = open(os.path.join(ROOT, "README.md")).read().split("```")[1]
    cmds = [ln.split("#")[0].strip() for ln in head.strip().splitlines()[1:]]
    assert cmds == ["scripts/run_default.sh", "scripts/test.sh"]
    for c in cmds:
        assert os.access(os.path.join(ROOT, c), os.X_OK)
