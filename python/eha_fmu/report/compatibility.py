#!/usr/bin/env python3
"""Write docs/compatibility.md from the compatibility records the test suite left.

Every test that runs an importer on our FMUs (or on the SSP package) appends
JSON lines to target/compat/<test>.jsonl with the keys importer,
importer_version, fmu, fmi_version, platform, check, outcome (pass, fail,
skip) and detail. This script groups them into one table row per importer x
FMU x FMI version x platform, each row listing its checks and their
outcomes. A check recorded several times counts once: the latest record
(file modification time, then line order) wins.

    eha-report compatibility [--records DIR] [--out FILE] [--check]

--check exits 1 when a record is malformed or any check failed (the table is
still written).
"""
import argparse
import datetime
import glob
import json
import os
import platform
import re
import subprocess
import sys

from eha_fmu import paths

ROOT = paths.root()
KEYS = ("importer", "importer_version", "fmu", "fmi_version", "platform", "check", "outcome", "detail")
OUTCOMES = ("pass", "fail", "skip")
MARK = {"pass": "pass", "fail": "**FAIL**", "skip": "skip"}
# Importers the project publishes results for; a row says so when the suite
# that ran left no record of one of them.
EXPECTED = {
    # name: (what it is, words by which a recorded importer name is recognised)
    "fmpy": ("fmpy (Python importer)", ("fmpy",)),
    "fmi crate": ("the `fmi` crate (Rust importer, tests/fmi_crate.rs)", ("fmi crate",)),
    "fmutool": ("fmutool -check (fmu-manipulation-toolbox)", ("fmutool",)),
    "fmpy.ssp": ("fmpy's SSP runner (fmpy.ssp.simulation.simulate_ssp)", ("fmpy.ssp",)),
    "C master (Wine)": ("the C master of tests/platform/master.c compiled by MinGW and hosted under Wine"
                        " (FMI 2.0 win64 and FMI 3.0 x86_64-windows binaries)", ("wine",)),
    "native C master": ("the C master of tests/platform/master.c compiled by the host gcc, dlopen-ing the"
                        " unzipped linux binaries (FMI 2.0 linux64 and FMI 3.0 x86_64-linux)", ("native c master",)),
}


def read_records(directory):
    """(records, problems): the latest record per (cell, check)."""
    latest, problems = {}, []
    files = sorted(glob.glob(os.path.join(directory, "*.jsonl")), key=lambda p: (os.path.getmtime(p), p))
    for path in files:
        with open(path) as f:
            for n, line in enumerate(f, 1):
                if not line.strip():
                    continue
                where = f"{os.path.basename(path)}:{n}"
                try:
                    rec = json.loads(line)
                except json.JSONDecodeError as e:
                    problems.append(f"{where}: not JSON ({e})")
                    continue
                missing = [k for k in KEYS if k not in rec]
                if missing:
                    problems.append(f"{where}: missing keys {missing}")
                    continue
                if rec["outcome"] not in OUTCOMES:
                    problems.append(f"{where}: outcome {rec['outcome']!r} is not one of {OUTCOMES}")
                    continue
                rec = {k: str(rec[k]) for k in KEYS}
                rec["source"] = os.path.basename(path)
                # a parametrised test records one check once per case, its
                # detail starting "[case] ": keep the cases apart
                m = re.match(r"\[([^\]]*)\] ?(.*)$", rec["detail"], re.S)
                rec["case"], rec["detail"] = (m.group(1), m.group(2)) if m else ("", rec["detail"])
                # paths inside the checkout the tests ran in, relative to it
                # (the table describes the project, not the machine it ran on)
                rec["detail"] = re.sub(r"(?<![\w.])/\S*?/(?=(target|fmu|tests|scenarios)/)", "", rec["detail"])
                key = tuple(rec[k] for k in ("importer", "fmu", "fmi_version", "platform", "check", "case"))
                latest[key] = rec
    return list(latest.values()), problems


def git(*args):
    try:
        return subprocess.run(["git", *args], cwd=ROOT, capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return ""


def tool_version(cmd):
    try:
        return subprocess.run(cmd, capture_output=True, text=True, check=True).stdout.strip().splitlines()[0]
    except (OSError, subprocess.CalledProcessError, IndexError):
        return "not found"


def cell_outcome(recs):
    outcomes = {r["outcome"] for r in recs}
    if "fail" in outcomes:
        return "**FAIL**"
    if outcomes == {"skip"}:
        return "skip"
    return "pass" if outcomes == {"pass"} else "pass (some skipped)"


def render(records, problems):
    commit = git("rev-parse", "--short=12", "HEAD") or "unknown"
    # the table itself is regenerated in place: it does not make the tree dirty
    if git("status", "--porcelain", "--untracked-files=no", "--", ".", ":!docs/compatibility.md"):
        commit += " (with uncommitted changes)"
    now = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    out = ["# Compatibility", "",
           "Generated by `eha-report compatibility` from the records the test suite wrote",
           "while it ran (`scripts/test.sh`); nothing here is typed by hand. Each row is",
           "one importer x FMU x FMI version x platform, with the checks that ran on it.",
           "",
           f"* date: {now}",
           f"* commit: `{commit}`",
           f"* host: {platform.system()} {platform.machine()}, Python {platform.python_version()}, "
           f"{tool_version(['rustc', '--version'])}",
           ""]
    cells: dict[tuple, list] = {}
    for r in records:
        cells.setdefault((r["importer"], r["fmu"], r["fmi_version"], r["platform"]), []).append(r)

    out += ["## Summary", "",
            "| importer | version | FMU | FMI | platform | checks | outcome |",
            "|---|---|---|---|---|---|---|"]
    for key in sorted(cells):
        recs = cells[key]
        versions = ", ".join(sorted({r["importer_version"] for r in recs if r["importer_version"]})) or "-"
        counts = {o: sum(r["outcome"] == o for r in recs) for o in OUTCOMES}
        summary = ", ".join(f"{counts[o]} {o}" for o in OUTCOMES if counts[o])
        out.append(f"| {key[0]} | {versions} | {key[1]} | {key[2]} | {key[3]} | {summary} | {cell_outcome(recs)} |")
    seen = {k[0] for k in cells}
    for imp, (what, words) in EXPECTED.items():
        if not any(w in s.lower() for s in seen for w in words):
            out.append(f"| {imp} | - | - | - | - | no record: not run by this suite ({what}) | - |")
    out.append("")

    out += ["## Checks", ""]
    for key in sorted(cells):
        out += [f"### {key[0]} x {key[1]} x FMI {key[2]} x {key[3]}", "",
                "| check | outcome | cases, detail | recorded by |", "|---|---|---|---|"]
        checks: dict[str, list] = {}
        for r in cells[key]:
            checks.setdefault(r["check"], []).append(r)
        for check in sorted(checks):
            recs = sorted(checks[check], key=lambda r: r["case"])
            outcome = cell_outcome(recs)
            bad = [r for r in recs if r["outcome"] != "pass"]
            if len(recs) > 1:
                outcome += f" ({sum(r['outcome'] == 'pass' for r in recs)} of {len(recs)} cases)"
            parts = [f"{r['case']}: {r['outcome']}: {r['detail']}" if r["case"] else f"{r['outcome']}: {r['detail']}"
                     for r in bad]
            cases = [r["case"] for r in recs if r["case"] and r["outcome"] == "pass"]
            if cases:
                parts.append("passed: " + ", ".join(cases))
            elif not bad and recs[0]["detail"]:
                parts.append(recs[0]["detail"])
            text = "; ".join(parts).replace("|", "\\|").replace("\n", " ")
            sources = ", ".join(sorted({f"`{r['source']}`" for r in recs}))
            out.append(f"| {check} | {outcome} | {text} | {sources} |")
        out.append("")

    out += ["## Importers", ""]
    for imp, (what, _) in EXPECTED.items():
        out.append(f"* `{imp}`: {what}")
    for imp in sorted(seen - set(EXPECTED)):
        out.append(f"* `{imp}`")
    out.append("")
    if problems:
        out += ["## Malformed records", ""] + [f"* {p}" for p in problems] + [""]
    return "\n".join(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--records", default=os.path.join(ROOT, "target", "compat"))
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "compatibility.md"))
    ap.add_argument("--check", action="store_true", help="exit 1 on a malformed record or a failed check")
    a = ap.parse_args()
    records, problems = read_records(a.records)
    if not records:
        print(f"error: no compatibility records in {a.records} (run the test suite first)", file=sys.stderr)
        return 1
    text = render(records, problems)
    # A run that finds what the committed table says leaves it untouched: the
    # date and commit lines alone do not make the checkout dirty.
    def content(t):
        return [ln for ln in t.splitlines() if not ln.startswith(("* date:", "* commit:"))]
    try:
        with open(a.out) as f:
            unchanged = content(f.read()) == content(text)
    except FileNotFoundError:
        unchanged = False
    if not unchanged:
        with open(a.out, "w") as f:
            f.write(text)
    failed = [r for r in records if r["outcome"] == "fail"]
    print(f"{a.out}: {len(records)} checks in {len({(r['importer'], r['fmu'], r['fmi_version'], r['platform']) for r in records})} cells"
          f", {len(failed)} failed, {len(problems)} malformed records")
    for p in problems:
        print(f"malformed: {p}", file=sys.stderr)
    return 1 if a.check and (failed or problems) else 0


if __name__ == "__main__":
    sys.exit(main())
