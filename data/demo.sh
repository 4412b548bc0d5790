#!/usr/bin/env bash
# Demo of the main job: prepare a 200-disc column with the study's law,
# remove the walls and follow the collapse to rest, recorded to out/small.h5
# with ParaView sidecars out/small.xdmf and out/small.xdmf2, then draw the
# deposit with its force chains, the energy budget and a movie of the
# collapse (about 20 s on 2 cores once built).
set -euo pipefail
cd "$(dirname "$0")/.."
bash tests/setup.sh
cargo build --release -q -p sim -p analyze --bins
target/release/sim run data/scenes/small.toml -o out/small.h5 "$@"
target/release/analyze snapshot out/small.h5 --contacts -o out/small-deposit.png
target/release/analyze energy out/small.h5 --plot out/small-energy.png > /dev/null
target/release/analyze movie out/small.h5 --every 0.1 --to 6 --contacts -o out/small.gif
echo
echo "Open next:"
echo "  out/small-deposit.png  the deposit at rest, force chains over the grains"
echo "  out/small-energy.png   the energy budget through the run"
echo "  out/small.gif          the collapse, t = 0 to 6, chains drawn"
echo "  out/small.xdmf         the recording in ParaView (Xdmf3 reader; out/small.xdmf2 for the legacy one)"
echo "  python: target/venv/bin/python examples/python/plot_frame.py out/small.h5 --time 1 -o frame.png"
echo "  pvpython examples/paraview/render.py out/small.xdmf -o paraview.png   (a ParaView picture)"
echo "  analyze --help         what else can be read from out/small.h5"
