#!/usr/bin/env bash
# The main job: build both FMUs, co-simulate the default scenario from fmpy,
# print the metrics table and write CSV + PNG to out/.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/system_deps.sh
scripts/venv.sh
scripts/build_fmus.sh
venv/bin/eha-cosim "$@"
