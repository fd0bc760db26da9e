#!/usr/bin/env bash
# Performance benchmarks of issue 6, side by side in one run:
#   1. one control step natively (criterion, benches/step.rs) vs numpy ports and
#      filterpy (benches/python/peers.py), after checking they compute the same numbers;
#   2. the FMI call triple of our controller FMU vs a do-nothing C FMU
#      (benches/nullfmu/nullfmu.c), from a native master (benches/fmi_master.rs) and fmpy,
#      and what its overhead is made of (scripts/bench_ablation.sh);
#   3. closed-loop throughput: native loop, native master, fmpy master (eha_fmu.cosim),
#      with a perf profile of the fmpy master when perf is available;
#   4. scaling with simulated time (1, 10, 100 s), peak RSS, allocations per step.
# Writes docs/performance.md (generated: do not edit it by hand). Raw data: out/bench/.
# No timing assertion anywhere: the machine is shared; read the ranges.
set -euo pipefail
cd "$(dirname "$0")/.."
start=$(date +%s)
load_start=$(cut -d' ' -f1-3 /proc/loadavg)
OUT=out/bench
rm -rf "$OUT"
mkdir -p "$OUT"
# The source state measured: the commit and any tracked file changed in the work tree.
{ git rev-parse --short HEAD; git status --porcelain --untracked-files=no; } >"$OUT/git.txt" 2>/dev/null || true

scripts/venv.sh
PY=venv/bin/python
step() { echo "== $* ($(($(date +%s) - start)) s)" >&2; }

# Everything measured is copied into $OUT first: other work on this machine
# may rebuild target/ or fmu/ while this runs.
step "build: library, eha, FMUs, native master, null FMU"
scripts/build_fmus.sh >"$OUT/build.log" 2>&1 || { cat "$OUT/build.log"; exit 1; }
cp target/release/libeha_fmu.so target/release/eha target/release/fmu_package "$OUT/"
"$OUT/fmu_package" package "$OUT/libeha_fmu.so" "$OUT/fmu" >>"$OUT/build.log"
$PY -c 'import sys, zipfile, os
os.makedirs(sys.argv[1] + "/md", exist_ok=True)
for m in ("EhaController", "EhaPlant"):
    with zipfile.ZipFile(f"{sys.argv[1]}/fmu/{m}.fmu") as z, open(f"{sys.argv[1]}/md/{m}.xml", "wb") as f:
        f.write(z.read("modelDescription.xml"))' "$OUT"
MASTER_BUILT=$(cargo bench --bench fmi_master --no-run --message-format=json 2>>"$OUT/build.log" |
  $PY -c 'import json, sys
msgs = [json.loads(l) for l in sys.stdin if l.startswith("{")]
print([m["executable"] for m in msgs if m.get("executable") and m["target"]["name"] == "fmi_master"][-1])')
cp "$MASTER_BUILT" "$OUT/fmi_master"
MASTER="$OUT/fmi_master --lib $OUT/libeha_fmu.so --null $OUT/nullfmu.so --md $OUT/md"
gcc -O2 -shared -fPIC -o "$OUT/nullfmu.so" benches/nullfmu/nullfmu.c
export EHA="$OUT/eha"
PEERS="$PY benches/python/peers.py --fmu $OUT/fmu"
$PEERS nullfmu "$OUT/nullfmu.so" "$OUT/null"

step "native traces (eha run) and the numerical check of the Python ports"
# The ports are the seed's loop, without the input-delay compensation
# (crates/eha-core/src/controller_filter/delay.rs): the traces they are checked on run with
# input_delay = 0.
for s in smcf_linear default dsmc_ekf; do
  "$EHA" run "scenarios/$s.toml" --set controller.input_delay=0 --out "$OUT" >/dev/null 2>&1
done
$PEERS check "$OUT"

step "1. criterion: benches/step.rs"
for b in vsf_step svsf_revised_step ekf_step smcf_step ssmcf_step dsmc_ekf_step \
  closed_loop_step_ssmcf_nonlinear_rk4 peer_smcf_step peer_ssmcf_step peer_dsmc_ekf_step \
  peer_ekf_predict_update; do
  rm -rf "target/criterion/$b"
done
cargo bench --bench step -- --warm-up-time 1 --measurement-time 3 >"$OUT/criterion.txt" 2>&1 ||
  { cat "$OUT/criterion.txt"; exit 1; }
grep -E "time:" "$OUT/criterion.txt" >&2 || true

step "1. Python peers"
$PEERS steps "$OUT" "$OUT/python_steps.json"

step "2, 3. native master (fmi_master): call triple and closed loops"
$MASTER --json "$OUT/fmi_master.json" >/dev/null

step "2. what the triple's overhead is made of: scripts/bench_ablation.sh"
scripts/bench_ablation.sh 8 >"$OUT/ablation.txt"
cat "$OUT/ablation.txt" >&2

step "2, 3. fmpy: call triple and cosim.run"
$PEERS fmpy "$OUT/null" "$OUT/fmpy.json"

if command -v perf >/dev/null && perf record -q -o "$OUT/perf.probe" true >/dev/null 2>&1; then
  step "3. perf: the fmpy master's loop; where our call triple spends its time"
  for s in default smcf_linear; do
    perf record -q -k CLOCK_MONOTONIC -F 1999 -o "$OUT/perf_$s.data" -- \
      $PEERS profile "$s" 30 "$OUT/profile_$s.json" >/dev/null 2>&1
  done
  perf record -q -F 4999 -o "$OUT/perf_triple.data" -- \
    $MASTER --json "$OUT/fmi_triple.json" triple 20 >/dev/null 2>&1
else
  echo "perf is not available: no sampling profile" >&2
fi

step "4. scaling: 1, 10, 100 s simulated, one process each"
: >"$OUT/scale.jsonl"
for rep in 1 2 3; do
  for s in 1 10 100; do
    $MASTER scale native "$s" >>"$OUT/scale.jsonl"
    $MASTER scale master "$s" >>"$OUT/scale.jsonl"
    $PEERS scale "$s" >>"$OUT/scale.jsonl"
  done
done

step "4. allocations per step: tests/allocation.rs"
cargo test --release --test allocation >"$OUT/allocation.txt" 2>&1 || true
grep -E "^test |test result" "$OUT/allocation.txt" >&2 || true

echo "{\"total_s\": $(($(date +%s) - start)), \"load_start\": \"$load_start\"}" >"$OUT/timing.json"
step "report"
$PEERS report "$OUT" docs/performance.md
# The campaign throughput section: measured by eha_fmu.campaign.bench (minutes;
# CAMPAIGN_BENCH=1 re-measures it here), otherwise put back from its last data.
if [ "${CAMPAIGN_BENCH:-0}" = 1 ]; then
  $PY -m eha_fmu.campaign.bench
elif [ -f docs/metrics/campaign_bench.json ]; then
  $PY -m eha_fmu.campaign.bench --section
fi
# The core on a Cortex-M7 (qemu): its section, from tests/mcu.rs
EHA_MCU_REPORT=docs/performance.md cargo test --release --locked --test mcu >"$OUT/mcu.txt" 2>&1 ||
  { cat "$OUT/mcu.txt" >&2; exit 1; }
echo "wrote docs/performance.md ($(($(date +%s) - start)) s)"
