#pragma once
/// @file
/// `saegt replay CASE.json -o OUT.json`: Algorithm 1 replayed over a given measurement sequence
/// (shared spec `replay.md`). Parsing and validation, the replay itself and the output document.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "files.hpp"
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

/// A replay's final state: the per-cell arrays and, as JSON, the rest of the output document.
struct ReplayResult {
  std::vector<double> mu, sigma, lower, upper;  ///< per cell, row-major
  std::vector<std::uint8_t> safe, frontier;     ///< per cell, 0 or 1
  std::vector<std::int64_t> g;                  ///< per cell, the formula value g_t
  /// nx, ny, n_cells, n_measurements, n_data, t_final, safe_indices, frontier_indices, subgoal,
  /// history (and steps with record_steps).
  nlohmann::json head;
};

/// Runs the case. @throws core::ConfigError when a measurement is degenerate (repeated position,
/// zero noise).
ReplayResult compute_replay(const ReplayCase& replay_case);

/// The output document (non-finite floats as "inf", "-inf", "nan").
nlohmann::json to_json(ReplayResult result);

/// The same document as text, one line. The per-cell arrays are written straight from the
/// vectors (shortest round-trip decimal, std::to_chars), not through a JSON tree: O(cells); on the
/// 100 x 100 bench case about 5 ms, where building and dumping the tree took about 35 ms.
std::string dump_replay(const ReplayResult& result);

/// to_json(compute_replay(replay_case)).
nlohmann::json run_replay(const ReplayCase& replay_case);

/// One human line about a replay output (the document or its head): steps, |S| and its area,
/// |G|, the subgoal.
std::string summarize_replay(const nlohmann::json& output, double resolution);

using record::write_file_atomically;

/// Reads a whole file. @throws core::ConfigError naming the path when it cannot.
std::string read_file(const std::string& path);

}  // namespace saegt::cli
