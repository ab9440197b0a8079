#!/bin/bash
# Runs two builds of bench_settled_bed in turn, ROUNDS times each, and prints
# each one's best and median particle-steps per second. On a shared virtual
# machine whose speed drifts within minutes, only runs alternated like this
# (or the rounds of one invocation) compare two builds.
#
#   tools/alternate_bench.sh OLD_BENCH NEW_BENCH ROUNDS [bench options...]
#   e.g. tools/alternate_bench.sh /tmp/bench_old build/src/bench_settled_bed 8 --threads 1 --cpus 1
#
# Each run is `--steps 1000 --rounds 1 --no-liggghts` unless the options say
# otherwise (later options win).
set -euo pipefail
if [ $# -lt 3 ]; then
    echo "usage: $0 OLD_BENCH NEW_BENCH ROUNDS [bench options...]" >&2
    exit 2
fi
old=$1 new=$2 rounds=$3
shift 3
here=$(cd "$(dirname "$0")/.." && pwd)
case_dir=${SINTERDEM_BENCH_CASE:-$here/../shared/bench/liggghts_settled_bed}
for bin in "$old" "$new"; do
    [ -x "$bin" ] || { echo "$0: $bin is not an executable" >&2; exit 2; }
done
[ -d "$case_dir" ] || { echo "$0: no bench case at $case_dir (set SINTERDEM_BENCH_CASE)" >&2; exit 2; }
for ((k = 0; k < rounds; ++k)); do
    for bin in "$old" "$new"; do
        rate=$("$bin" --bench "$case_dir" --steps 1000 --rounds 1 --no-liggghts "$@" 2>&1 |
            sed -n 's/.*= \([0-9.e+]*\) particle-steps\/s.*/\1/p' | head -1)
        [ -n "$rate" ] || { echo "$0: $bin printed no rate" >&2; exit 1; }
        echo "$bin $rate"
    done
done | /usr/bin/python3 -c '
import statistics, sys
rates = {}
for line in sys.stdin:
    name, rate = line.split()
    rates.setdefault(name, []).append(float(rate))
for name, r in rates.items():
    print("%s: best %.3g, median %.3g particle-steps/s over %d runs" % (name, max(r), statistics.median(r), len(r)))
'
