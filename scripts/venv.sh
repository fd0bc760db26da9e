#!/usr/bin/env bash
# Create (once) the Python environment the master and the tests use.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ ! -x venv/bin/python ] || ! venv/bin/python -c "import fmpy, scipy, filterpy, matplotlib, pytest, dask.distributed, pyarrow, SALib, tqdm" 2>/dev/null; then
  python3 -m venv venv
  venv/bin/pip install --quiet --upgrade pip
  venv/bin/pip install --quiet -r scripts/requirements.txt
fi
