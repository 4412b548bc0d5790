#!/usr/bin/env bash
# The project's test command (README): set-up, format and lint checks, and
# the whole test suite (built optimised: the verification table runs 10^5-
# step integrations).
set -euo pipefail
cd "$(dirname "$0")/.."
bash tests/setup.sh
cargo fmt --all -- --check
cargo clippy --workspace --all-targets --release -- -D warnings
cargo test --workspace --release
bash tests/vector_paths.sh
