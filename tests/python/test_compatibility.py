"""eha-report compatibility on records written here: grouping, latest record
wins, failures and malformed lines shown, importers without records named."""
import json
import os
import subprocess
import sys
import time

SCRIPT = os.path.join(os.path.dirname(sys.executable), "eha-report")


def rec(**kw):
    r = dict(importer="fmpy", importer_version="9.9", fmu="EhaPlant", fmi_version="2.0", platform="linux64",
             check="validate", outcome="pass", detail="")
    r.update(kw)
    return json.dumps(r)


def run(tmp_path, *args):
    out = tmp_path / "compat.md"
    r = subprocess.run([SCRIPT, "compatibility", "--records", str(tmp_path / "rec"), "--out", str(out), *args],
                       capture_output=True, text=True)
    return r, out.read_text() if out.exists() else ""


def test_the_table_groups_cells_and_the_latest_record_wins(tmp_path):
    d = tmp_path / "rec"
    d.mkdir()
    old = d / "a.jsonl"
    old.write_text(rec(outcome="fail", detail="old failure") + "\n")
    past = time.time() - 100
    os.utime(old, (past, past))
    (d / "b.jsonl").write_text("\n".join([
        rec(),  # replaces a.jsonl's failure of the same check
        rec(check="loop", detail="[default] "), rec(check="loop", outcome="fail", detail="[smcf_linear] diverged"),
        rec(importer="fmi crate", importer_version="0.8.0", fmu="both", check="loop", outcome="skip", detail="no lib"),
        "{not json", json.dumps({"importer": "x"}), rec(outcome="maybe"),
    ]) + "\n")
    r, md = run(tmp_path, "--check")
    assert r.returncode == 1, r.stdout + r.stderr  # a failed check and malformed records
    assert "| fmpy | 9.9 | EhaPlant | 2.0 | linux64 | 2 pass, 1 fail | **FAIL** |" in md, md
    assert "| fmi crate | 0.8.0 | both | 2.0 | linux64 | 1 skip | skip |" in md, md
    assert "old failure" not in md
    assert "| loop | **FAIL** (1 of 2 cases) | smcf_linear: fail: diverged; passed: default |" in md, md
    assert md.count("b.jsonl:") == 3 and "not JSON" in md and "missing keys" in md and "'maybe'" in md
    # importers the project expects but nothing recorded
    assert "| fmutool | - | - | - | - | no record" in md and "| C master (Wine) | - |" in md


def test_no_records_is_an_error(tmp_path):
    (tmp_path / "rec").mkdir()
    r, md = run(tmp_path)
    assert r.returncode == 1 and "no compatibility records" in r.stderr and md == ""
