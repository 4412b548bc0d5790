#!/usr/bin/env bash
# The rod sweep's tables and report from its runs (sim sweep
# data/sweeps/thesis-rods.toml -o out/thesis-rods): the summary of every
# completed run, the geometry against the study's Table 4.1, mean ± sd over
# seeds with the power-law fits, analyze fit in the study's and the excess
# forms, and analyze report (figures, runs.csv, fits.csv, report.md).
# Usage: bash docs/study/thesis/rods.sh [SWEEP_FOLDER]  (default out/thesis-rods)
set -euo pipefail
cd "$(dirname "$0")/../../.."
analyze=target/release/analyze
out=${1:-out/thesis-rods}
doc=docs/study/thesis/rods
mkdir -p "$doc"
cp "$out/index.csv" "$doc/index.csv"
completed=()
for f in "$out"/run-*.h5; do
  if "$analyze" summary "$f" > /dev/null 2>&1; then completed+=("$f"); else echo "left out: $f" >&2; fi
done
"$analyze" summary "${completed[@]}" --csv "$doc/summary.csv" > /dev/null
python3 docs/study/thesis/geometry.py "$doc/index.csv" "$doc/summary.csv" --rods > "$doc/geometry.md"
python3 docs/study/thesis/tables.py "$doc/index.csv" "$doc/summary.csv" --label "rods, diameter 0.79" --fit > "$doc/tables.md"
for runout in centre front excess; do
  echo "## --runout $runout"
  "$analyze" fit "$doc/summary.csv" --runout "$runout" --two-regime
done > "$doc/fits.txt"
"$analyze" report "$out" -o "$doc" > /dev/null
echo "rods: ${#completed[@]} runs; $doc/{summary.csv,geometry.md,tables.md,fits.txt,report.md}"
