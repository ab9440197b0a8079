#!/usr/bin/env bash
# Scaling of sinterdem over MPI ranks (one thread each), beside LIGGGHTS on the
# same bed, in one invocation, the programs taking turns in every round:
#   strong: the settled bed of shared/bench (17,251 spheres) on 1 and 2 ranks,
#           and LIGGGHTS on 1 and 2 processes;
#   weak:   N copies of the bed side by side on N ranks (N = 1, 2, 4; 4 ranks
#           share this machine's 2 cores, so that row measures oversubscription);
#   time to solution: the small charging case (cases/charging/charging_small.toml,
#           4 s simulated) on 1 and 2 ranks.
# Prints the best particle-steps per second of each row.
# Usage: tools/bench_mpi.sh [steps] [rounds]    (after tools/setup.sh)
set -euo pipefail
cd "$(dirname "$0")/.."
steps=${1:-5000}
rounds=${2:-3}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
export OMPI_MCA_btl_vader_single_copy_mechanism=none  # no cross-memory attach in containers
bench=build/src/bench_settled_bed
log=$(mktemp -d)/bench_mpi
mkdir -p "$log"
echo "sinterdem MPI scaling, $(date -u +%F), $(nproc) cores, $steps steps per run, $rounds rounds; logs in $log"

launch() {  # launch RANKS command...
    local n=$1
    shift
    if [ "$n" -eq 1 ]; then "$@"; else mpirun --oversubscribe -np "$n" "$@"; fi
}
rate() { sed -n 's/^best: [A-Za-z]* \([0-9.e+]*\).*/\1/p' "$1"; }
keep_best() {  # keep_best NAME VALUE
    local old=${best[$1]:-0}
    best[$1]=$(awk -v a="$old" -v b="$2" 'BEGIN { print (b > a ? b : a) }')
}
declare -A best
for r in $(seq 1 "$rounds"); do
    for n in 1 2; do
        launch "$n" $bench --steps "$steps" --rounds 1 --no-liggghts > "$log/strong_$n.$r"
        keep_best "strong sinterdem $n" "$(rate "$log/strong_$n.$r")"
        $bench --steps "$steps" --rounds 1 --liggghts-only --liggghts-ranks "$n" > "$log/lig_$n.$r"
        keep_best "strong LIGGGHTS $n" "$(rate "$log/lig_$n.$r")"
    done
    for n in 1 2 4; do
        launch "$n" $bench --steps "$steps" --rounds 1 --no-liggghts --tiles "${n}x1" > "$log/weak_$n.$r"
        keep_best "weak sinterdem $n" "$(rate "$log/weak_$n.$r")"
    done
done
for n in 1 2; do
    start=$(date +%s.%N)
    launch "$n" build/sinterdem run cases/charging/charging_small.toml --quiet --force \
        --set run.threads=1 --out "$log/charging_$n" > "$log/charging_$n.log"
    best["charging wall s $n"]=$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }')
done

printf "\n%-28s %s\n" "row" "particle-steps/s (best)"
for key in "strong sinterdem 1" "strong sinterdem 2" "strong LIGGGHTS 1" "strong LIGGGHTS 2" \
    "weak sinterdem 1" "weak sinterdem 2" "weak sinterdem 4"; do
    printf "%-28s %s\n" "$key" "${best[$key]}"
done
for n in 1 2; do printf "%-28s %s s\n" "charging_small, $n rank(s)" "${best["charging wall s $n"]}"; done
awk -v a="${best["strong sinterdem 1"]}" -v b="${best["strong sinterdem 2"]}" \
    -v c="${best["strong LIGGGHTS 1"]}" -v d="${best["strong LIGGGHTS 2"]}" \
    'BEGIN { printf "\nstrong scaling, 2 ranks over 1: sinterdem %.2f, LIGGGHTS %.2f; sinterdem/LIGGGHTS on 2: %.2f\n", b / a, d / c, b / d }'
awk -v a="${best["weak sinterdem 1"]}" -v b="${best["weak sinterdem 2"]}" -v c="${best["weak sinterdem 4"]}" \
    'BEGIN { printf "weak scaling efficiency (rate per rank over 1 rank): 2 ranks %.2f, 4 ranks %.2f (oversubscribed)\n", b / (2 * a), c / (4 * a) }'
echo "rank 0 of the 2-rank runs:"
grep -h "MPI ranks" "$log/strong_2.1" "$log/weak_2.1" || true
grep -h "rank 0:" "$log/charging_2.log" || true
