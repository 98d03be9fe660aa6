#include "saegt/planning/certified_path.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <queue>

#include "saegt/planning/shortest_path.hpp"

namespace saegt::planning {

using core::CellIndex;
using core::Vec2;

namespace {
constexpr int kDx[8] = {1, -1, 0, 0, 1, 1, -1, -1};
constexpr int kDy[8] = {0, 0, 1, -1, 1, -1, 1, -1};
}  // namespace

AgentClearance AgentClearance::from(Vec2 start) const {
  AgentClearance out{discs, body_radius, margin};
  for (auto& d : out.discs) {
    // Already closer than the clearance (e.g. landed side by side): no closer than now.
    const double now = (d.position - start).norm();
    if (now < body_radius + d.radius + margin) d.radius = std::max(0.0, now - body_radius - margin);
  }
  return out;
}

bool AgentClearance::clear(Vec2 a, Vec2 b) const {
  return clear_of(discs, body_radius, a, b, margin);
}

CertifiedPathPlanner::CertifiedPathPlanner(const core::Grid& grid) : grid_(grid) {
  const std::size_t n = static_cast<std::size_t>(grid_.size());
  valid_.assign(n, 0);
  g_.assign(n, 0.0);
  parent_.assign(n, -1);
  stamp_.assign(n, 0);
}

std::optional<std::vector<Vec2>> CertifiedPathPlanner::plan(const safety::SafetyMap& safety,
                                                            const safety::Certificate& cert,
                                                            Vec2 from, Vec2 to,
                                                            const AgentClearance* agents_in) {
  if (!cert.contains(from) || !cert.contains(to)) return std::nullopt;
  const AgentClearance agents = agents_in ? agents_in->from(from) : AgentClearance{};
  auto ok = [&](Vec2 a, Vec2 b) { return cert.covers_segment(a, b) && agents.clear(a, b); };
  if (!agents.clear(to, to)) return std::nullopt;
  if (ok(from, to)) return std::vector<Vec2>{from, to};
  const auto from_cell = grid_.cell_of(from);
  const auto to_cell = grid_.cell_of(to);
  if (!from_cell || !to_cell) return std::nullopt;

  ++epoch_;
  using Item = std::pair<double, CellIndex>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
  auto heuristic = [&](CellIndex k) { return (grid_.centre(k) - to).norm(); };
  auto touch = [&](CellIndex k, double g, CellIndex parent) {
    if (stamp_[k] == epoch_ && g_[k] <= g) return;
    stamp_[k] = epoch_;
    g_[k] = g;
    parent_[k] = parent;
    open.push({g + heuristic(k), k});
  };
  // Entry: cells around `from` reachable by a covered segment.
  for (int dy = -1; dy <= 1; ++dy) {
    for (int dx = -1; dx <= 1; ++dx) {
      const int ix = grid_.ix(*from_cell) + dx, iy = grid_.iy(*from_cell) + dy;
      if (!grid_.in_bounds(ix, iy)) continue;
      const CellIndex k = grid_.index(ix, iy);
      if (!safety.is_safe(k)) continue;
      if (ok(from, grid_.centre(k))) touch(k, (grid_.centre(k) - from).norm(), -1);
    }
  }
  // Exit: cells around `to` from which `to` is reachable.
  std::vector<CellIndex> exits;
  for (int dy = -1; dy <= 1; ++dy) {
    for (int dx = -1; dx <= 1; ++dx) {
      const int ix = grid_.ix(*to_cell) + dx, iy = grid_.iy(*to_cell) + dy;
      if (!grid_.in_bounds(ix, iy)) continue;
      const CellIndex k = grid_.index(ix, iy);
      if (safety.is_safe(k) && ok(grid_.centre(k), to)) exits.push_back(k);
    }
  }
  if (exits.empty()) return std::nullopt;
  CellIndex reached = -1;
  double best_total = std::numeric_limits<double>::infinity();
  while (!open.empty()) {
    const auto [f, k] = open.top();
    open.pop();
    if (f > best_total) break;
    if (f - heuristic(k) > g_[k] + 1e-12) continue;  // stale entry
    for (CellIndex e : exits) {
      if (e == k) {
        const double total = g_[k] + (grid_.centre(k) - to).norm();
        if (total < best_total) {
          best_total = total;
          reached = k;
        }
      }
    }
    const int ix = grid_.ix(k), iy = grid_.iy(k);
    for (int d = 0; d < 8; ++d) {
      const int jx = ix + kDx[d], jy = iy + kDy[d];
      if (!grid_.in_bounds(jx, jy)) continue;
      const CellIndex j = grid_.index(jx, jy);
      if (!safety.is_safe(j)) continue;
      if (!(valid_[k] & (1u << d))) {
        if (!cert.covers_segment(grid_.centre(k), grid_.centre(j))) continue;
        valid_[k] |= static_cast<std::uint8_t>(1u << d);
      }
      if (!agents.discs.empty() && !agents.clear(grid_.centre(k), grid_.centre(j))) continue;
      touch(j, g_[k] + grid_.resolution() * ((d < 4) ? 1.0 : std::sqrt(2.0)), k);
    }
  }
  if (reached < 0) return std::nullopt;
  std::vector<Vec2> path{to};
  for (CellIndex k = reached; k >= 0; k = parent_[k]) path.push_back(grid_.centre(k));
  path.push_back(from);
  std::reverse(path.begin(), path.end());
  // Greedy shortcutting: from each kept point, jump to the farthest later point in view.
  std::vector<Vec2> out{path.front()};
  std::size_t i = 0;
  while (i + 1 < path.size()) {
    std::size_t j = path.size() - 1;
    while (j > i + 1 && !ok(path[i], path[j])) --j;
    out.push_back(path[j]);
    i = j;
  }
  return out;
}

}  // namespace saegt::planning
