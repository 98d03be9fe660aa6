#pragma once
/// @file
/// What a mission run records: the pass criteria and metrics.json (evaluate), trace.csv (files.hpp:
/// files written atomically). The harness (services/harness) fills the summaries.

#include <cstdint>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "files.hpp"
#include "saegt/core/grid.hpp"
#include "saegt/core/types.hpp"
#include "saegt/geometry/cell_region.hpp"
#include "scenario.hpp"

namespace saegt::record {

/// What a run measured; `metrics` is the document written to DIR/metrics.json.
struct MissionResult {
  nlohmann::json metrics;
  bool passed = false;
  std::string failed_because;  ///< the first pass criterion that failed (empty when passed)
  /// The certified polygons published with the last certificate (in-process runs only).
  std::vector<geometry::PolygonWithHoles> final_polygons;
};

/// 1 where the true f >= h at the cell centre (ground truth). O(|D|) terrain evaluations.
std::vector<std::uint8_t> truth_safe_mask(const scenario::Scenario& scenario);

/// Area of the cells with f >= h reachable from `start` through such cells (4-connected), m^2.
double reachable_safe_area(const core::Grid& grid, const std::vector<std::uint8_t>& truth_safe,
                           core::Vec2 start);

/// The scout's side of a finished mission (from ScoutMission in process, from the scout's final
/// MissionStatus and SafeRegion over DDS).
struct ScoutSummary {
  std::string outcome;  ///< mission::to_string(outcome), or "trapped" / "time_limit"
  bool reached_goal = false;
  int iterations = 0;
  int time_steps = 0;
  long measurements = 0;
  std::vector<std::uint8_t> safe;  ///< S_t at the end
  long shield_activations = 0;
  long controller_fallbacks = 0;
  std::map<std::string, long> fallback_reasons;
  long agent_waits = 0;           ///< periods it stood for another agent (yields + waits)
  double reference_path_m = 0.0;  ///< ScoutMission::reference_path_m
  long straight_legs = 0;         ///< ScoutMission::straight_legs
  long excursions = 0;            ///< ScoutMission::excursions
  long retargets = 0;             ///< ScoutMission::retargets (fleets)
  long give_ways = 0;             ///< ScoutMission::give_ways (fleets)
  double step_ms_median = 0.0, step_ms_p95 = 0.0, step_ms_max = 0.0;
};

/// The simulator's side (ground truth).
struct SimSummary {
  long unsafe_steps = 0;       ///< periods whose swept body touched f < h
  long uncertified_steps = 0;  ///< periods whose whole step left the certificate valid for it
  /// Ground-truth periods (any agent) counted unsafe only because the branch and bound could not
  /// settle them within its budget (sim::swept_below).
  long undecided_steps = 0;
  double path_length_m = 0.0;
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;
  long heading_reversals = 0;  ///< the scout's turns of more than 90 degrees (heading_reversals())
  long control_periods = 0;    ///< lockstep ticks (the scout's control periods)
  long contacts = 0;           ///< periods in which two agents' bodies touched
  double closest_approach_m = std::numeric_limits<double>::infinity();  ///< between bodies
};

/// Turns of more than 90 degrees along a walked path: consecutive displacements whose dot product
/// is negative, so an oscillating controller (forward, back, forward) counts one per reversal and
/// a smooth path none. `path` holds the positions after each period that moved. O(path size).
long heading_reversals(const std::vector<core::Vec2>& path);

/// The rover's side (scenarios with a rover).
struct RoverSummary {
  bool reached_goal = false;
  std::string state;   ///< mission::to_string(RoverState) at the end
  std::string reason;  ///< why it waited or held at the end (empty when done)
  double path_length_m = 0.0;
  long unsafe_steps = 0;       ///< ground truth: periods whose swept footprint touched f < h
  long uncertified_steps = 0;  ///< periods whose footprint left the scout's certificate
  double time_s = 0.0;         ///< sim time when the goal was reached (or the end)
  double drive_time_s = 0.0;   ///< from the first motion command to time_s
  double speed = 0.0;          ///< the rover's speed limit, m/s
  int plans = 0, replans = 0, holds = 0;
  long shielded_periods = 0;
  long agent_waits = 0;  ///< periods it stood for another agent
  long give_ways = 0;    ///< times it backed out to let another agent pass
  std::string last_plan_status;
};

/// One scout of a fleet at the end of a run (its own side and the simulator's of it).
struct ScoutMember {
  std::string id;
  ScoutSummary summary;
  bool has_goal = false;
  long unsafe_steps = 0, uncertified_steps = 0;
  double path_length_m = 0.0;
  long heading_reversals = 0;
};

/// One rover of a fleet at the end of a run.
struct RoverMember {
  std::string id;
  RoverSummary summary;
};

/// The metrics of a fleet (docs/fleets.md; one scout and at most one rover is the same
/// document as evaluate() below writes, plus the two lists). Top level: the first scout's and
/// the first rover's fields, except reached_goal (every scout with a goal reached it),
/// rover_reached_goal (every rover did), and the safety counts unsafe_steps,
/// uncertified_steps, rover_unsafe_steps and rover_uncertified_steps (sums over the fleet);
/// `scouts` and `rovers` list each member's own. Every member is held to the pass criteria, and
/// a failure names the member. `sim` carries the fleet-wide counts (contacts, time, undecided).
MissionResult evaluate(const scenario::Scenario& scenario, const std::vector<ScoutMember>& scouts,
                       const SimSummary& sim, const std::vector<RoverMember>& rovers);

/// A fleet's members, one line each ("  scout <id>: reached_goal, 50 iterations, path 43.1 m,
/// 0 unsafe, 0 uncertified steps"), from metrics.json's `scouts` and `rovers` lists; empty for
/// one scout and at most one rover (the summary line says it all).
std::string fleet_summary(const nlohmann::json& metrics);

/// Builds the metrics document and applies the scenario's pass criteria. With a rover, adds
/// rover_reached_goal, rover_path_length_m, rover_unsafe_steps, rover_time_s, rover_drive_time_s,
/// rover_time_ratio (drive time x speed / driven length: 1 at full speed all the way), replans,
/// holds, ...
MissionResult evaluate(const scenario::Scenario& scenario, const ScoutSummary& scout,
                       const SimSummary& sim, const RoverSummary* rover = nullptr);

/// DIR/trace.csv: `t,agent,x,y,f_true`, one row per simulated period and agent.
class TraceWriter {
 public:
  /// Opens `path` (empty: writes nothing). @throws std::runtime_error when it cannot.
  explicit TraceWriter(const std::string& path);
  void row(double t, const std::string& agent, core::Vec2 p, double f_true);
  void close() { out_.close(); }

 private:
  std::ofstream out_;
};

/// One row of DIR/series.csv: the mission after one SAEGT time step.
struct SeriesRow {
  long iteration = 0;
  double sim_time_s = 0.0;
  double certified_area_m2 = 0.0;
  long frontier_cells = 0;
  double distance_to_goal_m = -1.0;  ///< negative: goal-free exploration
  double step_compute_ms = 0.0;
  std::string rover_state;  ///< empty without a rover
};

/// DIR/series.csv: `iteration,sim_time_s,certified_area_m2,frontier_cells,distance_to_goal_m,
/// step_compute_ms,rover_state`, one row per time step, flushed as it goes.
class SeriesWriter {
 public:
  /// Opens `path` (empty: writes nothing). @throws std::runtime_error when it cannot.
  explicit SeriesWriter(const std::string& path);
  void row(const SeriesRow& row);
  const std::vector<SeriesRow>& rows() const { return rows_; }

 private:
  std::ofstream out_;
  std::vector<SeriesRow> rows_;
};

}  // namespace saegt::record
