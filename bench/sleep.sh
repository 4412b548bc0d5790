#!/usr/bin/env bash
# The speed of sleeping grains on whole collapses: the study's 2000-disc
# column at a ≈ 0.9 (R0 = 20) and a ≈ 3.4 (R0 = 10), and its rod column
# (2000 rods of 5 discs, R0 = 20), each prepared once without sleep, then
# collapsed to rest from that packing with sleep off and on, both at the
# same time on one thread each (a 2-core host: side by side, so a
# neighbour's load falls on both). REPEATS (1) repeats swap which starts
# first. Prints per column the wall time of the collapse, the simulated
# time to rest, the steps, the share of grain-steps asleep, the phase
# breakdown and the ratio off / on. Nothing else should run.
#
#   bash bench/sleep.sh              SLEEP="--set integration.sleep.speed=1e-3" bash bench/sleep.sh
#
# Settings (environment): OUT (out/sleep-speed), COLUMNS ("discs:20 discs:10 rods:20"),
# SLEEP (extra --set options of the sleeping run), REPEATS (1).
set -euo pipefail
cd "$(dirname "$0")/.."
out=${OUT:-out/sleep-speed}
read -r -a columns <<<"${COLUMNS:-discs:20 discs:10 rods:20}"
read -r -a sleep_sets <<<"${SLEEP:-}"
repeats=${REPEATS:-1}
mkdir -p "$out"
cargo build --release -q -p sim -p analyze --bins
sim=target/release/sim analyze=target/release/analyze
common=(--threads 1 --quiet --set record.collapse.interval=1.0 --set record.collapse.contacts=false)
# The fields of one run's log: wall time of the whole run, collapse time and
# steps, grain-steps asleep, breakdown.
report() {
    local log=$1
    awk '/^collapsed/ { t = $2; s = $5; sub(/\(/, "", s) }
         /^wall time/ { w = $3 }
         /^sleep/ { a = $(NF - 4) }
         /^breakdown/ { b = $3 " " $4 " forces, " $7 " " $8 " neighbours, " $10 " " $11 " integration" }
         END { printf "%8.1f s  rest %7.1f T  %8s steps  asleep %5s %%  %s\n", w, t, s, (a == "" ? "0" : a), b }' "$log"
}
for column in "${columns[@]}"; do
    shape=${column%%:*} r0=${column#*:}
    scene=data/scenes/study-$shape.toml
    prep="$out/prep-$shape-$r0"
    [ -s "$prep.h5" ] || "$sim" run "$scene" -o "$prep.h5" "${common[@]}" --set "column.half_width=$r0" \
        --set collapse.duration=1e-9 >"$prep.log" 2>&1
    for k in $(seq 1 "$repeats"); do
        off="$out/$shape-$r0-off-$k" on="$out/$shape-$r0-on-$k"
        run_off() { "$sim" run "$scene" --from "$prep.h5" -o "$off.h5" "${common[@]}" --set "column.half_width=$r0" >"$off.log" 2>&1; }
        run_on() {
            "$sim" run "$scene" --from "$prep.h5" -o "$on.h5" "${common[@]}" --set "column.half_width=$r0" \
                --set integration.sleep.enabled=true "${sleep_sets[@]}" >"$on.log" 2>&1
        }
        if [ $((k % 2)) = 1 ]; then
            run_off & sleep 1; run_on & wait
        else
            run_on & sleep 1; run_off & wait
        fi
        echo "$shape R0 = $r0, repeat $k: wall time, time to rest, steps, grain-steps asleep, breakdown; R∞/R0"
        for run in off on; do
            f=${!run}
            "$analyze" summary "$f.h5" --csv "$f.summary.csv" >/dev/null 2>&1
            echo "  $run  $(report "$f.log")  R∞/R0 $(awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "R_inf/R0") c = i } NR == 2 { print $c }' "$f.summary.csv")"
        done
        awk -v a="$(awk '/^wall time/ { print $3 }' "$off.log")" -v b="$(awk '/^wall time/ { print $3 }' "$on.log")" \
            'BEGIN { printf "  wall time off / on: %.2f\n", a / b }'
    done
done
