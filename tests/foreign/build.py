"""Build the foreign test FMUs from tests/foreign/: foreign_plant.c compiled
with gcc into a shared library and zipped with its modelDescription into

* target/foreign/ForeignPlant.fmu    FMI 2.0 Co-Simulation (ForeignPlant.xml)
* target/foreign/ForeignPlantME.fmu  the same binary declared Model Exchange
                                     only (ForeignPlantME.xml): no Co-Simulation
* target/foreign/ForeignPlant3.fmu   the same model as FMI 3.0 Co-Simulation
                                     (foreign_plant3.c, ForeignPlant3.xml)

The Rust tests build the same files the same way (tests/foreign_fmu.rs).

    from tests.foreign.build import build   # or load this file by path
    paths = build()                          # {"cs": ".../ForeignPlant.fmu", "me": ..., "cs3": ...}

or `python tests/foreign/build.py [OUT_DIR]`.
"""
from __future__ import annotations

import os
import platform
import subprocess
import sys
import tempfile
import zipfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
FOLDER = {"x86_64": "linux64", "aarch64": "aarch64-linux"}  # FMI 2.0
FOLDER3 = {"x86_64": "x86_64-linux", "aarch64": "aarch64-linux"}  # FMI 3.0


def build(out_dir: str | None = None) -> dict[str, str]:
    """Compile and package the three FMUs into out_dir (default target/foreign);
    the paths by kind, "cs", "me" and "cs3". Each file is written whole and then
    renamed, so builders running at the same time never see half an FMU."""
    out_dir = out_dir or os.path.join(ROOT, "target", "foreign")
    os.makedirs(out_dir, exist_ok=True)
    folder = FOLDER.get(platform.machine())
    if folder is None or sys.platform != "linux":
        raise RuntimeError(f"the foreign test FMU is built for Linux x86_64 or aarch64, not {platform.machine()} {sys.platform}")
    with tempfile.TemporaryDirectory(dir=out_dir) as tmp:
        libs = {}
        for src in ("foreign_plant.c", "foreign_plant3.c"):
            lib = os.path.join(tmp, src.replace(".c", ".so"))
            cmd = ["gcc", "-O2", "-shared", "-fPIC", "-fvisibility=hidden", "-o", lib, os.path.join(HERE, src), "-lm"]
            p = subprocess.run(cmd, capture_output=True, text=True)
            if p.returncode != 0:
                raise RuntimeError(f"{' '.join(cmd)}: {p.stderr.strip()}")
            libs[src] = lib
        out = {}
        arch = platform.machine()
        for kind, xml, name, lib, inside in (
                ("cs", "ForeignPlant.xml", "ForeignPlant.fmu", libs["foreign_plant.c"], f"binaries/{folder}/ForeignPlant.so"),
                ("me", "ForeignPlantME.xml", "ForeignPlantME.fmu", libs["foreign_plant.c"], f"binaries/{folder}/ForeignPlant.so"),
                ("cs3", "ForeignPlant3.xml", "ForeignPlant3.fmu", libs["foreign_plant3.c"], f"binaries/{FOLDER3[arch]}/ForeignPlant3.so")):
            part = os.path.join(tmp, name)
            with zipfile.ZipFile(part, "w", zipfile.ZIP_DEFLATED) as z:
                z.write(os.path.join(HERE, xml), "modelDescription.xml")
                z.write(lib, inside)
            final = os.path.join(out_dir, name)
            os.replace(part, final)
            out[kind] = final
    return out


if __name__ == "__main__":
    for k, v in build(sys.argv[1] if len(sys.argv) > 1 else None).items():
        print(f"{k}: {v}")
