#!/usr/bin/env bash
# The sanitizer job (CI runs it after deploy/test.sh): the project built with clang under
# AddressSanitizer and UBSan (`cmake --preset fuzz`, which also instruments every file for
# libFuzzer) into build-fuzz/, then
#   1. the unit and scenario tests (ctest labels unit and scenario) under the sanitizers;
#   2. each libFuzzer target, a fixed run (seed 1, about 60 s) or FUZZ_SECONDS, from its seed corpus in
#      tests/fuzz/corpus/<target>/ (new inputs go to a scratch directory, not the checkout).
# Any sanitizer report, fuzzer crash or input slower than 10 s fails the job; the input is left
# in build-fuzz/.
# Leak reports from third-party caches are suppressed in tests/sanitizers/lsan.supp.
#
#   deploy/sanitize.sh                 everything
#   FUZZ_SECONDS=600 deploy/sanitize.sh
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="$root/build-fuzz"
seconds="${FUZZ_SECONDS:-}"
"$root/deploy/install-deps.sh"
jobs="$(nproc 2>/dev/null || echo 2)"
(cd "$root" && cmake --preset fuzz -DBUILD_TESTING=ON -DSAEGT_WERROR=ON >/dev/null)
cmake --build "$build_dir" --parallel "$jobs"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:${ASAN_OPTIONS:-}"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:${UBSAN_OPTIONS:-}"
export LSAN_OPTIONS="suppressions=$root/tests/sanitizers/lsan.supp:print_suppressions=0"
ctest --test-dir "$build_dir" --output-on-failure --parallel "$jobs" -L "unit|scenario"
scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT
# A fixed seed and a fixed number of runs per target (about 60 s each on the 2-core machine):
# the same inputs on every run, so a finding reproduces, and a green job means these runs are
# clean. FUZZ_SECONDS > 0 runs that long instead, with random seeds (the long runs).
declare -A runs=([mcap]=300000 [certificate]=2000000 [region_delta]=300000 [scenario]=4000 [replay]=600000
  [profile]=60000)
for target in mcap certificate region_delta scenario replay profile; do
  mkdir -p "$scratch/$target"
  # fuzz_certificate: Fast CDR sizes a sequence before reading it (docs/reliability.md); the
  # bad_alloc that from_cdr refuses is the expected answer to a huge forged length.
  extra=""
  [[ "$target" == certificate || "$target" == region_delta ]] && extra="allocator_may_return_null=1:"
  if [[ -n "$seconds" ]]; then
    budget=(-max_total_time="$seconds")
  else
    budget=(-seed=1 -runs="${runs[$target]}" -max_total_time=300)
  fi
  echo "sanitize: fuzz_$target ${budget[*]}"
  (cd "$build_dir" && ASAN_OPTIONS="${extra}${ASAN_OPTIONS}" "bin/fuzz_$target" \
    "${budget[@]}" -timeout=10 -print_final_stats=1 "$scratch/$target" \
    "$root/tests/fuzz/corpus/$target")
done
echo "sanitize: unit and scenario tests and every fuzzer, no finding"
