#!/usr/bin/env bash
# The whole test suite: Rust unit and integration tests, then the FMUs from fmpy.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/system_deps.sh --tests
scripts/venv.sh
trap 'venv/bin/python scripts/compatibility.py || true' EXIT  # docs/compatibility.md from what ran, also after a failure
scripts/build_fmus.sh
cargo test --release --locked
venv/bin/python -m pytest -q tests/python
