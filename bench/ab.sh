#!/usr/bin/env bash
# Compares the step rate of two engines on a noisy machine: two `step_rate`
# binaries (built from two commits) run the benchmark's 2000-disc `linear`
# collapse from the same recorded preparation, alternating A, B, A, B, …
# ROUNDS times (8) at each thread count, each run the median of REPEATS (5)
# repeats of STEPS (2000) steps. Reports per binary and thread count the median of the run
# medians and the fastest run seen, and whether the checksums (equal:
# bit-identical trajectories) agree. A neighbouring tenant slows single runs
# by up to half on this machine; alternating spreads that over both.
#
#   cp target/release/examples/step_rate /tmp/a      (on one commit)
#   cp target/release/examples/step_rate /tmp/b      (on the other)
#   bash bench/ab.sh /tmp/a /tmp/b [THREADS…]        (default threads 1 2)
#
# A or B may be a script that sets step_rate's environment (STEP_RATE_WORK,
# STEP_RATE_RECORD, …) and runs it with its arguments: the cost of recording.
set -euo pipefail
cd "$(dirname "$0")/.."
[ $# -ge 2 ] || { echo "usage: bench/ab.sh STEP_RATE_A STEP_RATE_B [THREADS...]" >&2; exit 2; }
a=$1 b=$2
shift 2
if [ $# -ge 1 ]; then threads=("$@"); else threads=(1 2); fi
rounds=${ROUNDS:-8}
repeats=${REPEATS:-5}
steps=${STEPS:-2000}
dir=${AB_DIR:-out/ab}
mkdir -p "$dir"
scene=data/scenes/bench-linear.toml
prep="$dir/prep.h5"
if [ ! -s "$prep" ]; then
    cargo build --release -q -p sim --bins
    target/release/sim run "$scene" -o "$prep" --set collapse.max_time=0.1 --quiet >/dev/null 2>&1 || true
    [ -s "$prep" ] || { echo "ab: could not record the preparation $prep" >&2; exit 1; }
fi
log="$dir/runs.txt"
: >"$log"
for ((round = 0; round < rounds; round++)); do
    for t in "${threads[@]}"; do
        for bin in A B; do
            exe=$a
            [ "$bin" = B ] && exe=$b
            out=$("$exe" "$scene" "$prep" "$steps" "$t" "$repeats")
            rate=$(sed -nE 's/.*median [0-9.]+ s = ([0-9.]+) M.*fastest ([0-9.]+) M.*/\1 \2/p' <<<"$out")
            sum=$(sed -nE 's/^checksum (.*)/\1/p' <<<"$out")
            echo "$bin $t $rate $sum" >>"$log"
        done
    done
done
awk '{ key = $1 " " $2; n[key]++; med[key, n[key]] = $3; if ($4 > best[key]) best[key] = $4; sums[$2, $1] = $5 }
    END {
        for (key in n) {
            m = n[key]; for (i = 1; i <= m; i++) v[i] = med[key, i]
            for (i = 1; i <= m; i++) for (j = i + 1; j <= m; j++) if (v[j] < v[i]) { x = v[i]; v[i] = v[j]; v[j] = x }
            mid = (m % 2) ? v[(m + 1) / 2] : (v[m / 2] + v[m / 2 + 1]) / 2
            split(key, k, " ")
            printf "%s at %s thread(s): median %.2f M particle-steps/s over %d runs, fastest %.2f M\n", k[1], k[2], mid, m, best[key]
        }
        for (key in n) { split(key, k, " "); t[k[2]] = 1 }
        for (th in t) printf "checksums at %s thread(s): %s\n", th, (sums[th, "A"] == sums[th, "B"]) ? "equal" : "differ"
    }' "$log" | sort
