#!/usr/bin/env bash
# The whole test suite: Rust unit and integration tests (with every platform
# binary scripts/build_fmus.sh built, natively, under Wine and under qemu:
# tests/platform.rs), then the FMUs from fmpy.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/system_deps.sh --tests
scripts/venv.sh
rm -rf target/compat  # the table shows this run only, not records of tests since renamed or removed
trap 'venv/bin/eha-report compatibility || true' EXIT  # docs/compatibility.md from what ran, also after a failure
# No clippy warning anywhere; among them, no transcendental function from the
# platform's maths library (clippy.toml)
cargo clippy --release --locked --all-targets --features importer-tests -- -D warnings
# The Cortex-M7 runner of the core (outside the workspace: its own target)
(cd crates/eha-mcu && cargo clippy --release --locked -- -D warnings)
# The Python package and its tests: lint and type checks (pyproject.toml)
venv/bin/ruff check python tests/python benches/python
venv/bin/mypy
# The measurement switches scripts/bench_ablation.sh applies to a scratch copy still fit this tree
git apply --check benches/ablation/switches.patch ||
  { echo "benches/ablation/switches.patch no longer applies: bring it up to date" >&2; exit 1; }
scripts/build_fmus.sh
cargo test --release --locked --features importer-tests
venv/bin/python -m pytest -q tests/python
