#!/usr/bin/env bash
# ThreadSanitizer on the DDS services (not in CI: the build, about 10 minutes, and the tests
# under TSan, about 17, do not fit in the 45-minute CI budget next to its two jobs' 21).
# Builds the services and the DDS integration tests with `cmake --preset tsan` into
# build-tsan/, then runs the DDS tests named below, each process under TSan (the test binary
# starts the TSan-built services). Every TSan report a process writes lands in a log file; the
# job fails on any, and on any failed test. Suppressed: Fast DDS 2.9.1's own mutex and
# lock-order reports in code that is not instrumented (tests/sanitizers/tsan.supp); data races
# are never suppressed.
#
#   deploy/tsan.sh                     the default selection below
#   deploy/tsan.sh 'Dds.Some*:Dds.Other'   a gtest filter of your own
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="$root/build-tsan"
filter="${1:-Dds.MissionOverDdsEqualsInProcess:Dds.RoverEscortOverDdsEqualsInProcess:Dds.LateJoinerGetsTheCurrentCertificate:Dds.RoverRejectsMalformedCertificatesAndKeepsRunning:Dds.ForgedCertificatesChangeNothing:Dds.RoverHoldsWhenTheScoutIsKilledAndResumesWhenItRestarts:Dds.ScoutKilledMidExplorationRejoinsWithTheSameDecisions:Dds.SecureMissionEqualsInsecureMission:Dds.OnlyTheScoutsIdentityMayCertify:Dds.ScoutFrozenForFiveSecondsRoverHoldsThenDrivesOn:Dds.SimulatorKilledAgentsStopSafely:Dds.RoverKilledWhileDrivingRestartsFromItsPoseAndReachesTheGoal:Dds.LaunchStopsEverythingOnSigint:Dds.RoverStopsSafelyOnAnInternalError:Dds.ReceiversBoundWhatTheyBuffer}"
"$root/deploy/install-deps.sh"
jobs="$(nproc 2>/dev/null || echo 2)"
(cd "$root" && cmake --preset tsan -DBUILD_TESTING=ON >/dev/null)
cmake --build "$build_dir" --parallel "$jobs" --target saegt-sim saegt-scout saegt-rover saegt \
  saegt-gs dds_integration_test
logs="$(mktemp -d)"
trap 'rm -rf "$logs"' EXIT
export TSAN_OPTIONS="log_path=$logs/tsan second_deadlock_stack=1 suppressions=$root/tests/sanitizers/tsan.supp"
export SAEGT_DDS_DOMAIN="${SAEGT_DDS_DOMAIN:-81}" SAEGT_DDS_PROFILE="$root/deploy/dds/loopback.xml"
export SKIP_DEFAULT_XML_FILE=1
status=0
(cd "$build_dir/tests/integration" && "$build_dir/bin/dds_integration_test" --gtest_filter="$filter") ||
  status=$?
fastdds shm clean >/dev/null 2>&1 || true
if compgen -G "$logs/tsan*" >/dev/null; then
  cat "$logs"/tsan*
  echo "tsan: $(grep -h '^SUMMARY' "$logs"/tsan* | wc -l) report(s)" >&2
  exit 1
fi
if [[ "$status" -ne 0 ]]; then
  echo "tsan: a test failed (exit $status)" >&2
  exit "$status"
fi
echo "tsan: the selected DDS tests ran with no ThreadSanitizer report"
