#!/usr/bin/env bash
# Debian packages beyond the base image: python3-venv (the venv) for every
# command; with `--tests` also binutils (nm, objdump: exported symbols,
# import tables, GLIBC_ versions), libclang-dev (bindgen of the `fmi` crate
# in tests/fmi_crate.rs) and the cross-platform tools of tests/platform.rs
# and scripts/build_fmus.sh: MinGW (win64 linker, C master), wine64 (runs
# it), gcc-aarch64-linux-gnu with the arm64 C library, qemu-user (runs
# them), qemu-system-arm (the core on a Cortex-M7: tests/mcu.rs), plus the
# Rust targets of every shipped platform and thumbv7em-none-eabihf (rustup).
# Installs what is missing when run as root; otherwise says what to install.
set -euo pipefail
missing=()
lean=() # without recommended packages (wine64 would pull in a desktop)
python3 -c "import venv, ensurepip" 2>/dev/null || missing+=(python3-venv)
if [ "${1:-}" = "--tests" ]; then
  command -v nm >/dev/null || missing+=(binutils)
  dpkg -s libclang-dev >/dev/null 2>&1 || missing+=(libclang-dev)
  command -v x86_64-w64-mingw32-gcc >/dev/null || lean+=(gcc-mingw-w64-x86-64)
  [ -x /usr/lib/wine/wine64 ] || command -v wine64 >/dev/null || lean+=(wine64)
  command -v aarch64-linux-gnu-gcc >/dev/null || lean+=(gcc-aarch64-linux-gnu)
  dpkg -s libc6-dev-arm64-cross >/dev/null 2>&1 || lean+=(libc6-dev-arm64-cross)
  command -v qemu-aarch64 >/dev/null || lean+=(qemu-user)
  command -v qemu-system-arm >/dev/null || lean+=(qemu-system-arm)
  if command -v rustup >/dev/null; then
    cargo clippy --version >/dev/null 2>&1 || rustup component add clippy
    want=(x86_64-pc-windows-gnu aarch64-unknown-linux-gnu x86_64-apple-darwin aarch64-apple-darwin thumbv7em-none-eabihf)
    have=$(rustup target list --installed)
    for t in "${want[@]}"; do
      grep -qx "$t" <<<"$have" || rustup target add "$t"
    done
  fi
fi
[ ${#missing[@]} -eq 0 ] && [ ${#lean[@]} -eq 0 ] && exit 0
if [ "$(id -u)" -eq 0 ]; then
  apt-get update -qq
  [ ${#missing[@]} -eq 0 ] || DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${missing[@]}"
  [ ${#lean[@]} -eq 0 ] || DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${lean[@]}"
else
  echo "install first: sudo apt-get install ${missing[*]} ${lean[*]}" >&2
  exit 1
fi
