#include "saegt/control/path_tracker.hpp"

#include <algorithm>
#include <cmath>

#include "saegt/core/error.hpp"
#include "saegt/core/format.hpp"

namespace saegt::control {

using core::Vec2;

void TrackerParams::validate() const {
  auto positive = [](double v, const char* key, const char* unit) {
    SAEGT_THROW_UNLESS(std::isfinite(v) && v > 0.0, key, core::format_number(v),
                       std::string("finite ") + unit + " > 0");
  };
  positive(speed, "rover.speed", "m/s");
  positive(turn_rate, "rover.turn_rate", "rad/s");
  positive(heading_tolerance, "rover.heading_tolerance", "rad");
  positive(heading_gain, "rover.heading_gain", "1/s");
  positive(waypoint_tolerance, "rover.waypoint_tolerance", "m");
}

Pose2 predict_unicycle(const Pose2& pose, double v, double w, double dt) {
  Pose2 q = pose;
  if (std::abs(w) < 1e-12) {
    q.p = pose.p + Vec2{std::cos(pose.theta), std::sin(pose.theta)} * (v * dt);
  } else {
    const double th1 = pose.theta + w * dt;
    q.p = pose.p + Vec2{(std::sin(th1) - std::sin(pose.theta)) * v / w,
                        (std::cos(pose.theta) - std::cos(th1)) * v / w};
    q.theta = std::remainder(th1, 2 * M_PI);
  }
  return q;
}

PathTracker::PathTracker(const TrackerParams& params) : params_(params) {
  params_.validate();
}

void PathTracker::set_path(std::vector<Vec2> path) {
  path_ = std::move(path);
  next_ = path_.size() > 1 ? 1 : path_.size();
}

namespace {
double seg_distance(Vec2 p, Vec2 a, Vec2 b) {
  const Vec2 ab = b - a;
  const double l2 = ab.x * ab.x + ab.y * ab.y;
  const double t = l2 > 0 ? std::clamp(((p - a).x * ab.x + (p - a).y * ab.y) / l2, 0.0, 1.0) : 0.0;
  return (p - (a + ab * t)).norm();
}
}  // namespace

double PathTracker::deviation(Vec2 p) const {
  if (!active()) return 0.0;
  return seg_distance(p, path_[next_ - 1], path_[next_]);
}

double PathTracker::remaining(Vec2 p) const {
  if (!active()) return 0.0;
  double l = (path_[next_] - p).norm();
  for (std::size_t i = next_ + 1; i < path_.size(); ++i) l += (path_[i] - path_[i - 1]).norm();
  return l;
}

TrackerCommand PathTracker::step(const Pose2& pose, double dt, const MotionCheck& check) {
  TrackerCommand c;
  while (active() && (path_[next_] - pose.p).norm() <= params_.waypoint_tolerance) ++next_;
  if (!active()) {
    c.done = true;
    return c;
  }
  const Vec2 to = path_[next_] - pose.p;
  const double dist = to.norm();
  const double err = std::remainder(std::atan2(to.y, to.x) - pose.theta, 2 * M_PI);
  const double max_turn = params_.turn_rate;
  if (std::abs(err) > params_.heading_tolerance) {
    // Turn in place (exactly onto the heading when it fits in one period).
    c.omega = std::clamp(err / dt, -max_turn, max_turn);
    return c;
  }
  c.omega = std::clamp(params_.heading_gain * err, -max_turn, max_turn);
  c.v = std::min(params_.speed, dist / dt);
  for (int halving = 0; halving <= 6; ++halving) {
    const Pose2 q = predict_unicycle(pose, c.v, c.omega, dt);
    const double arc = std::abs(c.v) * dt;
    const double sagitta = std::abs(c.omega) > 1e-12
                               ? arc * arc * std::abs(c.omega) / std::max(1e-12, 8 * std::abs(c.v))
                               : 0.0;
    if (check(pose.p, q.p, sagitta)) return c;
    c.shielded = true;
    if (halving == 0 && std::abs(err) > 0.0) {
      // The heading error is within tolerance but the corrected arc leaves the region (the rover
      // stands close to the border): align exactly in place, then drive straight along the
      // planned segment, which the planner checked.
      c.v = 0.0;
      c.omega = std::clamp(err / dt, -max_turn, max_turn);
      return c;
    }
    c.v *= 0.5;
  }
  c.v = 0.0;
  c.omega = 0.0;
  return c;
}

}  // namespace saegt::control
