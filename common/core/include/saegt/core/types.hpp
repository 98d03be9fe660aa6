#pragma once
/// @file
/// Basic value types shared by every module. SI units throughout (metres, seconds, radians).

#include <cmath>
#include <cstdint>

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

/// Flat, row-major cell index `k = iy * nx + ix` (x fastest), the order of every per-cell array.
using CellIndex = std::int32_t;

/// Simulated time in nanoseconds since the start of a mission (injected, never the wall clock).
using SimTime = std::int64_t;

}  // namespace saegt::core
