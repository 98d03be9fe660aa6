#pragma once
/// @file
/// The rover's global planner inside a FootprintRegion (the certified polygons seen by the rover's
/// disc footprint): the exact tangent-graph planner (shortest_path.hpp) by default, OMPL 1.5 on
/// request and as its fallback.
///
/// - `exact` (the default): in R² the exact shortest path of the footprint (milliseconds; no
///   budget). With a turning radius: the shortest forward-only path of tangents and arcs of
///   curvature <= 1 / turning_radius that leaves the start along a turning circle (a Reeds-Shepp
///   path without reversals). Should it find none (a neck the tangent graph cannot pass, a start
///   whose turning circles leave the region), OMPL runs within the budget: InformedRRT* in R²,
///   BIT* with Reeds-Shepp curves in SE(2). `PlanResult::used` says which one answered.
/// - State space: R² (a holonomic or turn-in-place rover) or SE(2) with Reeds-Shepp curves of a
///   given turning radius. (Not Dubins: Debian's OMPL aborts inside DubinsStateSpace.)
/// - Validity: the footprint disc at the state lies in the region (raster prefilter, exact test
///   near the boundary).
/// - Motions: straight segments are checked exactly as swept discs; Reeds-Shepp curves chord by
///   chord at <= `curve_chord` metres, each chord with its sagitta added to the radius (so the
///   arc between the chord's ends is covered as well). OMPL's default discrete validator is not
///   used.
/// - Planners: RRTConnect (+ simplification), RRT*, InformedRRT*, PRM* (R² only: its roadmap is
///   undirected), BIT*; a wall-clock budget; only exact solutions count.
/// - OMPL's global RNG is seeded once, before the first space exists (ompl::RNG::setSeed), so a
///   process that plans the same requests in the same order gets the same paths. Planners that
///   run threads (PRM*) are not deterministic.
///
/// Lifecycle: `GlobalPlanner(params)` validates; `plan(region, request)` builds the OMPL problem
/// on the given immutable snapshot and solves it within the budget. Cost: the budget, plus
/// O(path states x edges near them) for the final check.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "saegt/core/types.hpp"
#include "saegt/planning/footprint_region.hpp"
#include "saegt/planning/shortest_path.hpp"

namespace saegt::planning {

/// Which OMPL planner.
enum class PlannerKind { kExact, kRRTConnect, kRRTstar, kInformedRRTstar, kPRMstar, kBITstar };
/// "exact", "rrt_connect", "rrt_star", "informed_rrt_star", "prm_star", "bit_star".
const char* to_string(PlannerKind kind);
/// Inverse of to_string. @throws core::ConfigError naming `key`.
PlannerKind planner_from_string(const std::string& name, const char* key = "rover.planner");

/// Outcome of one plan (Nav2's codes, with "certified" for "map"/"free").
enum class PlanStatus {
  kSucceeded,
  kStartOutsideCertified,  ///< the footprint at the start is not inside the region
  kGoalOutsideCertified,   ///< the footprint at the goal is not inside the region
  kNoValidPath,            ///< start and goal lie in different certified polygons
  kTimeout,                ///< no exact solution within the budget
};
/// "SUCCEEDED", "START_OUTSIDE_CERTIFIED", ... (the RoverPlan status strings).
const char* to_string(PlanStatus status);

/// Parameters of the planner.
struct PlannerParams {
  PlannerKind planner = PlannerKind::kExact;
  double time_budget_s = 0.5;  ///< wall-clock budget of one OMPL solve, s, in (0, 60]
  /// > 0: also stop after this many checks of the termination condition (about one per planner
  /// iteration). When this bound comes before the time budget, a single-threaded planner's result
  /// depends only on the seed and the inputs (reproducible runs). 0: the time budget only.
  long max_iterations = 0;
  double turning_radius = 0.0;  ///< m; 0: R² (straight segments), > 0: Reeds-Shepp in SE(2)
  double range = 0.0;           ///< tree extension range, m (0: OMPL's default)
  bool simplify = true;         ///< shortcut + smooth the solution (always for RRTConnect)
  double curve_chord = 0.2;     ///< chord length for curve checks, m, in (0, 0.2]
  std::uint64_t seed = 1;  ///< OMPL's global seed (only the first planner of a process sets it)
  /// @throws core::ConfigError naming `rover.<field>`.
  void validate() const;
};

/// A pose of the rover (theta ignored in R²).
using core::Pose2;

/// One planning problem.
struct PlanRequest {
  Pose2 start;
  Pose2 goal;
  /// Discs the footprint must keep clear of besides the region's boundary (other agents, already
  /// grown by whatever margin the caller wants): the footprint centre keeps radius + the region's
  /// footprint radius from each centre.
  std::vector<core::AgentDisc> obstacles = {};
};

/// The answer.
struct PlanResult {
  PlanStatus status = PlanStatus::kTimeout;
  std::vector<Pose2> path;  ///< dense for Reeds-Shepp (chords <= curve_chord), vertices in R²
  double length = 0.0;      ///< metres (Reeds-Shepp: the curve length)
  double solve_time_s = 0.0;
  /// Which planner produced the path ("exact", or the OMPL planner's name).
  PlannerKind used = PlannerKind::kExact;
  explicit operator bool() const { return status == PlanStatus::kSucceeded; }
};

/// OMPL inside the certified region.
class GlobalPlanner {
 public:
  /// @throws core::ConfigError for invalid parameters.
  explicit GlobalPlanner(const PlannerParams& params);
  /// Plans on `region` (held for the call; a newer certificate is a new region for the next call).
  PlanResult plan(const std::shared_ptr<const FootprintRegion>& region, const PlanRequest& request);
  const PlannerParams& params() const { return params_; }

 private:
  PlannerParams params_;
};

/// Whether every piece of `path` keeps the footprint inside `region` (segments exactly; for a
/// dense curve path, chords). An independent final check of a plan.
bool path_inside(const FootprintRegion& region, const std::vector<Pose2>& path);

}  // namespace saegt::planning
