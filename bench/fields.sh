#!/usr/bin/env bash
# What `analyze fields` costs: the study's 2000-disc column
# (data/scenes/study-discs.toml) collapsed for 100 time units with a frame
# and its contacts every 0.1 (1001 collapse frames, about 270 MB; made once
# into out/bench-fields/run.h5, some minutes), then coarse-grained at every
# frame with each kernel on cells and widths of one mean diameter, REPEATS
# times (3) each; reports the median wall time and the largest resident
# memory, and the same at every tenth frame (memory should not grow with the
# number of frames). Target (issue 30): under 30 s for the 1001 frames on
# both cores.
#
#   bash bench/fields.sh
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q -p sim -p analyze --bins
dir=out/bench-fields
mkdir -p "$dir"
[ -s "$dir/run.h5" ] || target/release/sim run data/scenes/study-discs.toml -o "$dir/run.h5" \
    --set record.collapse.interval=0.1 --set collapse.duration=100 --quiet
for kernel in gaussian lucy; do
    for every in 0.1 1; do
        times=() rss=0 frames=
        for _ in $(seq "${REPEATS:-3}"); do
            out=$({ /usr/bin/time -f "%e %M" target/release/analyze fields "$dir/run.h5" --every "$every" \
                --kernel "$kernel" -o "$dir/fields-$kernel.h5"; } 2>&1)
            frames=$(grep -o '^[0-9]* frames' <<<"$out")
            read -r t m < <(tail -1 <<<"$out")
            times+=("$t")
            [ "$m" -gt "$rss" ] && rss=$m
        done
        median=$(printf '%s\n' "${times[@]}" | sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}')
        echo "fields: $kernel kernel, $frames (every $every): median ${median} s, max RSS $((rss / 1024)) MiB"
    done
done
