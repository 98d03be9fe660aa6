#pragma once
/// @file
/// `saegt replay CASE.json -o OUT.json`: Algorithm 1 replayed over a given measurement sequence
/// (shared spec `replay.md`). Parsing and validation, the replay itself and the output document.

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "record.hpp"
#include "saegt/core/grid.hpp"
#include "saegt/explore/explorer.hpp"
#include "saegt/gp/measurement.hpp"

namespace saegt::cli {

/// A validated replay case.
struct ReplayCase {
  core::GridParams grid;
  explore::ExplorerParams params;
  std::vector<core::CellIndex> initial_safe;        ///< S_0 (flat indices)
  std::vector<std::vector<gp::Measurement>> steps;  ///< one batch per time step
  bool record_steps = false;
};

/// Reads and validates a case. Unknown top-level keys are ignored; unknown keys inside `grid`,
/// `kernel` and `options` are errors (a typo there would silently change the result).
/// @throws core::ConfigError naming the JSON path, the value and the expectation.
ReplayCase parse_replay_case(const nlohmann::json& doc);

/// Runs the case and builds the output document (non-finite floats as "inf", "-inf", "nan").
/// @throws core::ConfigError when a measurement is degenerate (repeated position, zero noise).
nlohmann::json run_replay(const ReplayCase& replay_case);

/// One human line about a replay output: steps, |S| and its area, |G|, the subgoal.
std::string summarize_replay(const nlohmann::json& output, double resolution);

using record::write_file_atomically;

/// Reads a whole file. @throws core::ConfigError naming the path when it cannot.
std::string read_file(const std::string& path);

}  // namespace saegt::cli
