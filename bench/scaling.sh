#!/usr/bin/env bash
# Scaling: cost per particle-step against the number of discs N (10^3 to
# 10^5), one thread and two, memory per disc, and rods against discs per
# disc. Each column is the benchmark's `linear` column
# (data/scenes/bench-linear.toml) with N discs and R0 = N/100, so that its
# height, and with it the load the soft `linear` law must carry, stays that
# of the 1000-disc column (a ≈ 0.6 at 10^3, falling as 1/N; the cost per
# particle-step depends on the packing, not on a), prepared to rest once;
# the step rate is then measured on its collapse by the `step_rate` example
# (median of 5 repeats of a fixed number of steps, about 2·10^7
# particle-steps each). Rods: the same disc counts as N/5 rods of 5 discs
# on the same R0 (a layer about twice as tall: rods pack loosely). Memory: the peak resident size of `sim run` for the preparation
# (`/usr/bin/time -v`), whose growth per disc between sizes is the memory per
# disc.
#
#   bash bench/scaling.sh            (about 20 minutes on 2 cores)
#
# Results go to out/scaling/table.md (or $SCALING_DIR); SCALING_SIZES
# overrides the disc counts ("1000 3000 10000 30000 100000"); SCALING_SET
# adds scene settings to every run, as "key=value key=value" (for example
# SCALING_SET="contact.normal_stiffness=22860": four times the benchmark's
# stiffness, enough for the 10^5-disc rod column).
set -euo pipefail
cd "$(dirname "$0")/.."
dir=${SCALING_DIR:-out/scaling}
read -r -a sizes <<<"${SCALING_SIZES:-1000 3000 10000 30000 100000}"
read -r -a extra <<<"${SCALING_SET:-}"
mkdir -p "$dir"
cargo build --release -q -p sim --bins --example step_rate
sim=target/release/sim
rate=target/release/examples/step_rate
scene=data/scenes/bench-linear.toml

table="$dir/table.md"
{
    echo "| grains | discs per grain | discs | R0 | peak memory [MiB] | steps timed | 1 thread [M p-s/s] | ns per particle-step | 2 threads [M p-s/s] | 2 threads / 1 |"
    echo "|---|---|---|---|---|---|---|---|---|---|"
} >"$table"
for n in "${sizes[@]}"; do
    for shape in 1 5; do
        grains=$((n / shape))
        r0=$(awk -v n="$n" 'BEGIN { printf "%.3f", n / 100 }')
        sets=(--set "column.grains=$grains" --set "column.discs_per_grain=$shape" --set "column.half_width=$r0")
        for kv in "${extra[@]}"; do sets+=(--set "$kv"); done
        prep="$dir/prep-$n-$shape.h5"
        /usr/bin/time -v "$sim" run "$scene" "${sets[@]}" --set collapse.duration=1e-9 \
            --set record.collapse.contacts=false -o "$prep" --threads 1 --quiet >"$dir/prep-$n-$shape.log" 2>&1 || {
            echo "preparation of $n discs (N_l = $shape) failed: see $dir/prep-$n-$shape.log"
            exit 1
        }
        rss=$(awk '/Maximum resident set size/ { printf "%.1f", $6 / 1024 }' "$dir/prep-$n-$shape.log")
        steps=$(awk -v n="$n" 'BEGIN { s = int(2e7 / n); if (s < 200) s = 200; print s }')
        kv=("column.grains=$grains" "column.discs_per_grain=$shape" "column.half_width=$r0" "${extra[@]}")
        one=$("$rate" "$scene" "$prep" "$steps" 1 5 "${kv[@]}")
        two=$("$rate" "$scene" "$prep" "$steps" 2 5 "${kv[@]}")
        # Median rate in M particle-steps/s.
        m1=$(grep -o '= [0-9.]* M particle' <<<"$one" | head -1 | cut -d' ' -f2)
        m2=$(grep -o '= [0-9.]* M particle' <<<"$two" | head -1 | cut -d' ' -f2)
        echo "$one" >"$dir/rate-$n-$shape-1.txt"
        echo "$two" >"$dir/rate-$n-$shape-2.txt"
        awk -v g="$grains" -v s="$shape" -v n="$n" -v r="$r0" -v m="$rss" -v st="$steps" -v a="$m1" -v b="$m2" \
            'BEGIN { printf "| %d | %d | %d | %s | %s | %d | %.2f | %.0f | %.2f | %.2f |\n", g, s, n, r, m, st, a, 1e3 / a, b, b / a }' >>"$table"
        rm -f "$prep" "${prep%.h5}.xdmf" "${prep%.h5}.xdmf2"
    done
done
cat "$table"
