#!/usr/bin/env bash
# The main job on the built-in default: installs what is missing, builds, replays the shipped
# example case config/examples/c1_goal_20x20.json with `saegt replay` and prints a short summary.
# The full state is written to build/replay/c1_goal_20x20.out.json.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${BUILD_DIR:-$root/build}"
"$root/deploy/build.sh"
mkdir -p "$build_dir/replay"
case_file="${1:-$root/config/examples/c1_goal_20x20.json}"
out="$build_dir/replay/$(basename "${case_file%.json}").out.json"
"$build_dir/bin/saegt" replay "$case_file" -o "$out" --summary
echo "full state written to $out"
