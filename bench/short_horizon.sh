#!/usr/bin/env bash
# Short-horizon work against precision: the small demo column is prepared
# once, then its collapse is followed for about 0.1 time units from that
# state at time steps m·dt0 (m = 1, 2, 4, 8, 16; dt0 the step the engine
# chooses at 50 steps per contact period: the multiples keep their meaning
# whatever the law's default) and compared with a reference at dt0/8, all runs
# ending at the same time (a multiple of 16·dt0). Prints, per law and m, the
# RMS and largest distance of the discs from the reference (length; the mean
# diameter is 0.6) and the wall time. Over so short a horizon the flow has not
# yet amplified the differences, so the figures measure the integrator.
#
#   bash bench/short_horizon.sh        (under a minute)
set -euo pipefail
cd "$(dirname "$0")/.."
dir=${HORIZON_DIR:-out/short-horizon}
mkdir -p "$dir"
cargo build --release -q -p sim --bins --example divergence
sim=target/release/sim
scene=data/scenes/small.toml
"$sim" run "$scene" -o "$dir/prep.h5" --threads 1 --quiet --set collapse.duration=0.01 >/dev/null 2>&1
for law in wca linear hertz; do
    # The default time step of this law for this column, as the engine prints it.
    dt0=$("$sim" run "$scene" --from "$dir/prep.h5" -o "$dir/probe.h5" --threads 1 --quiet \
        --set "contact.law=\"$law\"" --set integration.steps_per_period=50 --set collapse.duration=1e-9 --set record.enabled=false 2>&1 |
        grep -o 'dt = [0-9.e+-]*' | head -1 | cut -d' ' -f3)
    horizon=$(awk -v d="$dt0" 'BEGIN { n = int(0.1 / (16 * d) + 0.5); if (n < 1) n = 1; printf "%.12e", n * 16 * d }')
    # Stop just short of the horizon: every step size lands on it within round-off.
    duration=$(awk -v h="$horizon" -v d="$dt0" 'BEGIN { printf "%.12e", h - d / 16 }')
    files=()
    for m in 0.125 1 2 4 8 16; do
        dt=$(awk -v m="$m" -v d="$dt0" 'BEGIN { printf "%.12e", m * d }')
        out="$dir/$law-$m"
        if "$sim" run "$scene" --from "$dir/prep.h5" -o "$out.h5" --threads 1 --quiet --set "contact.law=\"$law\"" \
            --set "integration.dt=$dt" --set "collapse.duration=$duration" --set record.collapse.interval=0 \
            --set record.collapse.contacts=false >"$out.txt" 2>&1; then
            [ "$m" = 0.125 ] || files+=("$out.h5")
        else
            echo "$law m = $m: $(grep -o 'numerical failure[^;]*' "$out.txt" | head -1)"
        fi
    done
    echo "== $law: default dt0 = $dt0, horizon $horizon (reference dt0/8)"
    target/release/examples/divergence "$dir/$law-0.125.h5" "${files[@]}" | cut -f1,4,5
    for f in "${files[@]}"; do echo "$(basename "$f" .h5): $(grep 'wall time' "${f%.h5}.txt")"; done
done
