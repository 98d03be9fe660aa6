#pragma once
/// @file
/// Path following for a unicycle rover (v, omega) whose footprint is a disc, in one of two modes:
///
/// - Turn in place (`turning_radius` = 0): turn towards the next waypoint, then drive straight at
///   it with a small heading correction.
/// - Curvature following (`turning_radius` > 0, for the curvature-bounded plans): pure pursuit in
///   the manner of Nav2's regulated pure pursuit. The carrot is the path point `lookahead` metres
///   of arc length beyond the rover's projection on the path; the commanded curvature is that of
///   the circle through the rover, tangent to its heading, through the carrot (2 sin(alpha) / l),
///   clamped to 1 / turning_radius. On a straight line or an arc of the path with the rover on it,
///   that circle is the path itself, so the rover follows tangents and arcs exactly and never turns
///   in place; the speed is regulated by the turn-rate limit (v <= turn_rate / |curvature|) and by
///   the distance left.
///
/// Every period is shielded: the motion it would produce (the exact unicycle arc over dt, checked
/// as its chord widened by the arc's sagitta, i.e. the footprint swept along the arc) must keep the
/// footprint inside the certified region, else the speed is halved (up to 6 times; the curvature
/// is kept) and finally set to zero. Stopping never moves a disc footprint, so the rover can always
/// stop safely. O(1) per period (curvature mode: O(path points within 1 m ahead)) plus the
/// shield's test.

#include <functional>
#include <vector>

#include "saegt/core/types.hpp"

namespace saegt::control {

/// Parameters of the tracker.
struct TrackerParams {
  double speed = 0.5;                ///< m/s, > 0 (the rover's speed limit)
  double turn_rate = 1.0;            ///< rad/s, > 0 (the rover's turn-rate limit)
  double heading_tolerance = 0.05;   ///< rad; above it the rover turns in place, > 0
  double heading_gain = 2.0;         ///< 1/s, heading correction while driving, > 0
  double waypoint_tolerance = 0.02;  ///< m; a waypoint counts as reached within it, > 0
  /// m; > 0: curvature following with curvature at most 1 / turning_radius, >= 0
  double turning_radius = 0.0;
  double lookahead = 0.2;  ///< m, the pure-pursuit carrot distance, > 0
  /// rad: a rover without a turning radius that follows a smooth path starts rotating in place
  /// when the carrot is farther than this from its heading (until within heading_tolerance), > 0
  double rotate_to_heading = 0.785;
  /// @throws core::ConfigError naming `rover.<field>`.
  void validate() const;
};

using core::Pose2;

/// The pose after driving (v, omega) for dt (exact arc; the simulator's integration).
Pose2 predict_unicycle(const Pose2& pose, double v, double omega, double dt);

/// One period's command.
struct TrackerCommand {
  double v = 0.0;         ///< m/s
  double omega = 0.0;     ///< rad/s
  bool done = false;      ///< the last waypoint is reached
  bool shielded = false;  ///< the shield had to slow the rover down
};

/// Whether the motion from a to b (a straight chord, footprint radius widened by `extra`) keeps
/// the footprint inside the certified region.
using MotionCheck = std::function<bool(core::Vec2 a, core::Vec2 b, double extra)>;

/// Follows a polyline.
class PathTracker {
 public:
  /// @throws core::ConfigError for invalid parameters.
  explicit PathTracker(const TrackerParams& params);
  /// Starts following `path` (its first point is normally the rover's position). `smooth`: the
  /// path is G1 (tangents and arcs, as the exact planner's), so a rover that turns in place
  /// follows it by curvature too, rotating in place only where the path leaves at more than
  /// `rotate_to_heading` from its heading (Nav2's rotate-to-heading); otherwise (polylines with
  /// corners) it turns in place at every waypoint.
  void set_path(std::vector<core::Vec2> path, bool smooth = false);
  void clear() {
    path_.clear();
    next_ = 0;
  }
  bool active() const { return next_ < path_.size(); }
  const std::vector<core::Vec2>& path() const { return path_; }

  /// One control period.
  TrackerCommand step(const Pose2& pose, double dt, const MotionCheck& check);
  /// Distance from p to the rest of the path (the segment being driven and beyond), metres.
  double deviation(core::Vec2 p) const;
  /// Length of the rest of the path from p, metres.
  double remaining(core::Vec2 p) const;

 private:
  TrackerCommand step_turn_in_place(const Pose2& pose, double dt, const MotionCheck& check);
  TrackerCommand step_curvature(const Pose2& pose, double dt, const MotionCheck& check);

  TrackerParams params_;
  std::vector<core::Vec2> path_;
  bool smooth_ = false;    // set_path's flag
  bool rotating_ = false;  // rotating in place towards the carrot (smooth path, no radius)
  std::size_t next_ = 0;  // the waypoint being approached (curvature mode: the end of the piece
                          // holding the rover's projection)
};

}  // namespace saegt::control
