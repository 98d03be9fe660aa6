#pragma once
/// @file
/// Basic value types shared by every module. SI units throughout (metres, seconds, radians).

#include <cmath>
#include <cstdint>
#include <vector>

namespace saegt::core {

/// A point or vector in the plane, metres.
struct Vec2 {
  double x = 0.0;  ///< metres
  double y = 0.0;  ///< metres

  constexpr Vec2() = default;
  constexpr Vec2(double x_in, double y_in) : x(x_in), y(y_in) {}

  constexpr Vec2 operator+(const Vec2& o) const { return {x + o.x, y + o.y}; }
  constexpr Vec2 operator-(const Vec2& o) const { return {x - o.x, y - o.y}; }
  constexpr Vec2 operator*(double s) const { return {x * s, y * s}; }
  constexpr bool operator==(const Vec2& o) const { return x == o.x && y == o.y; }
  /// Euclidean norm, metres.
  double norm() const { return std::hypot(x, y); }
  /// Squared Euclidean norm, m^2.
  constexpr double squared_norm() const { return x * x + y * y; }
};

/// A planar pose: a position and a heading (the rover's, a planner's state).
struct Pose2 {
  Vec2 p;
  double theta = 0.0;  ///< rad, counter-clockwise from +x
};

/// Another agent as an obstacle: a disc of `radius` at `position` that moves at most `max_speed`.
struct AgentDisc {
  Vec2 position;
  double radius = 0.0;     ///< m, >= 0
  double max_speed = 0.0;  ///< m/s, >= 0
  /// The agent ranks before the one told of it (a fleet's earlier scout): when the two hold
  /// each other up, the later one gives way (ScoutMission).
  bool precedes = false;
};

/// An open chain of points (a path), metres.
using Polyline = std::vector<Vec2>;
/// A closed chain of points, the closing edge implicit (a polygon boundary), metres.
using Ring = std::vector<Vec2>;

/// Length of a polyline, metres. O(n).
inline double polyline_length(const Polyline& path) {
  double len = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) len += (path[i] - path[i - 1]).norm();
  return len;
}

/// Length of the polyline through the poses' positions, metres. O(n).
inline double polyline_length(const std::vector<Pose2>& path) {
  double len = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) len += (path[i].p - path[i - 1].p).norm();
  return len;
}

/// Flat, row-major cell index `k = iy * nx + ix` (x fastest), the order of every per-cell array.
using CellIndex = std::int32_t;

/// Simulated time in nanoseconds since the start of a mission (injected, never the wall clock).
using SimTime = std::int64_t;

}  // namespace saegt::core
