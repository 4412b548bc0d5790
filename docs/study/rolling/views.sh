#!/usr/bin/env bash
# The rolling-resistance sweep's runs (sim sweep data/sweeps/rolling.toml)
# in four views, one folder of links each: discs and rods, with the study's
# drag and without drag in the collapse, so that `analyze report` fits and
# draws each μ_r of one shape and one drag as its own group. Only runs that
# exist are linked.
# Usage: bash docs/study/rolling/views.sh [SWEEP_FOLDER] [VIEWS_FOLDER]
#        (default out/rolling and out/rolling-views)
set -euo pipefail
cd "$(dirname "$0")/../../.."
sweep=${1:-out/rolling}
views=${2:-out/rolling-views}
rm -rf "$views"
mkdir -p "$views"
python3 - "$sweep" "$views" <<'PY'
import csv, os, sys
sweep, views = sys.argv[1], sys.argv[2]
for row in csv.DictReader(open(os.path.join(sweep, "index.csv"))):
    shape = "discs" if row["column.discs_per_grain"] == "1" else "rods"
    drag = "no-drag" if row["collapse.drag"] == "0.0" else "drag"
    source = os.path.abspath(os.path.join(sweep, row["file"]))
    if not os.path.exists(source):
        continue
    folder = os.path.join(views, f"{shape}-{drag}")
    os.makedirs(folder, exist_ok=True)
    os.symlink(source, os.path.join(folder, row["file"]))
PY
for v in "$views"/*; do echo "$v: $(ls "$v" | wc -l) runs"; done
