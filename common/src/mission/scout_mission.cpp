#include "saegt/mission/scout_mission.hpp"

#include <cmath>
#include <string>

#include "saegt/core/error.hpp"
#include "saegt/core/format.hpp"

namespace saegt::mission {

using core::format_number;
using core::Vec2;

void ScoutParams::validate() const {
  explorer.validate();
  SAEGT_THROW_UNLESS(std::isfinite(footstep_length) && footstep_length > 0.0,
                     "sensor.footstep_length", format_number(footstep_length),
                     "a length > 0 (metres)");
  SAEGT_THROW_UNLESS(std::isfinite(speed) && speed > 0.0, "scout.speed", format_number(speed),
                     "a speed > 0 (m/s)");
  SAEGT_THROW_UNLESS(std::isfinite(goal_tolerance) && goal_tolerance >= 0.0,
                     "mission.goal_tolerance", format_number(goal_tolerance),
                     "a distance >= 0 (metres)");
  SAEGT_THROW_UNLESS(max_iterations >= 1, "mission.max_iterations", std::to_string(max_iterations),
                     "an integer >= 1");
}

const char* to_string(Outcome outcome) {
  switch (outcome) {
    case Outcome::kRunning:
      return "running";
    case Outcome::kReachedGoal:
      return "reached_goal";
    case Outcome::kNoFrontier:
      return "no_frontier";
    case Outcome::kIterationLimit:
      return "iteration_limit";
    case Outcome::kNoPath:
      return "no_path";
  }
  return "unknown";
}

ScoutMission::ScoutMission(const core::Grid& grid, const ScoutParams& params,
                           const std::vector<core::CellIndex>& initial_safe, Vec2 start)
    : grid_(grid),
      params_((params.validate(), params)),
      explorer_(grid, params.explorer, initial_safe),
      certificate_(grid),
      planner_(grid) {
  SAEGT_THROW_UNLESS(grid_.cell_of(start).has_value(), "scout.start",
                     "[" + format_number(start.x) + ", " + format_number(start.y) + "]",
                     "a point inside the grid");
}

void ScoutMission::bootstrap(const std::vector<gp::Measurement>& readings) {
  batch_.insert(batch_.end(), readings.begin(), readings.end());
}

void ScoutMission::run_time_step() {
  if (!started_) {
    explorer_.advance();  // t = 1: S_1 = S_0, nothing observed yet
    started_ = true;
  }
  explorer_.observe(batch_);  // lines 12-14 with everything measured since the last step
  batch_.clear();
  explorer_.advance();  // lines 5-10
  certificate_ = safety::Certificate::from_safety(explorer_.safety());
}

void ScoutMission::choose_target(Vec2 position) {
  path_.clear();
  target_.reset();
  to_goal_ = false;
  const auto& goal = params_.explorer.goal;
  if (goal && certificate_.contains(*goal)) {
    if (auto p = planner_.plan(explorer_.safety(), certificate_, position, *goal)) {
      path_ = std::move(*p);
      target_ = *goal;
      to_goal_ = true;
      return;
    }
  }
  const auto& sub = explorer_.subgoal();
  if (!sub) {
    outcome_ = Outcome::kNoFrontier;
    return;
  }
  if (auto p = planner_.plan(explorer_.safety(), certificate_, position, sub->position)) {
    path_ = std::move(*p);
    target_ = sub->position;
    return;
  }
  outcome_ = Outcome::kNoPath;
}

ScoutCommand ScoutMission::tick(Vec2 position, double dt,
                                const std::vector<gp::Measurement>& readings) {
  if (done()) return {};
  batch_.insert(batch_.end(), readings.begin(), readings.end());
  if (phase_ == Phase::kMeasure) {  // the arrival reading came with `readings`
    ++iterations_;
    phase_ = Phase::kPlan;
  }
  if (phase_ == Phase::kPlan) {
    run_time_step();
    const auto& goal = params_.explorer.goal;
    if (goal && (position - *goal).norm() <= params_.goal_tolerance) {
      outcome_ = Outcome::kReachedGoal;
      return {};
    }
    if (iterations_ >= params_.max_iterations) {
      outcome_ = Outcome::kIterationLimit;
      return {};
    }
    choose_target(position);
    if (done()) return {};
    phase_ = Phase::kMove;
    next_waypoint_ = 1;
    since_footstep_ = 0.0;
  }
  // Move along the path; a period never turns a corner, so the scout stays on the polyline.
  while (next_waypoint_ < path_.size() && (path_[next_waypoint_] - position).norm() <= 1e-12) {
    ++next_waypoint_;
  }
  if (next_waypoint_ >= path_.size()) {  // already there (e.g. the subgoal is where we stand)
    if (path_.size() <= 2 && (path_.front() - path_.back()).norm() <= 1e-12) ++in_place_;
    phase_ = Phase::kMeasure;
    return {{0.0, 0.0}, true};
  }
  const Vec2 w = path_[next_waypoint_];
  const Vec2 d = w - position;
  const double dist = d.norm();
  const double reach = params_.speed * dt;
  ScoutCommand cmd;
  bool landing = false;
  if (dist <= reach) {
    cmd.velocity = d * (1.0 / dt);
    landing = true;
  } else {
    cmd.velocity = d * (params_.speed / dist);
  }
  if (params_.measurement == MeasurementMode::kFootstep) {
    since_footstep_ += std::min(dist, reach);
    if (since_footstep_ >= params_.footstep_length) {
      since_footstep_ = 0.0;
      cmd.measure = true;
    }
  }
  if (landing && next_waypoint_ + 1 == path_.size()) {
    phase_ = Phase::kMeasure;
    cmd.measure = true;
  }
  return cmd;
}

}  // namespace saegt::mission
