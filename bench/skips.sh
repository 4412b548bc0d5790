#!/usr/bin/env bash
# What each skip saves: the step rate of the benchmark's 2000-disc `linear`
# collapse (data/scenes/bench-linear.toml, started from its recorded
# preparation) with everything on (μ = 0.5, drag α = α_r = 1, only the
# floor after wall removal) against the same run frictionless (μ = 0: no
# tangential history, no tangential force), drag-free (α = α_r = 0: the
# plain Verlet path), both, and with the side walls kept (wall work on every
# disc every step; the column then stands instead of spreading, so its list
# is rebuilt less often). The dynamics differ between configurations (a
# frictionless or drag-free column spreads faster, so its list is rebuilt
# more often): the per-phase costs say what each skip itself saves (drag:
# the integration phase; friction: the force phase). One thread; the
# configurations alternate, ROUNDS times (3), and each reports the fastest
# of its median rates.
#
#   bash bench/skips.sh              (about 3 minutes)
set -euo pipefail
cd "$(dirname "$0")/.."
dir=${SKIPS_DIR:-out/skips}
rounds=${ROUNDS:-3}
mkdir -p "$dir"
cargo build --release -q -p sim --bins --example step_rate
scene=data/scenes/bench-linear.toml
prep="$dir/prep.h5"
[ -s "$prep" ] || target/release/sim run "$scene" -o "$prep" --set collapse.duration=1e-9 \
    --set record.collapse.contacts=true --threads 1 --quiet >/dev/null
configs=("everything on|" "frictionless|contact.friction=0" "drag-free|material.drag=0 material.rotational_drag=0"
    "frictionless and drag-free|contact.friction=0 material.drag=0 material.rotational_drag=0" "side walls kept|walls")
declare -A best
for ((round = 0; round < rounds; round++)); do
    for c in "${configs[@]}"; do
        IFS='|' read -r name sets <<<"$c"
        walls=remove
        [ "$sets" = walls ] && walls=keep && sets=""
        # shellcheck disable=SC2086
        out=$(STEP_RATE_WALLS=$walls target/release/examples/step_rate "$scene" "$prep" 1000 1 5 $sets)
        rate=$(grep -o '= [0-9.]* M particle' <<<"$out" | cut -d' ' -f2)
        builds=$(grep -o 'list builds [0-9]*' <<<"$out" | cut -d' ' -f3)
        phases=$(grep -o 'integration [0-9.]*, neighbour [0-9.]*, forces [0-9.]*' <<<"$out" | tr -d ',' | awk '{ print $2 "|" $4 "|" $6 }')
        if [ -z "${best[$name]:-}" ] || awk -v a="$rate" -v b="${best[$name]%% *}" 'BEGIN { exit !(a > b) }'; then
            best[$name]="$rate $builds $phases"
        fi
    done
done
base=${best["everything on"]%% *}
{
    echo "| configuration | M particle-steps/s (1 thread) | against everything on | list builds per 1000 steps | ns per particle-step: integration | neighbour search | forces |"
    echo "|---|---|---|---|---|---|---|"
    for c in "${configs[@]}"; do
        name=${c%%|*}
        read -r rate builds phases <<<"${best[$name]}"
        awk -v n="$name" -v r="$rate" -v b="$base" -v l="$builds" -v p="$phases" 'BEGIN { printf "| %s | %.2f | %+.1f %% | %s | %s |\n", n, r, 100 * (r / b - 1), l, p }'
    done
} | tee "$dir/table.md"
