#!/usr/bin/env bash
# The impact benchmark of Chung & Ooi (2011) in sim and in LAMMPS
# (bench/impact.lmp, bench/impact-pair.lmp, the same constants): normal
# impacts at speed 1 of a disc on the floor and of equal and unequal discs,
# with the linear (`hooke`) and Hertz laws, 200 steps per contact, against
# the closed forms (duration, largest overlap, restitution); and a disc's
# oblique impacts (tests 6–7, the model's linear spring and Coulomb cap) at
# normal speed 1 and incidence 1°…89°, 100 steps per contact, against the
# model integrated on its own. Prints the normal impacts' table and each
# code's largest deviation from the model, and draws the three oblique
# curves (rebound tangential velocity, angular velocity, rebound angle) into
# docs/verification/ (or $IMPACTS_OUT). Needs Debian's `lammps` (`lmp`);
# installs it when missing (as root). Work files go to out/impacts.
#
#   bash bench/impacts.sh            (about a minute)
set -euo pipefail
cd "$(dirname "$0")/.."
dir=out/impacts
mkdir -p "$dir"
if ! command -v lmp >/dev/null; then
    echo "installing Debian's lammps (lmp)" >&2
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq lammps >/dev/null
fi
cargo build --release -q -p analyze --example impacts
# The constants of analyze/examples/impacts.rs.
r=0.3 rho=8.0 kn=5714.644 mu=0.3 beta=0.0
read -r mass dt steps < <(awk -v r=$r -v rho=$rho -v k=$kn 'BEGIN {
    pi = atan2(0, -1); m = 4 / 3 * pi * r^3 * rho; tc = pi * sqrt(m / k); dt = tc / 100
    printf "%.15g %.15g %d\n", m, dt, int((tc + 3e-3) / dt) + 50 }')
# Normal impacts, every step in the log: a disc on the floor (bench/impact.lmp, `fix wall/gran`) and two
# discs head on, equal (r, r) and unequal (r, 0.2) (bench/impact-pair.lmp, `pair granular`), at speed 1.
normal="$dir/lammps-normal.csv"
echo "case,law,duration,largest_overlap,restitution" >"$normal"
for case in floor equal unequal; do
    r2=$r; [ $case = unequal ] && r2=0.2
    for law in hooke hertz; do
        # m* and R* of the contact; sim's hertz stiffness k_h = κ_n/√σ (σ = 0.1), LAMMPS's Hertz force
        # kn·√R*·δ^(3/2); the step t_c/200 of the closed form's duration.
        read -r k dt_n steps_n < <(awk -v law=$law -v c=$case -v r1=$r -v r2=$r2 -v rho=$rho -v kn=$kn 'BEGIN {
            pi = atan2(0, -1); m1 = 4 / 3 * pi * r1^3 * rho; m2 = 4 / 3 * pi * r2^3 * rho
            if (c == "floor") { m = m1; R = r1 } else { m = m1 * m2 / (m1 + m2); R = r1 * r2 / (r1 + r2) }
            if (law == "hooke") { k = kn; tc = pi * sqrt(m / kn) }
            else { kh = kn / sqrt(0.1); k = kh / sqrt(R); tc = 2.9432 * (5 * m / (4 * kh))^0.4 }
            printf "%.15g %.15g %d\n", k, tc / 200, int((tc + 3e-3) / (tc / 200)) + 50 }')
        log="$dir/normal-$case-$law.log"
        if [ $case = floor ]; then
            lmp -screen none -log "$log" -in bench/impact.lmp -var model $law -var r $r -var rho $rho \
                -var kn "$k" -var kt $kn -var beta 0.0 -var mu 0.0 -var vt 0.0 -var vn 1.0 -var w0 0.0 \
                -var dt "$dt_n" -var steps "$steps_n" -var every 1 >/dev/null
            # Columns: step v_x v_y ω y.
            gap='r1 - $5' rel='$3'
        else
            lmp -screen none -log "$log" -in bench/impact-pair.lmp -var model $law -var r1 $r -var r2 $r2 \
                -var rho $rho -var kn "$k" -var v0 1.0 -var dt "$dt_n" -var steps "$steps_n" >/dev/null
            # Columns: step x1 x2 v1 v2.
            gap='r1 + r2 - ($3 - $2)' rel='$5 - $4'
        fi
        awk -v r1=$r -v r2=$r2 -v dt="$dt_n" -v c=$case -v law=$law "
            /^ *Step/ { on = 1; next }
            /^Loop time/ { on = 0 }
            on && NF == 5 { d = $gap; if (d > 0) { n++; if (d > deepest) deepest = d }; e = $rel }
            END { printf \"%s,%s,%.15g,%.15g,%.15g\\n\", c, (law == \"hooke\" ? \"linear\" : law), n * dt, deepest, e }" \
            "$log" >>"$normal"
    done
done

csv="$dir/lammps.csv"
echo "angle,v_t,omega,v_n" >"$csv"
for angle in $(seq 1 89); do
    vt=$(awk -v a="$angle" 'BEGIN { printf "%.15g", sin(a * atan2(0, -1) / 180) / cos(a * atan2(0, -1) / 180) }')
    line=$(lmp -log none -in bench/impact.lmp -var model hooke -var every 1000000 -var r $r -var rho $rho \
        -var kn $kn -var kt $kn -var beta $beta -var mu $mu -var vt "$vt" -var vn 1.0 -var w0 0.0 -var dt "$dt" \
        -var steps "$steps" | grep REBOUND) || { echo "impacts: LAMMPS failed at $angle°" >&2; exit 1; }
    read -r _ vx wz vy _ m <<<"$line"
    awk -v m="$m" -v want="$mass" 'BEGIN { if ((m - want)^2 > 1e-20) { print "impacts: LAMMPS mass " m ", not the sphere mass " want > "/dev/stderr"; exit 1 } }'
    echo "$angle,$vx,$wz,$vy" >>"$csv"
done
target/release/examples/impacts --lammps "$csv" --lammps-normal "$normal" -o "${IMPACTS_OUT:-docs/verification}"
