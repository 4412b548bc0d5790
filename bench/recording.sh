#!/usr/bin/env bash
# What recording costs the benchmark's 2000-disc `linear` collapse: 11 700
# steps (10 time units, 100 frames at the default cadence) from the same
# recorded preparation, run by `step_rate` in four ways, one after the other
# in each round (each round starting one way further on), ROUNDS times (6)
# at each thread count:
#
#   off       no recording
#   work      the dissipated energy summed every step (recording turns it on)
#   frames    work, and a frame with its contacts built every 117 steps, not written
#   recorded  the recorder at the scene's cadence: frames written to a new
#             file by the writer thread, the file created and closed
#
# Each run is the median of REPEATS (3) repeats. Reports per thread count and
# way the median run time and its ratio to `off` in the same round (the
# median of those ratios): a neighbouring tenant slows this machine by up to
# half within minutes, and a ratio within one round cancels most of that.
# Also reported: the fastest repeat of each way over all rounds and its
# ratio to the fastest `off` (the tenant only ever slows a run down, so the
# fastest repeats are the least disturbed).
# Target (issue 4): recorded/off at most 1.10.
#
#   bash bench/recording.sh [THREADS…]           (default threads 1 2)
#   RECORDING_SET="record.compression=0" bash bench/recording.sh    (scene overrides)
#   STEP_RATE=/tmp/step_rate bash bench/recording.sh     (another build of step_rate)
#   STEPS=131148 REPEATS=1 bash bench/recording.sh 1     (the whole collapse to rest:
#                                   111.6 time units, 1116 frames, about 9 s a run)
set -euo pipefail
cd "$(dirname "$0")/.."
if [ $# -ge 1 ]; then threads=("$@"); else threads=(1 2); fi
rounds=${ROUNDS:-6}
repeats=${REPEATS:-3}
steps=${STEPS:-11700}
dir=${RECORDING_DIR:-out/recording-bench}
mkdir -p "$dir"
scene=data/scenes/bench-linear.toml
cargo build --release -q -p sim --bins --example step_rate
exe=${STEP_RATE:-target/release/examples/step_rate}
prep="$dir/prep.h5"
if [ ! -s "$prep" ]; then
    target/release/sim run "$scene" -o "$prep" --set collapse.max_time=0.1 --quiet >/dev/null 2>&1 || true
    [ -s "$prep" ] || { echo "recording: could not record the preparation $prep" >&2; exit 1; }
fi
read -r -a sets <<<"${RECORDING_SET:-}"
run() { # WAY THREADS -> "median fastest" seconds
    local env=()
    case $1 in
        work) env=(STEP_RATE_WORK=on) ;;
        frames) env=(STEP_RATE_WORK=on STEP_RATE_FRAME_EVERY=117) ;;
        recorded) env=(STEP_RATE_RECORD="$dir/recorded.h5") ;;
    esac
    env "${env[@]}" "$exe" "$scene" "$prep" "$steps" "$2" "$repeats" "${sets[@]}" |
        sed -nE 's/.*median ([0-9.]+) s = .*runs ([0-9.]+)\.\..*/\1 \2/p'
}
log="$dir/runs.txt"
: >"$log"
ways=(off work frames recorded)
for ((round = 0; round < rounds; round++)); do
    for t in "${threads[@]}"; do
        # Each round starts one way further on, so that no way always runs
        # first (or always right after a file was written).
        for ((i = 0; i < 4; i++)); do
            way=${ways[(round + i) % 4]}
            echo "$round $t $way $(run "$way" "$t")" >>"$log"
        done
    done
done
awk '{ s[$1, $2, $3] = $4; ways[$3] = 1; th[$2] = 1; n = ($1 + 1 > n) ? $1 + 1 : n
        if (!(($2, $3) in f) || $5 < f[$2, $3]) f[$2, $3] = $5 }
    function median(v, m,    i, j, x) {
        for (i = 1; i <= m; i++) for (j = i + 1; j <= m; j++) if (v[j] < v[i]) { x = v[i]; v[i] = v[j]; v[j] = x }
        return (m % 2) ? v[(m + 1) / 2] : (v[m / 2] + v[m / 2 + 1]) / 2
    }
    END {
        split("off work frames recorded", order, " ")
        for (t in th) for (w = 1; w <= 4; w++) {
            way = order[w]; delete a; delete r
            for (k = 0; k < n; k++) { a[k + 1] = s[k, t, way]; r[k + 1] = s[k, t, way] / s[k, t, "off"] }
            printf "%s thread(s), %-8s median %.3f s, ratio to off %.3f (%d rounds); fastest repeat %.3f s, ratio %.3f\n",
                t, way, median(a, n), median(r, n), n, f[t, way], f[t, way] / f[t, "off"]
        }
    }' "$log" | sort -s -k1,1n
