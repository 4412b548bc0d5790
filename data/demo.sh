#!/usr/bin/env bash
# Demo of the main job: prepare a 200-disc column with the study's law,
# remove the walls and follow the collapse to rest, recorded to out/small.h5
# with ParaView sidecars out/small.xdmf and out/small.xdmf2 (about 20 s on 2 cores).
set -euo pipefail
cd "$(dirname "$0")/.."
bash tests/setup.sh
cargo run --release -p sim -- run data/scenes/small.toml -o out/small.h5 "$@"
