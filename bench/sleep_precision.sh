#!/usr/bin/env bash
# Sleeping grains, work against precision (as bench/work_precision.sh for
# the time step): for each contact law (wca, linear), two columns (a ≈ 0.5
# and a ≈ 3, 500 discs of the study's scene) and three seeds, one packing is
# prepared (without sleep), and its collapse is run to rest from that same
# packing without sleep (the reference), with a step 0.1 % longer (the
# chaos twin: two runs that far apart drift apart by the chaos floor) and
# with sleep at each setting of SP_VARIANTS. Each run is one thread; two
# run at a time. The table (runout R∞/R0, front, H∞ against the reference
# beside the chaos floor; energy closure; time to rest; wall time) is
# written to DIR/table.md and printed.
#
#   bash bench/sleep_precision.sh     (about an hour on 2 cores)
#
# Settings (environment): SP_DIR (out/sleep-precision), SP_SEEDS ("1 2 3"),
# SP_GRAINS (500), SP_COLUMNS ("a0.5:13.2 a3:5.4", name:R0), SP_LAWS
# ("wca linear"), SP_JOBS (2), SP_VARIANTS (name=speed/angular_speed/window/wake_force,
# space-separated; default below).
set -uo pipefail
cd "$(dirname "$0")/.."
dir=${SP_DIR:-out/sleep-precision}
read -r -a seeds <<<"${SP_SEEDS:-1 2 3}"
read -r -a columns <<<"${SP_COLUMNS:-a0.5:13.2 a3:5.4}"
read -r -a laws <<<"${SP_LAWS:-wca linear}"
read -r -a variants <<<"${SP_VARIANTS:-s1e-2=1e-2/1e-2/0.5/0.1 s1e-3=1e-3/1e-3/0.5/0.1 s1e-4=1e-4/1e-4/0.5/0.02}"
grains=${SP_GRAINS:-500}
jobs=${SP_JOBS:-2}
scene=data/scenes/study-discs.toml
mkdir -p "$dir/runs"
cargo build --release -q -p sim -p analyze --bins || exit 1
[ -x target/venv/bin/python ] || bash tests/setup.sh
sim=$PWD/target/release/sim
analyze=$PWD/target/release/analyze

# One collapse: LAW, COLUMN, R0, SEED, VARIANT (off, twin or a sleep
# setting name=speed/angular/window/wake). Writes runs/NAME.log and
# runs/NAME.summary.csv, then deletes the recording.
run_one() {
    local law=$1 column=$2 r0=$3 seed=$4 variant=$5
    local name="$law-$column-$seed-${variant%%=*}" out="$dir/runs/$law-$column-$seed-${variant%%=*}"
    [ -s "$out.summary.csv" ] && return 0
    local prep="$dir/prep-$law-$column-$seed"
    local sets=(--set "contact.law=\"$law\"" --set "column.grains=$grains" --set "column.half_width=$r0"
        --set "seed=$seed" --set record.collapse.contacts=false --set record.collapse.interval=1.0
        --set collapse.max_time=400 --from "$prep.h5")
    case $variant in
        off) ;;
        twin)
            local dt
            dt=$(grep -o 'dt = [0-9.e+-]*' "$prep.log" | head -1 | cut -d' ' -f3)
            sets+=(--set "integration.dt=$(awk -v d="$dt" 'BEGIN { printf "%.9e", 1.001 * d }')")
            ;;
        *)
            IFS=/ read -r speed spin window wake <<<"${variant#*=}"
            sets+=(--set integration.sleep.enabled=true --set "integration.sleep.speed=$speed"
                --set "integration.sleep.angular_speed=$spin" --set "integration.sleep.window=$window"
                --set "integration.sleep.wake_force=$wake")
            ;;
    esac
    "$sim" run "$scene" "${sets[@]}" -o "$out.h5" --threads 1 --quiet >"$out.log" 2>&1
    local code=$?
    if [ "$code" = 0 ]; then
        "$analyze" summary "$out.h5" --csv "$out.summary.csv" >/dev/null 2>&1 || code=99
    fi
    rm -f "$out.h5" "$out.xdmf" "$out.xdmf2"
    echo "$name: exit $code, $(awk '/^wall time/ { print $3 }' "$out.log") s"
}
export -f run_one
export dir grains scene sim analyze

jobfile="$dir/jobs.txt"
: >"$jobfile"
for law in "${laws[@]}"; do
    for column in "${columns[@]}"; do
        name=${column%%:*} r0=${column#*:}
        for seed in "${seeds[@]}"; do
            prep="$dir/prep-$law-$name-$seed"
            if [ ! -s "$prep.h5" ]; then
                "$sim" run "$scene" --set "contact.law=\"$law\"" --set "column.grains=$grains" \
                    --set "column.half_width=$r0" --set "seed=$seed" --set collapse.duration=1e-9 \
                    -o "$prep.h5" --threads 1 --quiet >"$prep.log" 2>&1 || {
                    echo "preparation $prep failed: see $prep.log"
                    exit 1
                }
            fi
            for v in off twin "${variants[@]}"; do
                echo "$law $name $r0 $seed $v" >>"$jobfile"
            done
        done
    done
done
xargs -P "$jobs" -L 1 bash -c 'run_one "$@"' _ <"$jobfile"

target/venv/bin/python - "$dir" "${variants[@]}" <<'PY'
import csv, glob, math, os, re, statistics as st, sys
d, variants = sys.argv[1], [v.split("=")[0] for v in sys.argv[2:]]
runs = {}
for f in glob.glob(f"{d}/runs/*.summary.csv"):
    law, column, seed, variant = os.path.basename(f)[: -len(".summary.csv")].split("-", 3)
    with open(f) as fh:
        row = next(csv.DictReader(fh))
    log = f[: -len(".summary.csv")] + ".log"
    wall = float(re.search(r"^wall time\s+([0-9.]+)", open(log).read(), re.M).group(1))
    row["wall"] = wall
    runs[(law, column, seed, variant)] = row
quantities = [("R∞/R0", "R_inf/R0"), ("front/R0", "front/R0"), ("H∞/R0", "H_inf/R0")]
lines = ["| law | column | run | " + " | ".join(f"{q}: mean \\|Δ\\| (bias ± s.e.)" for q, _ in quantities)
         + " | largest closure | time to rest (mean) | wall time (sum) | ratio to off |",
         "|" + "---|" * (len(quantities) + 7)]
for law in sorted({k[0] for k in runs}):
    for column in sorted({k[1] for k in runs if k[0] == law}):
        seeds = sorted({k[2] for k in runs if k[:2] == (law, column)})
        off_wall = sum(runs[(law, column, s, "off")]["wall"] for s in seeds if (law, column, s, "off") in runs)
        for v in ["off", "twin"] + variants:
            cells = []
            rows = [(runs.get((law, column, s, "off")), runs.get((law, column, s, v))) for s in seeds]
            rows = [(a, b) for a, b in rows if a and b]
            if not rows:
                continue
            for _, col in quantities:
                rel = [float(b[col]) / float(a[col]) - 1 for a, b in rows]
                mean_abs = st.mean(abs(x) for x in rel)
                bias = st.mean(rel)
                se = st.stdev(rel) / math.sqrt(len(rel)) if len(rel) > 1 else float("nan")
                cells.append(f"{100 * mean_abs:.1f} % ({100 * bias:+.1f} ± {100 * se:.1f} %)")
            closure = max(abs(float(b["energy_closure"])) for _, b in rows)
            rest = st.mean(float(b["rest_time [T]"]) for _, b in rows)
            wall = sum(b["wall"] for _, b in rows)
            lines.append(f"| {law} | {column} | {v} | " + " | ".join(cells)
                         + f" | {100 * closure:.2f} % | {rest:.1f} | {wall:.0f} s | {wall / off_wall:.2f} |")
text = "\n".join(lines)
open(f"{d}/table.md", "w").write(text + "\n")
print(text)
PY
