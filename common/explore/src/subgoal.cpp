#include "saegt/explore/subgoal.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace saegt::explore {

using core::CellIndex;

SubgoalSelector::SubgoalSelector(const core::Grid& grid, std::optional<core::Vec2> goal,
                                 int n_frontier)
    : grid_(grid), goal_(goal), n_frontier_(n_frontier) {
  if (!goal_) width_key_.assign(static_cast<std::size_t>(grid_.size()), 0.0);
}

double SubgoalSelector::goal_distance(CellIndex k) const {
  return std::hypot(grid_.centre_x(grid_.ix(k)) - goal_->x, grid_.centre_y(grid_.iy(k)) - goal_->y);
}

void SubgoalSelector::sync(const safety::SafetyMap& safety) {
  if (goal_) {
    for (CellIndex k : safety.frontier_removed()) by_distance_.erase({goal_distance(k), k});
    for (CellIndex k : safety.frontier_added()) by_distance_.insert({goal_distance(k), k});
    return;
  }
  for (CellIndex k : safety.frontier_removed()) by_width_.erase({width_key_[k], k});
  for (CellIndex k : safety.interval_changed()) {
    if (!safety.is_frontier(k)) continue;
    const double key = -safety.width(k);
    if (by_width_.erase({width_key_[k], k}) > 0) {
      width_key_[k] = key;
      by_width_.insert({key, k});
    }
  }
  for (CellIndex k : safety.frontier_added()) {
    width_key_[k] = -safety.width(k);
    by_width_.insert({width_key_[k], k});
  }
}

void SubgoalSelector::set_goal(std::optional<core::Vec2> goal, const safety::SafetyMap& safety) {
  goal_ = goal;
  by_distance_.clear();
  by_width_.clear();
  if (!goal_) width_key_.assign(static_cast<std::size_t>(grid_.size()), 0.0);
  for (CellIndex k = 0; k < static_cast<CellIndex>(grid_.size()); ++k) {
    if (!safety.is_frontier(k)) continue;
    if (goal_) {
      by_distance_.insert({goal_distance(k), k});
    } else {
      width_key_[k] = -safety.width(k);
      by_width_.insert({width_key_[k], k});
    }
  }
}

Subgoal SubgoalSelector::make(const core::Grid& grid, const safety::SafetyMap& safety, CellIndex k,
                              std::optional<double> dist) {
  Subgoal s;
  s.index = k;
  s.ix = grid.ix(k);
  s.iy = grid.iy(k);
  s.position = grid.centre(k);
  s.width = safety.width(k);
  s.dist_to_goal = dist;
  return s;
}

std::optional<Subgoal> SubgoalSelector::select(const safety::SafetyMap& safety) const {
  if (goal_) {
    if (n_frontier_ <= 0 || by_distance_.empty()) return std::nullopt;
    int taken = 0;
    double best_w = -std::numeric_limits<double>::infinity();
    const std::pair<double, CellIndex>* best = nullptr;
    for (const auto& entry : by_distance_) {
      if (taken++ == n_frontier_) break;
      const double w = safety.width(entry.second);
      if (best == nullptr || w > best_w) {
        best_w = w;
        best = &entry;
      }
    }
    return make(grid_, safety, best->second, best->first);
  }
  if (by_width_.empty()) return std::nullopt;
  return make(grid_, safety, by_width_.begin()->second, std::nullopt);
}

std::optional<Subgoal> SubgoalSelector::select_unclaimed(const safety::SafetyMap& safety,
                                                         const std::vector<core::Vec2>& claimed,
                                                         double spacing) const {
  if (claimed.empty()) return select(safety);
  const auto is_claimed = [&](CellIndex k) {
    const core::Vec2 c = grid_.centre(k);
    for (const core::Vec2& p : claimed) {
      if ((c - p).norm() <= spacing) return true;
    }
    return false;
  };
  if (goal_) {
    int taken = 0;
    double best_w = -std::numeric_limits<double>::infinity();
    const std::pair<double, CellIndex>* best = nullptr;
    for (const auto& entry : by_distance_) {
      if (taken == n_frontier_) break;
      if (is_claimed(entry.second)) continue;
      ++taken;
      const double w = safety.width(entry.second);
      if (best == nullptr || w > best_w) {
        best_w = w;
        best = &entry;
      }
    }
    if (best == nullptr) return std::nullopt;
    return make(grid_, safety, best->second, best->first);
  }
  for (const auto& entry : by_width_) {
    if (!is_claimed(entry.second)) return make(grid_, safety, entry.second, std::nullopt);
  }
  return std::nullopt;
}

std::optional<Subgoal> SubgoalSelector::select_brute_force(const safety::SafetyMap& safety,
                                                           std::optional<core::Vec2> goal,
                                                           int n_frontier) {
  const core::Grid& grid = safety.grid();
  std::vector<CellIndex> g = safety.frontier_cells();  // increasing index
  if (g.empty()) return std::nullopt;
  if (!goal) {
    CellIndex best = g.front();
    for (CellIndex k : g) {
      if (safety.width(k) > safety.width(best)) best = k;
    }
    return make(grid, safety, best, std::nullopt);
  }
  std::vector<std::pair<double, CellIndex>> order;
  for (CellIndex k : g) {
    const core::Vec2 c = grid.centre(k);
    order.push_back({std::hypot(c.x - goal->x, c.y - goal->y), k});
  }
  std::sort(order.begin(), order.end());
  const std::size_t n =
      std::min<std::size_t>(static_cast<std::size_t>(std::max(n_frontier, 0)), order.size());
  if (n == 0) return std::nullopt;
  std::size_t best = 0;
  for (std::size_t i = 1; i < n; ++i) {
    if (safety.width(order[i].second) > safety.width(order[best].second)) best = i;
  }
  return make(grid, safety, order[best].second, order[best].first);
}

}  // namespace saegt::explore
