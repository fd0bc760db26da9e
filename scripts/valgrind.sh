#!/usr/bin/env bash
# Memory check of both FMUs under valgrind (memcheck):
#  1. the fmpy co-simulation of the default scenario (eha_fmu.cosim, cut
#     to a short stop time), which loads, runs, frees and unloads both FMUs;
#  2. with --rust, also the Rust robustness tests (tests/fmi_robustness.rs),
#     which call every function in every state, dlopen the built library and
#     load/unload it hundreds of times.
# Python and numpy produce their own valgrind noise, so the verdict counts
# only errors and definite leaks with a frame in our library (its symbols
# are kept after dlclose with --keep-debuginfo=yes). Exit status 1 if any.
#
#   scripts/valgrind.sh [--rust] [--stop-time SECONDS] [--no-build]
#
# --no-build checks the FMUs scripts/build_fmus.sh has already built (the
# test suite builds them before it runs this) instead of building them again.
set -euo pipefail
cd "$(dirname "$0")/.."
stop=0.1
rust=0
build=1
while [ $# -gt 0 ]; do
  case "$1" in
    --rust) rust=1 ;;
    --stop-time) stop="$2"; shift ;;
    --no-build) build=0 ;;
    *) echo "usage: $0 [--rust] [--stop-time SECONDS] [--no-build]" >&2; exit 2 ;;
  esac
  shift
done
command -v valgrind >/dev/null || { echo "valgrind is not installed (apt-get install valgrind)" >&2; exit 2; }
[ -x venv/bin/python ] || scripts/venv.sh
if [ "$build" = 1 ]; then
  scripts/build_fmus.sh >/dev/null 2>&1 || scripts/build_fmus.sh
else
  for m in EhaController EhaPlant; do
    [ -f "fmu/$m.fmu" ] || { echo "fmu/$m.fmu is missing: run scripts/build_fmus.sh (or drop --no-build)" >&2; exit 2; }
  done
fi

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
VG=(valgrind --tool=memcheck --leak-check=full --show-leak-kinds=definite
    --errors-for-leak-kinds=definite --keep-debuginfo=yes --num-callers=40
    --track-origins=no --child-silent-after-fork=yes)

# Our library's frames: the extracted FMU binaries, the built .so, the
# crate's symbols in a test binary.
verdict() {
  venv/bin/python - "$@" <<'EOF'
import os, sys, xml.etree.ElementTree as ET
ours = ("EhaController.so", "EhaPlant.so", "EhaLoad.so", "libeha_fmu.so")
SRC = (os.path.join(os.getcwd(), "src"), os.path.join(os.getcwd(), "crates"))
total = mine = 0
for path in sys.argv[1:]:
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as e:
        print(f"{path}: unreadable valgrind XML: {e}"); sys.exit(1)
    for err in root.iter("error"):
        total += 1
        frames = err.find("stack").findall("frame") if err.find("stack") is not None else []
        def is_ours(f):
            obj = (f.findtext("obj") or "")
            fn = (f.findtext("fn") or "")
            # a frame whose source file is in this checkout's src/ or crates/
            return obj.endswith(ours) or fn.startswith(("eha_fmu::", "eha_core::", "fmi_cs::", "fmi2", "fmi3")) or (f.findtext("dir") or "").startswith(SRC)
        if any(is_ours(f) for f in frames):
            mine += 1
            kind = err.findtext("kind")
            what = err.findtext("what") or (err.find("xwhat").findtext("text") if err.find("xwhat") is not None else "")
            print(f"OURS {kind}: {what}")
            # Our own frames first: the allocator's are the same in every record.
            shown = [f for f in frames if not (f.findtext("dir") or "").startswith(("library/", "/rustc/"))
                     and not (f.findtext("fn") or "").startswith(("alloc::", "core::", "realloc", "malloc"))]
            for f in (shown or frames)[:15]:
                print("   ", f.findtext("fn") or "?", f.findtext("file") or "", f.findtext("line") or "", f.findtext("obj") or "")
print(f"valgrind: {total} error record(s) in all, {mine} with a frame in our library")
sys.exit(1 if mine else 0)
EOF
}

cat > "$tmp/short.toml" <<EOF
name = "valgrind"
stop_time = $stop

[controller]
algorithm = 2

[plant]
model = 2
EOF
echo "== fmpy co-simulation of the default scenario, stop time $stop s, under valgrind"
start=$(date +%s)
PYTHONMALLOC=malloc "${VG[@]}" --xml=yes --xml-file="$tmp/cosim.xml" \
  venv/bin/eha-cosim "$tmp/short.toml" --no-plots --out "$tmp/out" >"$tmp/cosim.log" 2>&1 \
  || { cat "$tmp/cosim.log"; echo "the co-simulation failed under valgrind" >&2; exit 1; }
grep -q "fmpy co-simulation" "$tmp/cosim.log" || { cat "$tmp/cosim.log"; exit 1; }
echo "   ran in $(( $(date +%s) - start )) s"
files=("$tmp/cosim.xml")

if [ "$rust" = 1 ]; then
  echo "== Rust robustness tests under valgrind"
  cargo test --release --locked --test fmi_robustness --no-run 2>"$tmp/build.log" || { cat "$tmp/build.log"; exit 1; }
  bin=$(ls -t target/release/deps/fmi_robustness-* | grep -v '\.d$' | head -1)
  start=$(date +%s)
  "${VG[@]}" --xml=yes --xml-file="$tmp/rust.xml" "$bin" --test-threads=2 >"$tmp/rust.log" 2>&1 \
    || { tail -30 "$tmp/rust.log"; echo "the robustness tests failed under valgrind" >&2; exit 1; }
  grep "test result" "$tmp/rust.log"
  echo "   ran in $(( $(date +%s) - start )) s"
  files+=("$tmp/rust.xml")
fi

verdict "${files[@]}"
