#!/usr/bin/env bash
# Installs what is missing (deploy/install-deps.sh), then configures and builds the project in
# Release into BUILD_DIR (default: build/). Every executable lands in BUILD_DIR/bin/.
#
#   deploy/build.sh [cmake options...]      e.g. deploy/build.sh -DSAEGT_BUILD_BENCHMARKS=OFF
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${BUILD_DIR:-$root/build}"
"$root/deploy/install-deps.sh"
jobs="$(nproc 2>/dev/null || echo 2)"
cmake -S "$root" -B "$build_dir" -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
cmake --build "$build_dir" --parallel "$jobs"
