"""Print the Markdown table of every FMU variable, from the generated
modelDescription files (themselves generated from the variable tables):
the tables of docs/variables.md."""
import xml.etree.ElementTree as ET

from eha_fmu import paths


def tables() -> str:
    out = []
    for model in ("EhaController", "EhaPlant", "EhaLoad"):
        root = ET.parse(paths.path("modelDescription", f"{model}.xml")).getroot()
        out.append(f"\n#### {model}\n")
        out.append("| name | vr | causality | variability | type | unit | start | description |")
        out.append("|---|---|---|---|---|---|---|---|")
        variables = root.find("ModelVariables")
        assert variables is not None, f"{model}.xml has no ModelVariables"
        for sv in variables:
            t = sv[0]
            out.append(f"| `{sv.get('name')}` | {sv.get('valueReference')} | {sv.get('causality')} | "
                       f"{sv.get('variability')} | {t.tag} | {t.get('unit', '')} | {t.get('start', '')} | "
                       f"{sv.get('description', '')} |")
    return "\n".join(out) + "\n"


def main() -> None:
    import argparse
    argparse.ArgumentParser(prog="eha-report variables", description=__doc__).parse_args()
    print(tables(), end="")


if __name__ == "__main__":
    main()
