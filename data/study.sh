#!/usr/bin/env bash
# The study end to end: runs the study's sweeps (and, with --all, the sweeps
# beyond the study and the convergence runs), then writes a report of each
# into docs/study/<sweep>/. Heavy: hours on 2 cores (see the README); a
# finished run is skipped, so this resumes where it stopped.
#     bash data/study.sh                 # one seed per point of both study sweeps
#     bash data/study.sh --seeds         # all three seeds
#     bash data/study.sh --seeds --all   # everything
set -euo pipefail
cd "$(dirname "$0")/.."
bash tests/setup.sh
cargo build --release -p sim -p analyze
only=(--only seed=1)
sweeps=(study-discs study-rods)
for arg in "$@"; do
    case "$arg" in
        --seeds) only=() ;;
        --all) sweeps+=(beyond convergence) ;;
        *) echo "unknown option $arg (use --seeds, --all)" >&2; exit 2 ;;
    esac
done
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
