#!/usr/bin/env bash
# Create (once) the Python environment the master and the tests use: the
# package eha_fmu (pyproject.toml) installed editable with its development
# and build extras. Installed again when pyproject.toml changes.
set -euo pipefail
cd "$(dirname "$0")/.."
stamp=venv/.pyproject.sha256
want=$(sha256sum pyproject.toml | cut -d' ' -f1)
if [ ! -x venv/bin/python ] || [ "$(cat "$stamp" 2>/dev/null)" != "$want" ] || ! venv/bin/python -c "import eha_fmu, fmpy, dask.distributed" 2>/dev/null; then
  [ -x venv/bin/python ] || python3 -m venv venv
  venv/bin/pip install --quiet --upgrade pip
  venv/bin/pip install --quiet -e '.[dev,build]'
  echo "$want" >"$stamp"
fi
