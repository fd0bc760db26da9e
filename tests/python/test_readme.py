"""The README's variable tables are the generated ones, and its two commands exist."""
import os
import subprocess
import sys

from conftest import ROOT


def test_variable_tables_are_current():
    generated = subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "variables_md.py")], check=True, capture_output=True, text=True).stdout
    readme = open(os.path.join(ROOT, "README.md")).read()
    assert generated.strip() in readme, "README.md tables are stale: regenerate them with scripts/variables_md.py"


def test_first_lines_name_the_two_commands():
    head = open(os.path.join(ROOT, "README.md")).read().split("```")[1]
    cmds = [l.split("#")[0].strip() for l in head.strip().splitlines()[1:]]
    assert cmds == ["scripts/run_default.sh", "scripts/test.sh"]
    for c in cmds:
        assert os.access(os.path.join(ROOT, c), os.X_OK)
