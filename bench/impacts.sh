#!/usr/bin/env bash
# The oblique-impact benchmark (Chung & Ooi 2011, tests 6–7, with the
# model's linear spring and Coulomb cap): one disc meets the floor at normal
# speed 1 and incidence angles 1°…89°, in sim and in LAMMPS (bench/impact.lmp,
# the same constants, 100 steps per contact), against the model integrated on
# its own. Prints each code's largest deviation from the model and draws the
# three curves (rebound tangential velocity, angular velocity, rebound angle)
# into docs/verification/ (or $IMPACTS_OUT). Needs Debian's `lammps` (`lmp`);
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
csv="$dir/lammps.csv"
echo "angle,v_t,omega,v_n" >"$csv"
for angle in $(seq 1 89); do
    vt=$(awk -v a="$angle" 'BEGIN { printf "%.15g", sin(a * atan2(0, -1) / 180) / cos(a * atan2(0, -1) / 180) }')
    line=$(lmp -log none -screen none -in bench/impact.lmp -var r $r -var rho $rho -var kn $kn -var kt $kn \
        -var beta $beta -var mu $mu -var vt "$vt" -var vn 1.0 -var w0 0.0 -var dt "$dt" -var steps "$steps" \
        -echo none 2>&1 >/dev/null | grep REBOUND || true)
    if [ -z "$line" ]; then
        line=$(lmp -log none -in bench/impact.lmp -var r $r -var rho $rho -var kn $kn -var kt $kn \
            -var beta $beta -var mu $mu -var vt "$vt" -var vn 1.0 -var w0 0.0 -var dt "$dt" -var steps "$steps" |
            grep REBOUND) || { echo "impacts: LAMMPS failed at $angle°" >&2; exit 1; }
    fi
    read -r _ vx wz vy _ m <<<"$line"
    awk -v m="$m" -v want="$mass" 'BEGIN { if ((m - want)^2 > 1e-20) { print "impacts: LAMMPS mass " m ", not the sphere mass " want > "/dev/stderr"; exit 1 } }'
    echo "$angle,$vx,$wz,$vy" >>"$csv"
done
target/release/examples/impacts --lammps "$csv" -o "${IMPACTS_OUT:-docs/verification}"
