#!/usr/bin/env bash
# The project's test command (README): set-up, format and lint checks, and
# the whole test suite (built optimised but quick to link, the test-opt
# profile of Cargo.toml: the verification table runs 10^5-step integrations).
set -euo pipefail
cd "$(dirname "$0")/.."
bash tests/setup.sh
cargo fmt --all -- --check
cargo clippy --workspace --all-targets --profile test-opt -- -D warnings
cargo test --workspace --profile test-opt
bash tests/vector_paths.sh
