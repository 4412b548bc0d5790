#!/usr/bin/env bash
# The established peer, side by side: the 2000-disc `linear` column of
# bench/peer-linear.toml run by `sim` and by LAMMPS (bench/peer-linear.lmp)
# from the same placed discs, with the same parameters, time step and step
# counts, one thread against one rank and two threads against two ranks.
#
#   bash bench/peer.sh [SEEDS...]        (default: seeds 1 2 3; ~2 min per seed)
#
# Prints, per seed and overall: particle-steps per second of each code and
# their ratio, and the agreement of H0, of the runout at collapse time
# T_FIXED (5 by default: steadier than the final value) and of the final
# R∞/R0. Needs Debian's `lammps` (binary `lmp`, GRANULAR package) and
# `mpirun`; installs them when missing (as root). Work files go to
# out/peer (or $PEER_DIR).
set -euo pipefail
cd "$(dirname "$0")/.."
seeds=("$@")
[ ${#seeds[@]} -eq 0 ] && seeds=(1 2 3)
dir=${PEER_DIR:-out/peer}
t_fixed=${T_FIXED:-5}
scene=bench/peer-linear.toml
mkdir -p "$dir"

if ! command -v lmp >/dev/null || ! command -v mpirun >/dev/null; then
    echo "installing Debian's lammps (lmp, mpirun)" >&2
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq lammps >/dev/null
fi
cargo build --release -q -p sim -p analyze --bins --example lammps_data
sim=target/release/sim
analyze=target/release/analyze

# The constants LAMMPS needs, as written in the scene.
value() { # value KEY: the number set for KEY in the scene file
    awk -v k="$1" -F' *= *' '$1 == k { print $2; exit }' "$scene"
}
kn=$(value normal_stiffness)
kt=$(value tangential_stiffness)
beta=$(value normal_damping)
mu=$(value friction)
alpha=$(value drag)
dt=$(value dt)
r0=$(value half_width)
skin=$(value skin)
for v in "$kn" "$kt" "$beta" "$mu" "$alpha" "$dt" "$r0" "$skin"; do
    if [ -z "$v" ]; then
        echo "error: $scene must set normal_stiffness, tangential_stiffness, normal_damping, friction, drag, dt, skin and half_width" >&2
        exit 1
    fi
done
every=$(awk -v dt="$dt" 'BEGIN { printf "%d", 1.0 / dt + 0.5 }')
fixed_step=$(awk -v dt="$dt" -v t="$t_fixed" 'BEGIN { printf "%d", t / dt + 0.5 }')

# field LINE-PATTERN COLUMN FILE: a column of the first line matching
field() { awk -v p="$1" -v c="$2" '$0 ~ p { print $c; exit }' "$3"; }
# lammps_seconds LOG: total loop time of the runs in a LAMMPS log
lammps_seconds() { awk '/^Loop time of/ { s += $4 } END { print s }' "$1"; }
# thermo_at LOG STEP COLUMN: a thermo column at STEP of the second run (collapse), or of the first
thermo_at() {
    awk -v st="$2" -v c="$3" '/^ *Step/ { run++ } run > 0 && $1 == st && NF >= 5 { v[run] = $c }
        END { print (v[2] != "" ? v[2] : v[1]) }' "$1"
}

printf '%s\n' "seed threads | sim M p-s/s | LAMMPS M p-s/s | ratio | H0 sim LAMMPS | R(t=$t_fixed)/R0 sim LAMMPS | R_inf/R0 sim LAMMPS" >"$dir/table.txt"
for seed in "${seeds[@]}"; do
    for threads in 1 2; do
        run="$dir/sim-$seed-$threads"
        "$sim" run "$scene" --set seed="$seed" --threads "$threads" --quiet -o "$run.h5" >"$run.txt"
        prep=$(field '^prepared' 5 "$run.txt" | tr -d '(')
        collapse=$(field '^collapsed' 5 "$run.txt" | tr -d '(')
        steps=$(field '^steps' 2 "$run.txt")
        seconds=$(field '^wall time' 3 "$run.txt")
        h0=$(field '^H0' 2 "$run.txt")
        rinf=$(field '^R∞/R0' 2 "$run.txt")
        "$analyze" summary "$run.h5" --at "$t_fixed" --csv "$run.csv" >/dev/null
        r_fixed=$(awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "R_inf/R0") c = i } NR == 2 { print $c }' "$run.csv")
        data="$dir/discs-$seed.data"
        target/release/examples/lammps_data "$run.h5" "$data"
        log="$dir/lammps-$seed-$threads.log"
        mpirun --allow-run-as-root --oversubscribe -np "$threads" lmp -in bench/peer-linear.lmp -log "$log" -screen none \
            -var data "$data" -var kn "$kn" -var kt "$kt" -var beta "$beta" -var mu "$mu" -var alpha "$alpha" \
            -var r0 "$r0" -var skin "$skin" -var dt "$dt" -var prep "$prep" -var collapse "$collapse" -var every "$every" \
            -var restart "$dir/lammps-$seed-$threads.restart" >/dev/null
        l_seconds=$(lammps_seconds "$log")
        l_h0=$(awk -v st="$prep" '/^ *Step/ { run++ } run == 1 && $1 == st { print $3 }' "$log")
        l_fixed=$(thermo_at "$log" "$fixed_step" 4)
        l_final=$(awk '/^ *Step/ { run++ } run == 2 && $1 ~ /^[0-9]+$/ && NF >= 5 { v = $4 } END { print v }' "$log")
        awk -v seed="$seed" -v th="$threads" -v n=2000 -v steps="$steps" -v s="$seconds" -v ls="$l_seconds" \
            -v h0="$h0" -v lh0="$l_h0" -v rf="$r_fixed" -v lrf="$l_fixed" -v ri="$rinf" -v lri="$l_final" -v r0="$r0" \
            'BEGIN { a = n * steps / s / 1e6; b = n * steps / ls / 1e6;
                     printf "%s %s | %.2f | %.2f | %.2f | %.3f %.3f | %.3f %.3f | %.3f %.3f\n",
                       seed, th, a, b, a / b, h0, lh0, rf, lrf / r0, ri, lri / r0 }' >>"$dir/table.txt"
    done
done
cat "$dir/table.txt"
for threads in 1 2; do
    awk -F'|' -v t="$threads" 'NR > 1 { split($1, k, " "); if (k[2] == t) print $4 + 0 }' "$dir/table.txt" | sort -g |
        awk -v t="$threads" '{ v[NR] = $1 } END { m = (NR % 2 ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2);
            printf "median ratio sim/LAMMPS at %s thread(s) against %s rank(s): %.2f (%d seeds)\n", t, t, m, NR }'
done
