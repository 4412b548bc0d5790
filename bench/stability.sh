#!/usr/bin/env bash
# Stability stress test: for each contact law and column, the time step is
# raised as a multiple m of the default the engine chooses until the run fails, and the outcome of every multiple is tabulated:
# completed (with R∞/R0), a numerical failure (its kind), or not at rest in
# time. A failure must be the engine's own message (exit code 1), never a
# panic or a non-finite result.
#
#   bash bench/stability.sh            (about 5 minutes on 2 cores)
#
# Columns: the small demo column (200 discs, a ≈ 1.5) and a tall one
# (500 discs between walls at ±3, a ≈ 9: the fastest impacts of the study's
# range). Results go to out/stability/table.md (or $STABILITY_DIR).
set -uo pipefail
cd "$(dirname "$0")/.."
dir=${STABILITY_DIR:-out/stability}
mkdir -p "$dir"
cargo build --release -q -p sim --bins
sim=target/release/sim
multiples=(1 1.5 2 3 4 6 8 12 16)
columns=("small|data/scenes/small.toml|" "tall|data/scenes/small.toml|column.grains=500 column.half_width=3.0")

table="$dir/table.md"
{
    echo "| column | law | default dt | largest stable multiple | outcome per multiple m of the default dt |"
    echo "|---|---|---|---|---|"
} >"$table"
for column in "${columns[@]}"; do
    IFS='|' read -r cname scene extra <<<"$column"
    for law in wca linear hertz; do
        outcomes=()
        stable=0
        default_dt=""
        for m in "${multiples[@]}"; do
            # Multiples of the step at 50 steps per contact period (the engine's
            # choice before the per-law defaults), so the table keeps its meaning.
            sets=(--set "contact.law=\"$law\"" --set record.enabled=false --set integration.steps_per_period=50)
            if [ -n "$default_dt" ]; then
                sets+=(--set "integration.dt=$(awk -v m="$m" -v d="$default_dt" 'BEGIN { printf "%.6e", m * d }')")
            fi
            for e in $extra; do sets+=(--set "$e"); done
            log="$dir/$cname-$law-$m.log"
            "$sim" run "$scene" "${sets[@]}" --threads 1 --quiet >"$log" 2>&1
            code=$?
            [ -z "$default_dt" ] && default_dt=$(grep -o 'dt = [0-9.e+-]*' "$log" | head -1 | cut -d' ' -f3)
            case $code in
                0)
                    r=$(awk '/^R∞\/R0/ { print $2 }' "$log")
                    if [[ "$r" =~ ^[0-9.]+$ ]]; then
                        outcomes+=("$m: completed, R∞/R0 = $r")
                        [ "$stable" = 0 ] || [ "$(awk -v a="$m" -v b="$stable" 'BEGIN { print (a > b) }')" = 1 ] && stable=$m
                    else
                        outcomes+=("$m: completed with a non-finite result (a bug)")
                    fi
                    ;;
                1)
                    kind=$(grep -o 'overlap [^(]*limit\|non-finite\|kinetic energy [^ ]* exceeds' "$log" | head -1)
                    grep -q 'numerical failure at step' "$log" && outcomes+=("$m: caught (${kind%% *}…)") ||
                        outcomes+=("$m: exit 1 without the failure message (a bug)")
                    break
                    ;;
                3) outcomes+=("$m: not at rest by max_time") ;;
                *)
                    outcomes+=("$m: exit $code (a bug: see $log)")
                    break
                    ;;
            esac
        done
        line=$(printf '%s; ' "${outcomes[@]}")
        echo "| $cname | $law | $default_dt | $stable | ${line%; } |" >>"$table"
    done
done
cat "$table"
