#!/usr/bin/env bash
# The study end to end: runs the study's sweeps (and, with --all, the sweeps
# beyond the study and the convergence runs), then writes a report of each
# into docs/study/<sweep>/. Heavy: hours on 2 cores (see the README); a
# finished run is skipped, so this resumes where it stopped.
#     bash data/study.sh                 # one seed per point of both study sweeps
#     bash data/study.sh --seeds         # all three seeds
#     bash data/study.sh --seeds --all   # everything
#     bash data/study.sh --check         # does this engine reproduce the committed reports?
# --check reruns, from scratch into out/check/, seed 1 of the disc sweep and
# the two widest rod columns of seed 1 (about 3.5 min on 2 cores), and
# compares every run's H0 and R∞/R0 with docs/study/*/runs.csv to every
# digit (`analyze check`): exit 0 when all are identical, 1 with the list of
# runs that differ and the engine (commit) of each side.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tests/setup.sh
cargo build --release -p sim -p analyze
only=(--only seed=1)
sweeps=(study-discs study-rods)
check=0
for arg in "$@"; do
    case "$arg" in
        --seeds) only=() ;;
        --all) sweeps+=(beyond convergence) ;;
        --check) check=1 ;;
        *) echo "unknown option $arg (use --seeds, --all, --check)" >&2; exit 2 ;;
    esac
done
if [ "$check" = 1 ]; then
    rm -rf out/check
    ./target/release/sim sweep data/sweeps/study-discs.toml -o out/check/study-discs --only seed=1
    for r0 in 71.4 57.3; do
        ./target/release/sim sweep data/sweeps/study-rods.toml -o out/check/study-rods \
            --only seed=1 --only "column.half_width=$r0"
    done
    status=0
    for s in study-discs study-rods; do
        echo "== $s against docs/study/$s/runs.csv"
        ./target/release/analyze check "docs/study/$s/runs.csv" out/check/$s/run-*.h5 || status=1
    done
    exit "$status"
fi
status=0
for s in "${sweeps[@]}"; do
    start=$(date +%s)
    ./target/release/sim sweep "data/sweeps/$s.toml" -o "out/$s" "${only[@]}" || status=$?
    echo "sweep $s: $(( $(date +%s) - start )) s" >&2
    ./target/release/analyze report "out/$s" -o "docs/study/$s"
done
# Every grain shape on one log–log plot: the study's discs and rods, and the
# N_l = 3 rods of the beyond sweep (its runs at μ = 0.5 and the wca law) when run.
shapes=(out/study-discs/run-*.h5 out/study-rods/run-*.h5)
if [ -d out/beyond ]; then
    while read -r file; do
        [ -s "out/beyond/$file.h5" ] && shapes+=("out/beyond/$file.h5")
    done < <(./target/release/sim sweep data/sweeps/beyond.toml -o out/beyond --list |
        awk '/completed/ && /discs_per_grain=3/ && !/friction/ { print $2 }')
fi
./target/release/analyze fit "${shapes[@]}" --plot docs/study/comparison.svg || status=$?
exit "$status"
