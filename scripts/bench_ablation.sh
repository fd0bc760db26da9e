#!/usr/bin/env bash
# What the FMI call triple's overhead is made of (issue 10, part 5).
#
# The native master's triple (set + doStep + get, benches/fmi_master.rs) on
# a scratch build of HEAD (the commit, not uncommitted changes) with
# benches/ablation/switches.patch applied. Each environment switch of the
# patch removes one part of our FMU's path (a check, a copy, the core step),
# so the triple's overhead over the pure core step shows what that part
# costs *inside the closed loop*, where a call's cost alone (the per-call
# table of docs/performance.md) is not what the loop pays. The switches are
# built only in the scratch copy, never into a shipped library; CI only
# checks that the patch still applies (scripts/test.sh).
#
#   scripts/bench_ablation.sh [RUNS]      (default 8 runs of 10 repetitions)
#
# Prints a table and writes out/bench/ablation/ablation.json. No timing
# assertion: the machine is shared; compare rows of one run only.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
RUNS=${1:-8}
OUT=$ROOT/out/bench/ablation
rm -rf "$OUT"
mkdir -p "$OUT/runs"
SCRATCH=$(mktemp -d)
cleanup() {
  git -C "$ROOT" worktree remove --force "$SCRATCH/tree" >/dev/null 2>&1 || true
  rm -rf "$SCRATCH"
}
trap cleanup EXIT

scripts/venv.sh
PY=$ROOT/venv/bin/python

echo "== scratch build of $(git rev-parse --short HEAD) with benches/ablation/switches.patch" >&2
git worktree add --quiet --detach "$SCRATCH/tree" HEAD
if ! git -C "$SCRATCH/tree" apply "$ROOT/benches/ablation/switches.patch"; then
  echo "benches/ablation/switches.patch no longer applies to HEAD: bring it up to date" >&2
  exit 1
fi
# Its own target directory (kept between runs for the dependencies): the
# scratch library must never replace target/release's.
export CARGO_TARGET_DIR=$ROOT/target/ablation
(cd "$SCRATCH/tree" && cargo build --release --locked --lib) >"$OUT/build.log" 2>&1 ||
  { cat "$OUT/build.log"; exit 1; }
MASTER=$(cd "$SCRATCH/tree" && cargo bench --locked --bench fmi_master --no-run --message-format=json 2>>"$OUT/build.log" |
  $PY -c 'import json, sys
msgs = [json.loads(l) for l in sys.stdin if l.startswith("{")]
print([m["executable"] for m in msgs if m.get("executable") and m["target"]["name"] == "fmi_master"][-1])')
gcc -O2 -shared -fPIC -o "$SCRATCH/nullfmu.so" benches/nullfmu/nullfmu.c
PIN=()
command -v taskset >/dev/null && PIN=(taskset -c "$(($(nproc) - 1))")

# name: the switches it sets (EHA_ABLATE_ prefix left off).
SETS=(
  "as shipped:"
  "no core step:NO_CORE"
  "no Get copy:NO_GET"
  "Set without checks:RAW_SET"
  "doStep without the layer's checks:RAW_STEP"
  "no sample-grid arithmetic:NO_GRID"
  "no output copy:NO_OUTPUTS"
  "doStep without all three:RAW_STEP NO_GRID NO_OUTPUTS"
  "all but the calls, the inputs and the core:NO_GET RAW_SET RAW_STEP NO_GRID NO_OUTPUTS"
)
# Each run starts at another set, so that no set always runs first (after
# the build, or after the same neighbour).
for run in $(seq "$RUNS"); do
  echo "== run $run/$RUNS" >&2
  for i in "${!SETS[@]}"; do
    k=$(((i + run) % ${#SETS[@]}))
    vars=()
    for s in ${SETS[$k]#*:}; do vars+=("EHA_ABLATE_$s=1"); done
    env "${vars[@]}" "${PIN[@]}" "$MASTER" --lib "$CARGO_TARGET_DIR/release/libeha_fmu.so" \
      --null "$SCRATCH/nullfmu.so" --md modelDescription --json "$OUT/runs/$k-$run.json" triple 10 >/dev/null
  done
done

$PY - "$OUT" "$RUNS" "${SETS[@]}" <<'PY'
import json, statistics as st, sys
out, runs, sets = sys.argv[1], int(sys.argv[2]), sys.argv[3:]
rows = []
for k, s in enumerate(sets):
    name, switches = s.split(":", 1)
    per = {key: [] for key in ("core", "ours", "null")}
    for r in range(1, runs + 1):
        t = json.load(open(f"{out}/runs/{k}-{r}.json"))["triple"]
        for key in per:
            per[key].append(st.median(t[key + "_ns"]))
    m = {key: st.median(v) for key, v in per.items()}
    rows.append({"set": name, "switches": switches.split(), "core_ns": m["core"],
                 "triple_ns": m["ours"], "null_ns": m["null"],
                 "overhead_ns": m["ours"] - m["core"],
                 "overhead_runs_ns": [o - c for o, c in zip(per["ours"], per["core"])]})
json.dump({"runs": runs, "rows": rows}, open(f"{out}/ablation.json", "w"), indent=1)
base = rows[0]["overhead_ns"]
print(f"{'removed':45s} {'overhead':>9s} {'x null':>7s} {'change':>7s}")
for r in rows:
    if r["switches"] == ["NO_CORE"]:
        continue
    print(f"{r['set']:45s} {r['overhead_ns']:7.1f}ns {r['overhead_ns'] / r['null_ns']:6.2f}x "
          f"{r['overhead_ns'] - base:+6.1f}")
alone = next(r for r in rows if r["switches"] == ["NO_CORE"])
in_situ = rows[0]["triple_ns"] - alone["triple_ns"]
print(f"our path alone (no core step): {alone['triple_ns']:.1f} ns, "
      f"{alone['triple_ns'] / alone['null_ns']:.2f}x the null triple; the core step inside the "
      f"loop {in_situ:.1f} ns against {rows[0]['core_ns']:.1f} ns natively ({in_situ - rows[0]['core_ns']:+.1f})")
print(f"(median of {runs} runs; overhead = our triple - the pure core step; null FMU triple "
      f"{st.median(r['null_ns'] for r in rows):.1f} ns)")
PY
