#!/usr/bin/env bash
# Installs what is missing, builds, and runs the test suite with ctest: every test except those
# labelled `slow` (pass --all to include them). Extra arguments go to ctest.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${BUILD_DIR:-$root/build}"
filter=(-LE slow)
if [[ "${1:-}" == "--all" ]]; then
  filter=()
  shift
fi
# Warnings are errors here (CI), not in a user's build.
"$root/deploy/build.sh" -DSAEGT_WERROR=ON -DBUILD_TESTING=ON
jobs="$(nproc 2>/dev/null || echo 2)"
ctest --test-dir "$build_dir" --output-on-failure --parallel "$jobs" "${filter[@]}" "$@"
