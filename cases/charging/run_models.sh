#!/bin/bash
# The charging case with and without its bar for each model of the bar-effect
# tables in README.md: `bash run_models.sh [--small] [--seed N] MODEL...` with
# MODEL one of those below. Each model's two runs go at once, on one thread
# each, into results/<prefix>bar and results/<prefix>nobar, with their
# summaries in results/<prefix>bar.log and results/<prefix>nobar.log; with
# --small, the same for charging_small.toml under results/small/; with
# --seed N (other than 1), under results/seedN/ or results/small_seedN/.
set -eu
cd "$(dirname "$0")"
bin=../../build/sinterdem
case_file=charging.toml
results=results
if [ "${1:-}" = "--small" ]; then
    case_file=charging_small.toml
    results=results/small
    shift
fi
seed=1
if [ "${1:-}" = "--seed" ]; then
    seed=$2
    shift 2
    if [ "$seed" != 1 ] && [ "$case_file" = charging_small.toml ]; then results=results/small_seed$seed; fi
    if [ "$seed" != 1 ] && [ "$case_file" = charging.toml ]; then results=results/seed$seed; fi
fi
mkdir -p "$results"

pair() {  # prefix, then the model's --set values
    local prefix=$1
    shift
    "$bin" run "$case_file" --out "$results/${prefix}bar" --force --quiet --set run.threads=1 --set run.seed="$seed" "$@" \
        > "$results/${prefix}bar.log" 2>&1 &
    local with=$!
    "$bin" run "$case_file" --out "$results/${prefix}nobar" --force --quiet --set run.threads=1 \
        --set run.seed="$seed" --set walls.5.enabled=false --set 'probes.0.solids=[]' "$@" > "$results/${prefix}nobar.log" 2>&1 &
    local without=$!
    wait $with
    wait $without
}

for model in "$@"; do
    case $model in
    seed) pair "" ;;                                                   # the seed's law: 12 mN at once
    built) pair built_ --set 'contact.adhesion.build_time="30 ms"' ;;  # Table 1's calibrated model
    # The same with the force scaled from the 8 mm row to 16 mm: keeping the
    # bulk cohesive stress (F ~ d^2, 4 x 12 mN) or the Bond number (F ~ d^3, 8 x).
    built_stress) pair built_stress_ --set 'contact.adhesion.build_time="30 ms"' \
        --set 'contact.adhesion.force="48 mN"' ;;
    built_bond) pair built_bond_ --set 'contact.adhesion.build_time="30 ms"' \
        --set 'contact.adhesion.force="96 mN"' ;;
    # The seed's law, its force scaled the same two ways.
    seed_stress) pair seed_stress_ --set 'contact.adhesion.force="48 mN"' ;;
    seed_bond) pair seed_bond_ --set 'contact.adhesion.force="96 mN"' ;;
    *)
        echo "run_models.sh: unknown model $model (seed, built, built_stress, built_bond," \
            "seed_stress, seed_bond)" >&2
        exit 2
        ;;
    esac
done
