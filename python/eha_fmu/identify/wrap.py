#!/usr/bin/env python3
"""Identification and design from Python: thin wrappers of `eha identify`
and `eha design` (the Rust implementation, src/identify/) that return the
reports as dictionaries.

    eha-identify LOG.csv [--out DIR] [--u-max U] [--design]
        [any further `eha identify` option]

--u-max (else LOG.scenario.toml beside the log) goes to `eha identify`,
which keeps the pump limit in the report; `--design` designs from that
report, so the controller's u_max and the printed source are the same.

    import identify
    rep = identify.identify("log.csv", out="out/id", u_max=1e4)
    rep["coefficients"]   # name, estimate, std_error, ci95_low, ci95_high
    des = identify.design(rep["report_path"], out="out/id/designed.toml")
"""
import argparse
import os
import subprocess
import sys
import tomllib

from eha_fmu import paths

ROOT = paths.root()


class IdentifyError(RuntimeError):
    """eha refused the input; the message says which and where."""


def _options(kw):
    args = []
    for k, v in kw.items():
        if v is None:
            continue
        if isinstance(v, (list, tuple)):
            v = ",".join(repr(float(x)) for x in v)
        args += [f"--{k.replace('_', '-')}", str(v)]
    return args


def _run(args):
    r = subprocess.run([paths.eha_bin(), *args], capture_output=True, text=True)
    if r.returncode != 0:
        raise IdentifyError(r.stderr.strip())
    return r.stdout


def identify(log, out="out", name="identified", **options):
    """Identify the reduced model from a log CSV; returns the report dict
    (plus 'scenario_path', 'report_path' and 'stdout')."""
    stdout = _run(["identify", log, "--out", out, "--name", name, *_options(options)])
    path = os.path.join(out, f"{name}.report.toml")
    with open(path, "rb") as f:
        rep = tomllib.load(f)
    rep.update(scenario_path=os.path.join(out, f"{name}.toml"), report_path=path, stdout=stdout)
    return rep


def design(report_path, out="out/designed.toml", **requirements):
    """Design the SSMCF from an identification report; returns the design
    dict (plus 'controller_path' and 'stdout')."""
    stdout = _run(["design", report_path, "--out", out, *_options(requirements)])
    with open(os.path.splitext(out)[0] + ".report.toml", "rb") as f:
        d = tomllib.load(f)
    d.update(controller_path=out, stdout=stdout)
    return d


def coefficient(rep, name):
    return next(c for c in rep["coefficients"] if c["name"] == name)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("log")
    ap.add_argument("--out", default="out")
    ap.add_argument("--design", action="store_true", help="also design the controller (default requirements)")
    a, rest = ap.parse_known_args()
    try:
        stdout = _run(["identify", a.log, "--out", a.out, *rest])
        print(stdout, end="")
        if a.design:
            print(_run(["design", os.path.join(a.out, "identified.report.toml"),
                        "--out", os.path.join(a.out, "designed.toml")]), end="")
    except IdentifyError as e:
        sys.exit(str(e))


if __name__ == "__main__":
    main()
