#pragma once
/// @file
/// The in-process mission: one World (sim), one ScoutMission (common/mission), stepped at the
/// scenario's control period, with recording (metrics, trace, pictures, certificates).

#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <string>

#include "record.hpp"
#include "scenario.hpp"

namespace saegt::cli {

/// Output options of a mission run.
struct MissionOptions {
  std::string out_dir;        ///< created if missing; empty: write nothing
  bool frames = false;        ///< DIR/frames/NNNN.png every iteration
  int dump_certificates = 0;  ///< DIR/certificates/iter_NNNN.json every K iterations (0: off)
  bool write_trace = true;    ///< DIR/trace.csv
  bool write_picture = true;  ///< DIR/final.png
  std::ostream* progress = nullptr;  ///< progress lines (nullptr: silent)
  bool progress_in_place = false;    ///< rewrite one line (a terminal) instead of printing lines
  /// The rover's real footprint radius for the independent footprint check (default: the
  /// scenario's; a test sets a larger one to show that the check catches a wrong belief).
  std::optional<double> rover_true_radius;
  /// Negative controls only: the agents are not told about each other (no avoidance).
  bool agents_blind = false;
  /// `--record FILE.mcap`: the mission as the MCAP channels a DDS recording has (empty: none).
  std::string record_file;
  std::string scenario_text;  ///< stored in the recording's metadata
};

using record::MissionResult;

/// Runs the scenario to its end (goal reached, no frontier, iteration or time limit, trapped).
/// @throws std::runtime_error when an output file cannot be written.
MissionResult run_mission(const scenario::Scenario& scenario, const MissionOptions& options);

}  // namespace saegt::cli
