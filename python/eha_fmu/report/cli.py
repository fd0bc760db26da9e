"""eha-report: regenerate one of the project's generated documents.

    eha-report results        docs/results.md: the seed's experiments and claims through the FMUs
    eha-report robustness     docs/robustness.md: every campaign, the goals, the load and fault sections
    eha-report faults         the fault section of docs/robustness.md alone
    eha-report loads          the load-force section of docs/robustness.md alone
    eha-report identify       docs/identify.md: identification and design on three plants
    eha-report compatibility  docs/compatibility.md from the test suite's records
    eha-report variables      print the FMU variable tables (docs/variables.md)

`eha-report NAME --help` gives that report's options.
"""
import importlib
import sys

REPORTS = {
    "results": "eha_fmu.report.results",
    "robustness": "eha_fmu.report.robustness",
    "faults": "eha_fmu.report.faults",
    "loads": "eha_fmu.report.loads",
    "identify": "eha_fmu.identify.report",
    "compatibility": "eha_fmu.report.compatibility",
    "variables": "eha_fmu.report.variables",
}


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if not argv or argv[0] in ("-h", "--help"):
        print(__doc__.strip())
        return 0 if argv else 2
    name, rest = argv[0], argv[1:]
    if name not in REPORTS:
        print(f"eha-report: unknown report '{name}' (one of {', '.join(REPORTS)}; see eha-report --help)",
              file=sys.stderr)
        return 2
    module = importlib.import_module(REPORTS[name])
    sys.argv = [f"eha-report {name}", *rest]
    return int(module.main() or 0)


if __name__ == "__main__":
    sys.exit(main())
