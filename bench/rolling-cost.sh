#!/usr/bin/env bash
# The cost of a whole run with and without rolling resistance, side by side:
# the study's column (data/scenes/study-discs.toml, or study-rods.toml with
# SHAPE=rods) at R0 (14.5 discs, 35.7 rods: a ≈ 1.6), with the study's
# drag, once with EPSD at μ_r = MU_R (0.1) and once without, both at the
# same time on one thread each (a 2-core host), SEEDS (1 2) one after the
# other. Prints each run's wall time (preparation included), simulated
# time to rest and steps, and the ratios EPSD / none. Nothing else should run.
#   bash bench/rolling-cost.sh            SHAPE=rods SEEDS=1 bash bench/rolling-cost.sh
set -euo pipefail
cd "$(dirname "$0")/.."
shape=${SHAPE:-discs}
mu_r=${MU_R:-0.1}
seeds=${SEEDS:-1 2}
case $shape in
  discs) scene=data/scenes/study-discs.toml r0=${R0:-14.5} ;;
  rods) scene=data/scenes/study-rods.toml r0=${R0:-35.7} ;;
  *) echo "SHAPE is discs or rods" >&2; exit 2 ;;
esac
cargo build --release -q -p sim --bins
out=${OUT:-out/rolling-cost}
mkdir -p "$out"
common=(--threads 1 --quiet --set "column.half_width=$r0" --set record.collapse.interval=0.5 --set record.collapse.contacts=false)
for seed in $seeds; do
  none="$out/$shape-none-$seed.h5" epsd="$out/$shape-epsd-$seed.h5"
  target/release/sim run "$scene" -o "$none" "${common[@]}" --set "seed=$seed" > /dev/null &
  target/release/sim run "$scene" -o "$epsd" "${common[@]}" --set "seed=$seed" \
    --set 'contact.rolling.model="epsd"' --set "contact.rolling.friction=$mu_r" > /dev/null &
  wait
done
[ -x target/venv/bin/python ] || bash tests/setup.sh
target/venv/bin/python - "$out" "$shape" $seeds <<'PY'
import h5py, sys
out, shape, seeds = sys.argv[1], sys.argv[2], sys.argv[3:]
print(f"{'run':<24} {'wall [s]':>9} {'rest [T]':>9} {'steps':>9} {'µs/step':>8}")
ratios = []
for seed in seeds:
    row = {}
    for m in ["none", "epsd"]:
        with h5py.File(f"{out}/{shape}-{m}-{seed}.h5", "r") as f:
            wall = float(f["run"].attrs["wall_seconds"])
            steps = int(f["observables/contact_count/step"][-1])
            rest = float(f["observables/contact_count/time"][-1])
        row[m] = (wall, rest, steps)
        print(f"{shape}-{m}-{seed:<12} {wall:9.1f} {rest:9.1f} {steps:9d} {1e6 * wall / steps:8.2f}")
    (w0, t0, s0), (w1, t1, s1) = row["none"], row["epsd"]
    ratios.append((w1 / w0, t1 / t0, s1 / s0, (w1 / s1) / (w0 / s0)))
for k, (w, t, n, c) in enumerate(ratios):
    print(f"seed {seeds[k]}: EPSD / none: wall {w:.2f}, time to rest {t:.2f}, steps {n:.2f}, cost per step {c:.2f}")
PY
