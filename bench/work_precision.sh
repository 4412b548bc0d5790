#!/usr/bin/env bash
# Work against precision over whole collapses: for each contact law (wca,
# linear), two columns (a ≈ 0.5 and a ≈ 3) and several seeds, one packing is
# prepared at the step dt0 the engine chooses at 50 steps per contact period
# (its choice before the per-law defaults this study set), and its collapse
# is then run to rest from that same packing at m·dt0 for a range of m, and
# against a reference at a small multiple (wca: dt0/2, linear: dt0/8). A
# twin at 1.001·dt0 measures the chaos floor: how far two runs drift apart
# when the step changes by 0.1 %, which no accuracy can remove. The
# preparation itself is also run at every m (its H0 is compared with the
# reference's). Every run is one thread; two run at a time.
#
#   bash bench/work_precision.sh     (about 45 minutes on 2 cores)
#
# Settings (environment): WP_DIR (out/work-precision), WP_SEEDS ("1 2 3"),
# WP_GRAINS (500), WP_COLUMNS ("a0.5:13.2 a3:5.4", name:R0), WP_LAWS
# ("wca linear"), WP_JOBS (2). The table and the figure come from
# `cargo run --release -p analyze --example work_precision -- DIR wca=8 linear=6`,
# which this script calls at the end (8 and 6: the largest stable multiples of
# the tall column in bench/stability.sh).
set -uo pipefail
cd "$(dirname "$0")/.."
dir=${WP_DIR:-out/work-precision}
read -r -a seeds <<<"${WP_SEEDS:-1 2 3}"
read -r -a columns <<<"${WP_COLUMNS:-a0.5:13.2 a3:5.4}"
read -r -a laws <<<"${WP_LAWS:-wca linear}"
grains=${WP_GRAINS:-500}
jobs=${WP_JOBS:-2}
scene=data/scenes/study-discs.toml
mkdir -p "$dir/runs"
cargo build --release -q -p sim -p analyze --bins || exit 1
sim=$PWD/target/release/sim
analyze=$PWD/target/release/analyze

multiples() {
    case $1 in
        wca) echo "0.5 1 1.001 2 4 8 16" ;;
        *) echo "0.125 0.5 1 1.001 2 4 8" ;;
    esac
}

# One run: KIND (prep or collapse), LAW, COLUMN, R0, SEED, M, DT0. Writes
# runs/NAME.log and runs/NAME.csv (the analyzer's summary plus the wall
# time), then deletes the recording unless WP_KEEP is set.
run_one() {
    local kind=$1 law=$2 column=$3 r0=$4 seed=$5 m=$6 dt0=$7
    local name="$kind-$law-$column-$seed-$m" out="$dir/runs/$kind-$law-$column-$seed-$m"
    [ -s "$out.csv" ] && return 0
    local dt
    dt=$(awk -v m="$m" -v d="$dt0" 'BEGIN { printf "%.9e", m * d }')
    local sets=(--set "contact.law=\"$law\"" --set "column.grains=$grains" --set "column.half_width=$r0"
        --set "seed=$seed" --set "integration.dt=$dt" --set record.collapse.contacts=false
        --set record.collapse.interval=1.0)
    if [ "$kind" = prep ]; then
        sets+=(--set collapse.duration=1e-9)
    else
        sets+=(--from "$dir/prep-$law-$column-$seed.h5")
    fi
    "$sim" run "$scene" "${sets[@]}" -o "$out.h5" --threads 1 --quiet >"$out.log" 2>&1
    local code=$?
    local wall
    wall=$(awk '/^wall time/ { print $3 }' "$out.log")
    if [ "$code" = 0 ]; then
        "$analyze" summary "$out.h5" --csv "$out.summary.csv" >/dev/null 2>&1 || code=99
    fi
    {
        echo "kind,law,column,seed,m,dt,exit,wall [s],summary"
        echo "$kind,$law,$column,$seed,$m,$dt,$code,${wall:-nan},$name.summary.csv"
    } >"$out.csv"
    [ -n "${WP_KEEP:-}" ] || rm -f "$out.h5" "$out.xdmf" "$out.xdmf2"
    echo "$name: exit $code, ${wall:-?} s"
}
export -f run_one
export dir grains scene sim analyze

# The packings: one per law, column and seed, at the default step (its dt0
# is read from the log).
jobfile="$dir/jobs.txt"
: >"$jobfile"
for law in "${laws[@]}"; do
    for column in "${columns[@]}"; do
        name=${column%%:*}
        r0=${column#*:}
        for seed in "${seeds[@]}"; do
            prep="$dir/prep-$law-$name-$seed"
            if [ ! -s "$prep.h5" ]; then
                "$sim" run "$scene" --set "contact.law=\"$law\"" --set integration.steps_per_period=50 --set "column.grains=$grains" \
                    --set "column.half_width=$r0" --set "seed=$seed" --set collapse.duration=1e-9 \
                    -o "$prep.h5" --threads 1 --quiet >"$prep.log" 2>&1 || {
                    echo "preparation $prep failed: see $prep.log"
                    exit 1
                }
            fi
            dt0=$(grep -o 'dt = [0-9.e+-]*' "$prep.log" | head -1 | cut -d' ' -f3)
            for m in $(multiples "$law"); do
                # Cost grows as 1/m: the longest runs go first.
                cost=$(awk -v m="$m" -v l="$law" 'BEGIN { printf "%.6f", (l == "wca" ? 10 : 1) / m }')
                echo "$cost collapse $law $name $r0 $seed $m $dt0" >>"$jobfile"
                echo "$(awk -v c="$cost" 'BEGIN { printf "%.6f", c / 20 }') prep $law $name $r0 $seed $m $dt0" >>"$jobfile"
            done
        done
    done
done
sort -rn "$jobfile" | cut -d' ' -f2- | xargs -P "$jobs" -L 1 bash -c 'run_one "$@"' _

# The table (runs.csv, table.md) and the figure (work-precision.svg).
cargo run --release -q -p analyze --example work_precision -- "$dir" wca=8 linear=6
