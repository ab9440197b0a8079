#!/bin/bash
# The 2 mm row's feed mass with Table 1's calibrated model (the seed's 12 mN
# built up over 30 ms of rest), seed 1, the stream of ../aor_stream.toml at
# 2 kg/s, read 0.7 s after the stream ends: `bash mass_sweep.sh MASS_KG...`,
# all at once on one thread each, into mass_sweep/m<MASS>/. The 0.3 kg point is
# the study's own run (runs/, see README.md).
set -eu
cd "$(dirname "$0")"
for m in "$@"; do
    duration=$(/usr/bin/python3 -c "print(f'{$m / 2 + 0.7:.4g}')")
    ../../../build/sinterdem run ../aor_stream.toml --out "mass_sweep/m$m" --force --quiet \
        --set "run.duration=\"$duration s\"" --set "insertions.0.mass=\"$m kg\"" \
        --set 'insertions.0.sizes.0.diameter="2 mm"' --set 'contact.adhesion.build_time="30 ms"' \
        --set run.seed=1 --set run.threads=1 > "mass_sweep/m$m.log" 2>&1 &
done
wait
for m in "$@"; do
    echo "$m kg: $(tail -1 "mass_sweep/m$m/probe_aor.csv")"
done
