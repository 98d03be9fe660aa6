#!/usr/bin/env bash
# The main job on the built-in default: installs what is missing, builds, and runs the default
# mission (config/scenarios/default.yaml) in one process with `saegt mission`, then the same
# mission as separate processes over DDS on loopback with `saegt launch` (DDS Security on, with
# per-run credentials in build/missions/default-dds/security/). Pictures, metrics and
# the trace go to build/missions/default/ (final.png, frames/, metrics.json, trace.csv) and
# build/missions/default-dds/ (the same files plus logs/ and mission.mcap, a recording made by the
# ground station that Foxglove opens and `saegt-gs info` / `play` read).
# Another scenario: deploy/run.sh config/scenarios/paper_navigation_a.yaml
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${BUILD_DIR:-$root/build}"
"$root/deploy/build.sh"
scenario="${1:-$root/config/scenarios/default.yaml}"
name="$(basename "${scenario%.yaml}")"
out="$build_dir/missions/$name"
rm -rf "$out"
status=0
"$build_dir/bin/saegt" mission --scenario "$scenario" --out "$out" --frames --dump-certificates 10 || status=$?
echo "pictures: $out/final.png and $out/frames/NNNN.png (one per iteration); metrics: $out/metrics.json"
"$build_dir/bin/saegt" launch --scenario "$scenario" --out "$out-dds" --record "$out-dds/mission.mcap" || status=$?
echo "recording: $out-dds/mission.mcap (saegt-gs info, saegt-gs play, or open it in Foxglove); series: $out/series.csv, $out/series.png"
exit "$status"
