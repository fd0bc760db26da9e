#!/usr/bin/env bash
# Step time of each controller-filter now against an earlier commit, side by
# side in one run: both trees' benches/step.rs (criterion) built first, then
# run alternately ROUNDS times, so that a change of the machine's load hits
# both. Prints the median of each benchmark per tree and the ratio
# now / then; raw output in out/bench_compare/.
#
#     scripts/bench_compare.sh [REV (default: the commit before the input-delay work)] [ROUNDS (default 3)]
#
# No assertion: the machine is shared; read the ratios (the goal of the
# input-delay work: each algorithm within 20 % of its previous step time).
set -euo pipefail
cd "$(dirname "$0")/.."
REV=${1:-08b38e7}
ROUNDS=${2:-3}
OUT=out/bench_compare
rm -rf "$OUT"
mkdir -p "$OUT"
THEN="$OUT/then"
git worktree add --detach "$THEN" "$REV" >/dev/null
trap 'git worktree remove --force "$THEN"' EXIT
FILTER='smcf_step|ssmcf_step|dsmc_ekf_step|closed_loop_step'
# Each tree in its own target directory (the same flags, the same toolchain).
echo "building $REV and HEAD benches" >&2
(cd "$THEN" && cargo bench --bench step --no-run >/dev/null 2>&1)
cargo bench --bench step --no-run >/dev/null 2>&1
for r in $(seq 1 "$ROUNDS"); do
  for tree in then now; do
    dir=.; [ "$tree" = then ] && dir="$THEN"
    echo "round $r: $tree" >&2
    (cd "$dir" && cargo bench --bench step -- --noplot "$FILTER" 2>/dev/null) >"$OUT/$tree-$r.txt"
  done
done
venv/bin/python - "$OUT" "$ROUNDS" "$REV" <<'EOF'
import re, statistics, sys
out, rounds, rev = sys.argv[1], int(sys.argv[2]), sys.argv[3]
unit = {"ps": 1e-3, "ns": 1.0, "µs": 1e3, "us": 1e3, "ms": 1e6}
def parse(path):
    res, name = {}, None
    for line in open(path):
        m = re.match(r"^(\S+)\s+time:\s+\[\S+ \S+ (\S+) (\S+)", line)
        if m:
            res[m.group(1)] = float(m.group(2)) * unit[m.group(3)]
            continue
        m = re.match(r"^(\S+)$", line.strip())
        if m and "time:" not in line:
            name = m.group(1)
        m = re.match(r"^\s+time:\s+\[\S+ \S+ (\S+) (\S+)", line)
        if m and name:
            res[name] = float(m.group(1)) * unit[m.group(2)]
    return res
runs = {t: [parse(f"{out}/{t}-{r}.txt") for r in range(1, rounds + 1)] for t in ("then", "now")}
names = sorted(set(runs["now"][0]) & set(runs["then"][0]))
print(f"| benchmark | {rev} ns (median of {rounds}) | HEAD ns | HEAD / {rev} |")
print("|---|---|---|---|")
for n in names:
    a = statistics.median(r[n] for r in runs["then"])
    b = statistics.median(r[n] for r in runs["now"])
    print(f"| {n} | {a:.1f} | {b:.1f} | {b / a:.2f} |")
EOF
