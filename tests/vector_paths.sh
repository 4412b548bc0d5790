#!/usr/bin/env bash
# The golden trajectories (tests/tests/golden.rs) on every vector path this
# machine has besides the native build's, which the suite itself runs: a
# build for AVX2 without AVX-512 (target-cpu=x86-64-v3) where the processor
# has AVX-512, and a plain x86-64 build (SSE2 only: the scalar path)
# wherever it runs. Each build has its own target folder under
# target/paths/. The pinned checksums are the same for every path.
set -euo pipefail
cd "$(dirname "$0")/.."
[ "$(uname -m)" = x86_64 ] || { echo "vector paths: not an x86_64 host, only the native build is checked"; exit 0; }
flags=$(grep -m1 '^flags' /proc/cpuinfo || true)
paths=(scalar:x86-64)
case " $flags " in *" avx512f "*) paths=(avx2:x86-64-v3 "${paths[@]}") ;; esac
for entry in "${paths[@]}"; do
    path=${entry%%:*} cpu=${entry#*:}
    echo "vector paths: golden trajectories on the $path path (target-cpu=$cpu)"
    out=$(RUSTFLAGS="-C target-cpu=$cpu" CARGO_TARGET_DIR="target/paths/$path" \
        cargo test --profile test-opt -p column-tests --test golden -- --nocapture 2>&1) || { echo "$out"; exit 1; }
    # The build must really be on that path (the test prints it per case).
    if ! grep -q "($path):" <<<"$out" || grep -E "^(discs|rods)" <<<"$out" | grep -vq "($path):"; then
        echo "$out"
        echo "vector paths: the $cpu build did not run the $path path" >&2
        exit 1
    fi
    grep -E "^test result" <<<"$out"
done
