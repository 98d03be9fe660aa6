#pragma once
/// @file
/// The exact shortest path of a disc footprint inside the certified polygons (R², no OMPL).
///
/// A shortest path of a disc of radius r among polygonal obstacles is a chain of straight
/// segments tangent to the circles of radius r around the region's reflex vertices (the convex
/// corners of the obstacles), joined by arcs of those circles (the boundary of the region eroded by
/// r has exactly these arcs around the reflex vertices). The search is A* over that tangent graph:
///
/// - Nodes: the start and the goal (points) and, for every reflex vertex v of the polygon that
///   holds the start, the circle of radius ρ = r + `clearance` around v, wrapped either
///   counter-clockwise (v on the path's left) or clockwise. A state is (circle, orientation,
///   arrival angle): where the path arrives decides how much arc it must follow before it leaves.
/// - Edges: from a state, one arc of its circle in its orientation, then the tangent segment to
///   another circle (4 tangents per pair of circles, 2 per point and circle). A tangent point must
///   lie in its vertex's normal cone (between the outward normals of the two edges at v), else the
///   segment would cut into the obstacle corner or not be taut; an arc never leaves the cone.
/// - Validity: each segment and each arc piece is checked with FootprintRegion::contains_capsule
///   (the footprint swept along it keeps radius r from every edge). An arc is driven as its
///   circumscribed polygon (pieces tangent to the circle, at most `arc_step` rad each), so the
///   checked pieces are the returned ones and never come closer to v than ρ.
/// - Dominance: a state arriving at a circle no later (in its orientation) than another and
///   shorter by at least the arc between them replaces it; A* with the Euclidean distance to the
///   goal (consistent) returns the first goal state popped.
///
/// Disc obstacles (other agents) add circles of radius footprint + disc radius + clearance, wrapped
/// either way with no cone; every piece must keep clear of them too.
///
/// With a turning radius the same search yields a curvature-bounded, forward-only path (see
/// ShortestPathParams::turning_radius).
///
/// Exactness: the length differs from the true optimum only by the clearance (about `clearance` x
/// the total turning angle) and the circumscribed arcs (a factor tan(s/2)/(s/2) on arc length, s
/// the piece angle: 1.0008 at 0.1 rad). With r = 0 the circles shrink to the clearance and the
/// result is the visibility-graph shortest path.
///
/// Cost: O(E) setup; per expanded state O(R) tangent computations (R reflex vertices) and a
/// capsule check for each tangent that would improve its target, O(edges near the segment) each.
/// The number of expanded states is O(R²) in the worst case and close to the number of vertices
/// the path's ellipse of uncertainty holds in practice.

#include <vector>

#include "saegt/core/types.hpp"
#include "saegt/planning/footprint_region.hpp"

namespace saegt::planning {

/// Parameters of the exact planner.
struct ShortestPathParams {
  /// Extra radius of the vertex circles over the footprint radius, metres, in (0, 0.01]: the path
  /// keeps this much more than the footprint radius from every reflex vertex, so that rounding
  /// never puts a tangent segment on the boundary.
  double clearance = 1e-6;
  double arc_step = 0.1;  ///< largest angle of one circumscribed arc piece, rad, in (0, 0.5]
  /// > 0: a forward-only path of curvature at most 1 / turning_radius (metres): the vertex circles
  /// get radius max(r, turning_radius) + clearance, and the path leaves the start heading
  /// `start_heading` (rad) along one of its two turning circles. The result is the shortest such
  /// path of this form (tangents and arcs), a valid Reeds-Shepp path without reversals; it is not
  /// the Dubins optimum when the best motion would leave a vertex circle's normal cone.
  double turning_radius = 0.0;
  double start_heading = 0.0;
  /// @throws core::ConfigError naming `rover.<field>`.
  void validate() const;
};

/// Whether the footprint of `region` swept along [a, b] keeps clear of every disc of
/// `obstacles` (distance from the segment to the centre >= footprint radius + disc radius +
/// `extra`). O(obstacles).
bool clear_of(const std::vector<core::AgentDisc>& obstacles, double footprint_radius, core::Vec2 a,
              core::Vec2 b, double extra = 0.0);

/// The answer of shortest_path().
struct ShortestPath {
  bool found = false;
  std::vector<core::Vec2> path;  ///< start, tangent points and arc pieces, goal
  double length = 0.0;           ///< metres, of `path` as returned
  long expanded = 0;             ///< states expanded
  long checks = 0;               ///< segment and arc validity checks
};

/// The shortest path of `region`'s footprint from `start` to `goal` (both centres of valid
/// footprints in the same polygon; otherwise `found` is false). @throws core::ConfigError for
/// invalid parameters.
ShortestPath shortest_path(const FootprintRegion& region, core::Vec2 start, core::Vec2 goal,
                           const ShortestPathParams& params = {},
                           const std::vector<core::AgentDisc>& obstacles = {});

}  // namespace saegt::planning
