#!/bin/bash
# Builds sinterdem with profile-guided optimisation in one folder (default
# build-pgo): an instrumented build, a training run of the settled bed (one and
# two threads, the 10-triangle and a tessellated box) and of the pour case,
# then the optimised build from that profile. The bits are those of the plain
# build (no floating-point operation changes); the speed is in
# tools/results/settled_bed.md.
#
#   tools/pgo_build.sh [BUILD_DIR]     e.g. then build-pgo/src/bench_settled_bed ...
#
# Needs ../shared/bench/liggghts_settled_bed (SINTERDEM_BENCH_CASE to move it).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
dir=${1:-$here/build-pgo}
case_dir=${SINTERDEM_BENCH_CASE:-$here/../shared/bench/liggghts_settled_bed}
[ -f "$case_dir/data.bed.gz" ] || { echo "$0: no bench case at $case_dir (set SINTERDEM_BENCH_CASE)" >&2; exit 2; }
jobs=$(nproc)
mkdir -p "$dir"
log=$dir/pgo.log

echo "pgo: instrumented build in $dir"
find "$dir" -name '*.gcda' -delete 2>/dev/null || true
cmake -S "$here" -B "$dir" -DCMAKE_BUILD_TYPE=Release -DSINTERDEM_PGO=generate > "$log" 2>&1 ||
    { cat "$log"; exit 1; }
cmake --build "$dir" -j "$jobs" --target sinterdem bench_settled_bed >> "$log" 2>&1 ||
    { grep -E -A5 "error" "$log" | head -40; exit 1; }

echo "pgo: training"
bench="$dir/src/bench_settled_bed --bench $case_dir --rounds 1 --no-liggghts"
$bench --steps 300 --threads 1 > /dev/null
$bench --steps 300 --threads 2 > /dev/null
$bench --steps 100 --threads 1 --tessellate 10 > /dev/null
out=$(mktemp -d)
(cd "$here" && "$dir/sinterdem" run cases/pour/pour.toml --out "$out" --force --quiet \
    --set 'run.duration="0.3 s"' > /dev/null)
rm -rf "$out"

echo "pgo: optimised build in $dir"
cmake -S "$here" -B "$dir" -DSINTERDEM_PGO=use >> "$log" 2>&1 || { cat "$log"; exit 1; }
cmake --build "$dir" -j "$jobs" --target sinterdem bench_settled_bed >> "$log" 2>&1 ||
    { grep -E -A5 "error" "$log" | head -40; exit 1; }
if grep -q "warning:" "$log"; then
    grep "warning:" "$log" | head -20
    echo "pgo: the build has warnings (see $log)"
fi
echo "pgo: done: $dir/sinterdem, $dir/src/bench_settled_bed"
