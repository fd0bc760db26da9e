#!/usr/bin/env python3
"""Print the Markdown table of every FMU variable, from the generated
modelDescription files (themselves generated from the variable tables)."""
import os
import xml.etree.ElementTree as ET

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
for model in ("EhaController", "EhaPlant"):
    root = ET.parse(os.path.join(ROOT, "modelDescription", f"{model}.xml")).getroot()
    print(f"\n#### {model}\n")
    print("| name | vr | causality | variability | type | unit | start | description |")
    print("|---|---|---|---|---|---|---|---|")
    for sv in root.find("ModelVariables"):
        t = sv[0]
        print(f"| `{sv.get('name')}` | {sv.get('valueReference')} | {sv.get('causality')} | {sv.get('variability')} | {t.tag} | {t.get('unit', '')} | {t.get('start', '')} | {sv.get('description', '')} |")
