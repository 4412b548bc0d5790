#!/usr/bin/env bash
# The rolling-resistance study's report from its runs (sim sweep
# data/sweeps/rolling.toml -o out/rolling): the four views (views.sh), an
# `analyze report` of each (figures, runs.csv, fits.csv, report.md; the
# drag-free views with --runout front), the
# drag-free runs measured at t = 30 too (is the front still moving?), and
# tables.md (tables.py). Runs that are missing or incomplete are left out
# (each view's report lists them).
# Usage: bash docs/study/rolling/report.sh [SWEEP_FOLDER]  (default out/rolling)
set -euo pipefail
cd "$(dirname "$0")/../../.."
analyze=target/release/analyze
sweep=${1:-out/rolling}
views=out/rolling-views
doc=docs/study/rolling
bash "$doc/views.sh" "$sweep" "$views"
for v in "$views"/*; do
  name=$(basename "$v")
  # Drag-free runs never rest and throw lone grains tens of R0 out: their
  # reports fit and draw the robust front instead of the farthest grain.
  runout=farthest
  [[ $name == *no-drag ]] && runout=front
  # A view whose runs are all still to run (a sweep under way) has no report yet.
  "$analyze" report "$v" -o "$doc/$name" --runout "$runout" > /dev/null || { echo "rolling: no report of $name yet" >&2; continue; }
  if [[ $name == *no-drag ]]; then
    done=()
    for f in "$v"/*.h5; do "$analyze" summary "$f" > /dev/null 2>&1 && done+=("$f"); done
    [ ${#done[@]} -eq 0 ] || "$analyze" summary "${done[@]}" --at 30 --csv "$doc/$name/summary-at-30.csv" > /dev/null
  fi
done
# h5py and numpy: the venv of tests/setup.sh.
[ -x target/venv/bin/python ] || bash tests/setup.sh
target/venv/bin/python "$doc/tables.py" "$sweep" "$doc" > "$doc/tables.md"
echo "rolling: $doc/{discs,rods}-{drag,no-drag}/report.md and $doc/tables.md"
