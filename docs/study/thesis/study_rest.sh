#!/usr/bin/env bash
# Where the study's rest criterion fires: each MODEL.md-reading run of the
# sensitivity sweep (out/thesis-sensitivity, runs 0-5: R0 = 20 and 10, seeds
# 1-3) collapsed again from its own prepared column, ending the collapse
# when |E_k^(j-1) - E_k^j| / E_k^(j-1) < 1e-5 between two consecutive steps
# (rest.criterion = "study", after collapse.min_time = 1). Then
#   analyze summary out/thesis-studyrest/*.h5 --csv out/thesis-studyrest/summary.csv
# gives the time it fired (rest_time) and the runout it would have recorded.
set -euo pipefail
cd "$(dirname "$0")/../../.."
sim=${SIM:-target/release/sim}
mkdir -p out/thesis-studyrest
for k in 0 1 2 3 4 5; do
    run=out/thesis-sensitivity/run-000$k
    [ -s out/thesis-studyrest/run-000$k.h5 ] && continue
    "$sim" run "$run.toml" --from "$run.h5" --set 'rest.criterion="study"' \
        -o out/thesis-studyrest/run-000$k.h5 --threads 1 --quiet
done
