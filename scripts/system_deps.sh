#!/usr/bin/env bash
# Debian packages beyond the base image: python3-venv (the venv) for every
# command; with `--tests` also binutils (nm, for the exported-symbol test)
# and libclang-dev (bindgen of the `fmi` crate in tests/fmi_crate.rs).
# Installs what is missing when run as root; otherwise says what to install.
set -euo pipefail
missing=()
python3 -c "import venv, ensurepip" 2>/dev/null || missing+=(python3-venv)
if [ "${1:-}" = "--tests" ]; then
  command -v nm >/dev/null || missing+=(binutils)
  dpkg -s libclang-dev >/dev/null 2>&1 || missing+=(libclang-dev)
fi
[ ${#missing[@]} -eq 0 ] && exit 0
if [ "$(id -u)" -eq 0 ]; then
  apt-get update -qq && apt-get install -y -qq "${missing[@]}"
else
  echo "install first: sudo apt-get install ${missing[*]}" >&2
  exit 1
fi
