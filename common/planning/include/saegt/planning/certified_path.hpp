#pragma once
/// @file
/// Shortest paths over certified cells whose every segment lies in the continuous certified
/// region (the scout's motion until the reactive controller of issue #4).

#include <optional>
#include <vector>

#include "saegt/core/grid.hpp"
#include "saegt/core/types.hpp"
#include "saegt/safety/certificate.hpp"
#include "saegt/safety/safe_set.hpp"

namespace saegt::planning {

/// A* over the cells of S (8-connected, Euclidean costs) whose connecting segments are covered by
/// `certificate`, from `from` to `to`, then shortcut greedily (a later waypoint replaces the next
/// one when the direct segment is covered too). The returned polyline starts at `from`, ends at
/// `to`, and every segment of it is covered by the certificate.
///
/// `from` and `to` join the graph through the cells of their 3x3 neighbourhoods whose centres
/// they reach by a covered segment. Returns nullopt when no such path exists.
/// Cost: O(|S| log |S|) node expansions, each testing up to 8 segments against the nearby discs.
/// Other agents a path keeps clear of: every segment stays at least body_radius + disc radius
/// + margin from every disc's centre (planning::clear_of). From a start already closer than
/// that to a disc (e.g. landed beside it), a path may not come any closer to it.
struct AgentClearance {
  std::vector<core::AgentDisc> discs;
  double body_radius = 0.0;  ///< metres, >= 0
  double margin = 0.0;       ///< metres, >= 0
  /// The clearance a path from `start` must respect (discs `start` is within shrunk to its
  /// present distance). O(discs).
  AgentClearance from(core::Vec2 start) const;
  /// Whether the segment [a, b] keeps clear of every disc. O(discs).
  bool clear(core::Vec2 a, core::Vec2 b) const;
};

class CertifiedPathPlanner {
 public:
  explicit CertifiedPathPlanner(const core::Grid& grid);

  /// @param agents when given, every segment of the path also keeps clear of them (see
  ///        AgentClearance, taken from `from`). Cost grows by O(discs) per edge.
  std::optional<std::vector<core::Vec2>> plan(const safety::SafetyMap& safety,
                                              const safety::Certificate& certificate,
                                              core::Vec2 from, core::Vec2 to,
                                              const AgentClearance* agents = nullptr);

 private:
  core::Grid grid_;
  // Edges proven covered stay covered (the certificate only grows): bit d of valid_[k] caches the
  // edge from k in direction d.
  std::vector<std::uint8_t> valid_;
  std::vector<double> g_;
  std::vector<core::CellIndex> parent_;
  std::vector<std::uint32_t> stamp_;
  std::uint32_t epoch_ = 0;
};

}  // namespace saegt::planning
