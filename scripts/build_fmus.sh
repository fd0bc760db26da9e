#!/usr/bin/env bash
# Build the FMU libraries for every platform this machine can build, and
# package
#   fmu/EhaController.fmu, fmu/EhaPlant.fmu, fmu/EhaLoad.fmu            FMI 2.0
#   fmu/fmi3/EhaController.fmu, fmu/fmi3/EhaPlant.fmu, fmu/fmi3/EhaLoad.fmu  FMI 3.0
# each carrying every platform built:
#
#   FMI 2.0 folder   FMI 3.0 folder   platform
#   linux64          x86_64-linux     x86_64 Linux, glibc 2.17 or later (cargo-zigbuild + zig)
#   win64            x86_64-windows   x86_64 Windows (rustup target x86_64-pc-windows-gnu + MinGW)
#   aarch64-linux    aarch64-linux    arm64 Linux, glibc 2.17 or later (zig, or gcc-aarch64-linux-gnu);
#                                     FMI 2.0 names no arm64 folder: FMI 3.0's name is used
#   darwin64         -                x86_64 macOS } cargo-zigbuild, FMI 2.0 only; built and
#   aarch64-darwin   -                arm64 macOS  } checked statically only, never run here
#
# Each FMU's library exports only its own FMI version's functions (cargo
# features fmi2 / fmi3, profile `fmu`: release without debug info);
# target/release/libeha_fmu.so exports both and is what the Rust tests load.
#
# A platform whose tool is missing is skipped with a message saying what to
# install (scripts/system_deps.sh --tests installs them all on Debian); with
# CI=true a skipped linux64, win64 or aarch64-linux is an error. The macOS
# builds are skipped with EHA_SKIP_MACOS=1, the default when CI=true (they
# can only be checked statically here).
# fmu/platforms.txt lists what was built and how; tests/platform.rs reads it.
#
# Then the closed loop of the FMI 2.0 FMUs as fmu/EhaLoop.ssp (one parameter
# set per scenario).
set -euo pipefail
cd "$(dirname "$0")/.."
# cargo-zigbuild and zig (ziglang) come from the build extra of pyproject.toml
[ -d venv/bin ] && export PATH="$PWD/venv/bin:$PATH"
if [ "${CI:-}" = true ]; then : "${EHA_SKIP_MACOS:=1}"; fi

cargo build --release --locked --lib --bins
./target/release/fmu_package check modelDescription

specs2=()  # FOLDER=LIB for the FMI 2.0 FMUs
specs3=()  # FOLDER=LIB for the FMI 3.0 FMUs
notes=()   # lines of fmu/platforms.txt
skipped=()
claimed=(linux64 win64 aarch64-linux)

have() { command -v "$1" >/dev/null 2>&1; }
have_target() { rustup target list --installed 2>/dev/null | grep -qx "$1"; }
zig_ok() { have cargo-zigbuild && { have zig || python3 -c "import ziglang" 2>/dev/null; }; }
skip() { skipped+=("$1: $2"); echo "build_fmus: SKIP $1: $2" >&2; }
# build FOLDER2 FOLDER3 TRIPLE NOTE CARGO-ARGS...: the library of each FMI
# version for one platform (FOLDER3 "-": FMI 2.0 only). Every build of a
# triple writes the same file, so each version's library is copied out.
build() {
  local f2=$1 f3=$2 triple=$3 note=$4 file v folder
  shift 4
  local t0=$SECONDS
  case $f2 in
    win64) file=eha_fmu.dll ;;
    darwin64 | aarch64-darwin) file=libeha_fmu.dylib ;;
    *) file=libeha_fmu.so ;;
  esac
  for v in 2 3; do
    if [ $v = 2 ]; then folder=$f2; else folder=$f3; fi
    [ "$folder" = - ] && continue
    echo "build_fmus: FMI $v.0 $folder ($note)" >&2
    "$@" --profile fmu --locked -p eha-fmu --lib --target "$triple" --no-default-features --features "fmi$v"
    mkdir -p "target/fmu-libs/fmi$v/$folder"
    cp "target/${triple%.2.17}/fmu/$file" "target/fmu-libs/fmi$v/$folder/$file"
    if [ $v = 2 ]; then specs2+=("$folder=target/fmu-libs/fmi2/$folder/$file"); else specs3+=("$folder=target/fmu-libs/fmi3/$folder/$file"); fi
  done
  notes+=("$f2 $note ($((SECONDS - t0)) s)")
}

# linux64 against glibc 2.17 (what RHEL 7 and every later distribution have)
if zig_ok; then
  build linux64 x86_64-linux x86_64-unknown-linux-gnu.2.17 "glibc2.17 cargo-zigbuild" cargo zigbuild
else
  skip "linux64 against glibc 2.17" "no cargo-zigbuild/zig (pip install -e '.[build]'); packaging native builds, which need this machine's glibc $(ldd --version | head -1 | awk '{print $NF}')"
  build linux64 x86_64-linux x86_64-unknown-linux-gnu "native-glibc" cargo build
fi

if ! have_target x86_64-pc-windows-gnu; then
  skip win64 "no Rust target (rustup target add x86_64-pc-windows-gnu)"
elif ! have x86_64-w64-mingw32-gcc; then
  skip win64 "no MinGW linker (Debian: apt-get install gcc-mingw-w64-x86-64)"
else
  build win64 x86_64-windows x86_64-pc-windows-gnu "mingw" cargo build
fi

if ! have_target aarch64-unknown-linux-gnu; then
  skip aarch64-linux "no Rust target (rustup target add aarch64-unknown-linux-gnu)"
elif zig_ok; then
  build aarch64-linux aarch64-linux aarch64-unknown-linux-gnu.2.17 "glibc2.17 cargo-zigbuild" cargo zigbuild
elif have aarch64-linux-gnu-gcc; then
  CARGO_TARGET_AARCH64_UNKNOWN_LINUX_GNU_LINKER=aarch64-linux-gnu-gcc \
    build aarch64-linux aarch64-linux aarch64-unknown-linux-gnu "gcc-aarch64-linux-gnu" cargo build
else
  skip aarch64-linux "no linker (pip install -e '.[build]' for zig, or apt-get install gcc-aarch64-linux-gnu)"
fi

for mac in "darwin64 x86_64-apple-darwin" "aarch64-darwin aarch64-apple-darwin"; do
  set -- $mac
  if [ "${EHA_SKIP_MACOS:-}" = 1 ]; then
    skip "$1" "EHA_SKIP_MACOS=1"
  elif ! have_target "$2"; then
    skip "$1" "no Rust target (rustup target add $2)"
  elif ! zig_ok; then
    skip "$1" "no cargo-zigbuild/zig (pip install -e '.[build]')"
  else
    build "$1" - "$2" "cargo-zigbuild, static checks only" cargo zigbuild
  fi
done

mkdir -p fmu/fmi3
./target/release/fmu_package package-fmi 2 fmu "${specs2[@]}"
./target/release/fmu_package package-fmi 3 fmu/fmi3 "${specs3[@]}"
./target/release/fmu_package ssp fmu scenarios fmu/EhaLoop.ssp
printf '%s\n' "${notes[@]}" >fmu/platforms.txt
echo "build_fmus: platforms: ${notes[*]}" >&2
if [ ${#skipped[@]} -gt 0 ]; then
  echo "build_fmus: skipped:" >&2
  printf '  %s\n' "${skipped[@]}" >&2
  if [ "${CI:-}" = true ]; then
    for p in "${claimed[@]}"; do
      for s in "${skipped[@]}"; do
        case $s in "$p"*) echo "build_fmus: CI=true and a claimed platform was skipped: $s" >&2; exit 1 ;; esac
      done
    done
  fi
fi
