#include "saegt/control/path_tracker.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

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
  positive(lookahead, "rover.lookahead", "m");
  positive(rotate_to_heading, "rover.rotate_to_heading", "rad");
  SAEGT_THROW_UNLESS(std::isfinite(turning_radius) && turning_radius >= 0.0, "rover.turning_radius",
                     core::format_number(turning_radius), "finite metres >= 0 (0: turn in place)");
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

void PathTracker::set_path(std::vector<Vec2> path, bool smooth) {
  path_ = std::move(path);
  smooth_ = smooth;
  rotating_ = false;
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
  return params_.turning_radius > 0.0 || smooth_ ? step_curvature(pose, dt, check)
                                                 : step_turn_in_place(pose, dt, check);
}

namespace {
// The sagitta of the unicycle arc over dt: the chord widened by it covers the swept arc.
double arc_sagitta(double v, double omega, double dt) {
  const double arc = std::abs(v) * dt;
  return std::abs(omega) > 1e-12 && std::abs(v) > 1e-12
             ? arc * arc * std::abs(omega) / (8 * std::abs(v))
             : 0.0;
}
}  // namespace

TrackerCommand PathTracker::step_curvature(const Pose2& pose, double dt, const MotionCheck& check) {
  TrackerCommand c;
  if (!active()) {
    c.done = true;
    return c;
  }
  // Projection: the nearest point on the pieces from the current one up to 1 m of path ahead.
  std::size_t best_piece = next_;
  double best_d = 1e300, best_t = 0.0;
  double ahead = 0.0;
  for (std::size_t i = next_; i < path_.size() && ahead <= 1.0; ++i) {
    const Vec2 a = path_[i - 1], b = path_[i], ab = b - a;
    const double l2 = ab.x * ab.x + ab.y * ab.y;
    const double t =
        l2 > 0 ? std::clamp(((pose.p - a).x * ab.x + (pose.p - a).y * ab.y) / l2, 0.0, 1.0) : 1.0;
    const double d = (pose.p - (a + ab * t)).norm();
    if (d < best_d - 1e-12) {
      best_d = d;
      best_piece = i;
      best_t = t;
    }
    ahead += std::sqrt(l2) * (i == next_ ? 1.0 - t : 1.0);
  }
  next_ = best_piece;
  const Vec2 goal = path_.back();
  const double to_goal = (goal - pose.p).norm();
  if (to_goal <= params_.waypoint_tolerance) {
    next_ = path_.size();
    c.done = true;
    return c;
  }
  // The carrot: lookahead metres of arc length beyond the projection (the goal at most).
  Vec2 carrot = goal;
  {
    const Vec2 a = path_[next_ - 1], b = path_[next_];
    double left_on = (b - a).norm() * (1.0 - best_t);
    Vec2 from = a + (b - a) * best_t;
    double need = params_.lookahead;
    std::size_t i = next_;
    while (true) {
      if (need <= left_on) {
        carrot = from + (path_[i] - from) * (need / std::max(left_on, 1e-12));
        break;
      }
      need -= left_on;
      if (++i >= path_.size()) break;  // beyond the end: the goal
      from = path_[i - 1];
      left_on = (path_[i] - from).norm();
    }
  }
  const Vec2 to = carrot - pose.p;
  const double l = to.norm();
  const double alpha = std::remainder(std::atan2(to.y, to.x) - pose.theta, 2 * M_PI);
  if (params_.turning_radius == 0.0) {
    // A rover that turns in place: once the carrot is more than rotate_to_heading off, rotate
    // in place (never moves the footprint) until it is within heading_tolerance.
    if (std::abs(alpha) > params_.rotate_to_heading) rotating_ = true;
    if (rotating_ && std::abs(alpha) <= params_.heading_tolerance) rotating_ = false;
    if (rotating_) {
      c.omega = std::clamp(alpha / dt, -params_.turn_rate, params_.turn_rate);
      return c;
    }
  }
  const double kmax = params_.turning_radius > 0.0 ? 1.0 / params_.turning_radius
                                                   : std::numeric_limits<double>::infinity();
  double kappa = l > 1e-9 ? 2.0 * std::sin(alpha) / l : 0.0;
  if (std::abs(alpha) > M_PI / 2) kappa = alpha > 0 ? kmax : -kmax;  // carrot behind: turn hard
  kappa = std::clamp(kappa, -kmax, kmax);
  // Speed: the limit, the turn-rate limit at this curvature, and what is left to the goal (so
  // that the last period ends on it).
  const double remaining_len = remaining(pose.p);
  c.v = std::min(
      {params_.speed, params_.turn_rate / std::max(std::abs(kappa), 1e-12), remaining_len / dt});
  for (int halving = 0; halving <= 6; ++halving) {
    c.omega = c.v * kappa;
    const Pose2 q = predict_unicycle(pose, c.v, c.omega, dt);
    if (check(pose.p, q.p, arc_sagitta(c.v, c.omega, dt))) return c;
    c.shielded = true;
    c.v *= 0.5;
  }
  c.v = 0.0;
  c.omega = 0.0;
  return c;
}

TrackerCommand PathTracker::step_turn_in_place(const Pose2& pose, double dt,
                                               const MotionCheck& check) {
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
    if (check(pose.p, q.p, arc_sagitta(c.v, c.omega, dt))) return c;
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
