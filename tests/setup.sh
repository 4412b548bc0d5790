#!/usr/bin/env bash
# Installs what a fresh machine lacks, idempotently: the system HDF5 library
# with pkg-config (for the recorder), ParaView with its Python (pvpython, for
# the sidecar test) and a virtual X server (xvfb, for rendering ParaView
# pictures headless), a Python virtual environment with h5py and matplotlib
# (target/venv, for the interoperability test and examples/python), and the
# Rust components the checks use.
set -euo pipefail
cd "$(dirname "$0")/.."

need=()
for pkg in libhdf5-dev pkg-config hdf5-tools paraview python3-paraview python3-venv xvfb xauth; do
  dpkg -s "$pkg" >/dev/null 2>&1 || need+=("$pkg")
done
if [ ${#need[@]} -gt 0 ]; then
  if [ "$(id -u)" -ne 0 ]; then SUDO=sudo; else SUDO=; fi
  echo "setup: installing ${need[*]} (Debian packages)"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${need[@]}" >/dev/null
fi

if ! target/venv/bin/python -c "import h5py, matplotlib" >/dev/null 2>&1; then
  echo "setup: making target/venv with h5py, numpy and matplotlib (PyPI)"
  [ -x target/venv/bin/python ] || python3 -m venv target/venv
  target/venv/bin/pip install -q --disable-pip-version-check h5py numpy matplotlib
fi

for component in rustfmt clippy; do
  if ! rustup component list --installed 2>/dev/null | grep -q "^$component"; then
    rustup component add "$component" >/dev/null 2>&1 || echo "setup: could not add $component"
  fi
done
