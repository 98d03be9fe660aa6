#pragma once
/// @file
/// The always-safe reactive step ("variant B" of reactive-navigation.md §6) in physical space:
/// the local free space LF(x) = W ∩ ⋂_i {q : (q - m_i)·(π_i - x) <= 0}, with π_i the point of
/// convex obstacle piece K_i closest to x and m_i = (x + π_i)/2, is convex, contains x and misses
/// every piece; moving towards the projection of the goal onto LF with gain k and k·dt <= 1 stays
/// inside LF. A shield accepts a step only when the whole segment x -> x + v dt lies strictly
/// inside the certified polygon P (exact predicates), halving it otherwise.

#include <vector>

#include "saegt/core/types.hpp"
#include "saegt/geometry/cell_region.hpp"
#include "saegt/geometry/certified_region.hpp"

namespace saegt::control {

/// A convex polygon, counter-clockwise, metres.
using ConvexPolygon = core::Ring;

/// The half-plane {q : n·q <= c}.
struct HalfPlane {
  core::Vec2 n;
  double c = 0.0;
};

/// Intersection of a convex polygon with a half-plane (Sutherland-Hodgman). O(vertices).
ConvexPolygon clip(const ConvexPolygon& polygon, const HalfPlane& half_plane);

/// The point of a convex polygon closest to x (x itself when inside). O(vertices).
core::Vec2 closest_point(const ConvexPolygon& polygon, core::Vec2 x);

/// Whether x is inside or on the convex polygon.
bool contains(const ConvexPolygon& polygon, core::Vec2 x);

/// LF(x) for a workspace box and convex obstacle pieces. Empty when x lies inside a piece.
/// O(pieces * LF vertices).
ConvexPolygon local_free_space(core::Vec2 x, const geometry::Box& workspace,
                               const std::vector<ConvexPolygon>& pieces);

/// The safety shield: the largest of v, v/2, v/4, ... (at most `max_halvings` halvings) whose
/// whole step, the segment [x, x + v dt], lies strictly inside `safe`
/// (geometry::segment_strictly_inside: an end point inside is not enough, a step may cut an
/// inward corner). Returns the halvings used, or -1 when every try was refused (then `velocity`
/// is zero). O(tries * |safe|).
int shield(core::Vec2 x, double dt, const geometry::PolygonWithHoles& safe, int max_halvings,
           core::Vec2& velocity);

/// Parameters of the fallback controller.
struct FallbackParams {
  double gain = 1.0;            ///< k, 1/s; k * dt must be <= 1
  double max_speed = 0.5;       ///< m/s, > 0
  int max_shield_halvings = 6;  ///< halvings before the step is refused (zero velocity)
};

/// One control period.
struct StepResult {
  core::Vec2 velocity;      ///< m/s, to apply for dt
  int shield_halvings = 0;  ///< halvings the shield needed
  bool refused = false;     ///< no safe step was found (velocity is zero)
  ConvexPolygon local_free_space;
};

/// u = -k (x - Π_LF(goal)), saturated to max_speed keeping its direction, then shielded against
/// `safe` (the whole step must lie strictly inside it). O(pieces * LF vertices + P vertices per
/// try).
StepResult fallback_step(core::Vec2 x, core::Vec2 goal, double dt, const geometry::Box& workspace,
                         const std::vector<ConvexPolygon>& pieces,
                         const geometry::PolygonWithHoles& safe, const FallbackParams& params);

}  // namespace saegt::control
