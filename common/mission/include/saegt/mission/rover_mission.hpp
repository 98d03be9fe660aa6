#pragma once
/// @file
/// The rover's behaviour: drive from the start to the goal only inside the scout's certificate.
///
/// States: WAIT (no certificate yet, or the goal is not certified), DRIVE (following a plan), HOLD
/// (stopped inside the certificate because the scout is lost or its certificate is stale), DONE.
/// - A certificate is an immutable snapshot (planning::FootprintRegion of the certified polygons
///   for the rover's footprint) swapped only between plans.
/// - Plans come from planning::GlobalPlanner; the first one once the goal is certified (or, with
///   `approach_nearest`, towards the certified point nearest to the goal).
/// - Replanning: when a newer certificate arrives (at most every `replan_interval_s` of sim time)
///   and its plan is shorter than the rest of the current one by `replan_gain`, or when the rover
///   has deviated from its path by more than `max_deviation`.
/// - Following: control::PathTracker, shielded against the current certificate.
/// - Other agents: the planner keeps the footprint (radius + margin) `agent_margin` clear of every
///   other agent's body where it stands when the plan is made; the shield keeps the bare footprint,
///   swept over the period, `agent_margin` clear of every body grown by its speed limit x dt, so
///   no motion of the other agent within its limits can touch the rover during the period (once
///   closer than that, only motions that do not approach it). When an agent blocks the
///   way the rover stands ("waiting for an agent to clear the way") and, after
///   `replan_interval_s`, plans around it; a plan that no path around the agents allows
///   (NO_VALID_PATH with agents) is retried every `replan_interval_s`. With no path around an
///   agent that blocks it mid-drive (e.g. head-on in a corridor), a rover without a turning
///   radius gives way: it backs out along the way it came, then waits and retries from there.
/// No I/O and no clock: the owner calls tick() every control period with the rover's pose, sim
/// time and what it knows about the scout. The in-process runner and the DDS rover share it.

#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "saegt/control/path_tracker.hpp"
#include "saegt/planning/global_planner.hpp"

namespace saegt::mission {

/// Parameters of the rover behaviour (scenario `rover:`).
struct RoverParams {
  core::Vec2 start;
  double start_heading = 0.0;  ///< rad
  core::Vec2 goal;
  double radius = 0.3;             ///< footprint radius, m, > 0
  double margin = 0.05;            ///< added to the radius for planning and the shield, m, >= 0
  double goal_tolerance = 0.1;     ///< m, > 0
  bool approach_nearest = false;   ///< drive towards the certified point nearest to the goal
  double replan_interval_s = 2.0;  ///< sim seconds between certificate-driven replans, >= 0
  double replan_gain = 0.05;       ///< relative shortening that justifies a new plan, in [0, 1)
  double max_deviation = 0.15;     ///< m from the path before replanning, > 0
  double stale_after_s = 10.0;     ///< sim seconds without a new certificate before HOLD, > 0
  /// Gap the planner keeps to other agents' bodies (beyond the footprint and its margin), m, >= 0.
  /// The shield keeps the bare footprint clear of every body grown by the distance it can move in
  /// one period.
  double agent_margin = 0.1;
  /// The planner: InformedRRT*, 0.5 s, at most 3000 iterations (reproducible when the iteration
  /// bound comes first).
  planning::PlannerParams planner = [] {
    planning::PlannerParams p;
    p.max_iterations = 3000;
    return p;
  }();
  control::TrackerParams tracker;
  /// @throws core::ConfigError naming `rover.<field>`.
  void validate() const;
};

enum class RoverState { kWait, kDrive, kHold, kDone };
/// "WAIT", "DRIVE", "HOLD", "DONE".
const char* to_string(RoverState state);

/// A certificate as the rover holds it: the certified polygons seen by its footprint, twice.
struct RoverCertificate {
  std::uint64_t seq = 0;
  double received_s = 0.0;  ///< sim time of arrival
  /// Planning: footprint radius + margin (the margin absorbs tracking errors).
  std::shared_ptr<const planning::FootprintRegion> region;
  /// The shield: the bare footprint radius (what safety requires).
  std::shared_ptr<const planning::FootprintRegion> shield;
};

/// Builds both views of certified polygons. Cost: two FootprintRegion constructions.
std::shared_ptr<const RoverCertificate> rover_certificate(
    const RoverParams& params, std::vector<geometry::PolygonWithHoles> polygons, std::uint64_t seq,
    double received_s);

/// What the rover knows this period.
struct RoverInputs {
  core::Pose2 pose;
  double now_s = 0.0;
  bool scout_alive = true;
  /// The newest certificate (nullptr: none yet). A new seq is taken as a new snapshot.
  std::shared_ptr<const RoverCertificate> certificate;
  /// The scout has finished: its last certificate is final and never goes stale.
  bool certificate_final = false;
  /// Sim time at which the scout last confirmed that its newest certificate is current (its
  /// status says so); NaN: the certificate's arrival time. Stale after `stale_after_s` of it.
  double confirmed_s = std::numeric_limits<double>::quiet_NaN();
  /// The other agents at the start of the period (obstacles for the planner and the shield).
  std::vector<core::AgentDisc> others = {};
};

/// One period's output.
struct RoverCommand {
  double v = 0.0;      ///< m/s
  double omega = 0.0;  ///< rad/s
};

class RoverMission {
 public:
  /// @throws core::ConfigError for invalid parameters.
  explicit RoverMission(const RoverParams& params);

  RoverCommand tick(const RoverInputs& inputs, double dt);

  RoverState state() const { return state_; }
  bool done() const { return state_ == RoverState::kDone; }
  /// Why the rover waits or holds (empty while driving).
  const std::string& reason() const { return reason_; }
  /// The current plan (empty when none) and the seq of the certificate it was checked against.
  const std::vector<core::Vec2>& plan() const { return tracker_.path(); }
  std::uint64_t plan_certificate_seq() const { return plan_seq_; }
  /// Status of the last planning attempt.
  planning::PlanStatus last_status() const { return last_status_; }
  int plans() const { return plans_; }
  int replans() const { return replans_; }
  int holds() const { return holds_; }
  long shielded_periods() const { return shielded_; }
  /// Periods the rover stood because another agent was in its way (stopped by the shield, or
  /// waiting because only the agents leave no path).
  long agent_waits() const { return agent_waits_; }
  /// Times the rover gave way: no path around a blocking agent, so it backed out along the way
  /// it came (turning_radius 0 only) to wait there and plan again.
  long give_ways() const { return give_ways_; }
  const RoverParams& params() const { return params_; }

 private:
  bool try_plan(const core::Pose2& pose, bool replan);
  void give_way(core::Vec2 position);
  std::optional<core::Vec2> target() const;

  RoverParams params_;
  planning::GlobalPlanner planner_;
  control::PathTracker tracker_;
  RoverState state_ = RoverState::kWait;
  std::string reason_ = "no certificate yet";
  std::shared_ptr<const RoverCertificate> cert_;
  std::uint64_t plan_seq_ = 0;
  double last_replan_s_ = -1e300;
  std::uint64_t considered_seq_ = 0;
  planning::PlanStatus last_status_ = planning::PlanStatus::kTimeout;
  int plans_ = 0, replans_ = 0, holds_ = 0;
  long shielded_ = 0;
  long agent_waits_ = 0;
  double blocked_since_s_ = -1.0;  // sim time since which an agent blocks the rover (-1: none)
  std::vector<core::Vec2> trail_;  // where the current drive has been (every 5 cm)
  bool retreating_ = false;        // backing out along trail_ to give way
  std::optional<core::Vec2> blocked_plan_at_;  // where the last plan around an agent started
  long give_ways_ = 0;
  bool waiting_for_agent_ = false;  // the last plan failed only because of other agents
  std::vector<core::AgentDisc> others_;
};

}  // namespace saegt::mission
