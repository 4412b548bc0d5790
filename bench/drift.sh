#!/usr/bin/env bash
# Drift of a resting pile over 10^7 steps: the small demo column (200 discs,
# R0 = 5, data/scenes/small.toml) settles between its walls and stays there,
# walls in place, for STEPS steps (10^7) at the law's default time step; a
# frame every time unit. `analyze/examples/resting_drift.rs` then measures,
# from the moment the pile is at rest, how far grains creep, how much
# kinetic energy it keeps, and how the energy budget and the elastic energy
# drift. One thread per law, the laws one after the other (LAWS, default
# "wca linear").
#
#   bash bench/drift.sh     (about 10 minutes per law on one core)
set -euo pipefail
cd "$(dirname "$0")/.."
dir=${DRIFT_DIR:-out/drift}
steps=${STEPS:-10000000}
laws=${LAWS:-wca linear}
mkdir -p "$dir"
cargo build --release -q -p sim --bins
cargo build --release -q -p analyze --example resting_drift
scene=data/scenes/small.toml
for law in $laws; do
    # The default step, as the engine chooses it (a preparation cut short at
    # once prints it), then fixed so that the duration is exactly STEPS steps.
    dt=$({ target/release/sim run "$scene" --set contact.law="$law" --set preparation.max_time=1e-9 \
        --set record.enabled=false --threads 1 --quiet 2>&1 || true; } |
        sed -n 's/^time step chosen: dt = \([^ ]*\) .*/\1/p')
    [ -n "$dt" ] || { echo "no time step printed for $law" >&2; exit 1; }
    duration=$(python3 -c "print(repr($steps * $dt))")
    echo "$law: dt = $dt, $steps steps = $duration time units"
    /usr/bin/time -v target/release/sim run "$scene" -o "$dir/$law.h5" --threads 1 --quiet \
        --set contact.law="$law" --set integration.dt="$dt" \
        --set preparation.duration="$duration" --set preparation.max_time="$(python3 -c "print($duration + 1.0)")" \
        --set record.preparation.interval=1.0 --set collapse.duration=1e-9 \
        > "$dir/$law.log" 2>&1
    grep -E "Elapsed|Maximum resident" "$dir/$law.log"
done
target/release/examples/resting_drift "$dir" $laws
