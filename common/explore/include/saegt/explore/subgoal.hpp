#pragma once
/// @file
/// Frontier subgoal selection (paper Sec. IV-A, Algorithm 1 lines 8-10), kept incrementally.
///
/// With a goal: sort G_t by (distance to goal, flat index), keep the first n, take the largest
/// width `w = u - l`; ties go to the earlier cell in that order. Goal-free: the largest width over
/// all of G_t, lowest flat index on ties. G_t empty (or n = 0): no subgoal.

#include <optional>
#include <set>
#include <utility>
#include <vector>

#include "saegt/core/grid.hpp"
#include "saegt/core/types.hpp"
#include "saegt/safety/safe_set.hpp"

namespace saegt::explore {

/// The selected sampling point x_t.
struct Subgoal {
  core::CellIndex index = 0;  ///< flat index of the cell
  int ix = 0;
  int iy = 0;
  core::Vec2 position;                 ///< cell centre, metres
  double width = 0.0;                  ///< u - l at the cell (units of f)
  std::optional<double> dist_to_goal;  ///< centre-to-goal distance, metres (nullopt: goal-free)
};

/// Keeps G_t ordered for subgoal queries. Update it after each SafetyMap::update_frontier() with
/// sync(); select() then costs O(n) with a goal and O(1) goal-free; sync() costs
/// O((frontier changes + interval changes) log |G|).
class SubgoalSelector {
 public:
  /// @param goal        the mission goal, or nullopt for goal-free exploration
  /// @param n_frontier  number of nearest frontier cells considered (>= 0)
  SubgoalSelector(const core::Grid& grid, std::optional<core::Vec2> goal, int n_frontier);

  /// Applies the last step's frontier additions/removals and width changes.
  void sync(const safety::SafetyMap& safety);

  /// Switches to another goal (a mission with waypoints): re-keys the whole of G_t from
  /// `safety`. O(grid cells + |G| log |G|).
  void set_goal(std::optional<core::Vec2> goal, const safety::SafetyMap& safety);

  /// Lines 8-10 on the current G_t.
  std::optional<Subgoal> select(const safety::SafetyMap& safety) const;
  /// Lines 8-10 on G_t without the cells whose centres lie within `spacing` metres (>= 0) of a
  /// point of `claimed` (a fleet's other scouts' subgoals): with a goal, the n nearest of the
  /// remaining cells, the widest of them; goal-free, the widest remaining cell. Empty `claimed`
  /// gives select(). O((n + skipped cells) |claimed|) with a goal, O((1 + skipped) |claimed|)
  /// goal-free.
  std::optional<Subgoal> select_unclaimed(const safety::SafetyMap& safety,
                                          const std::vector<core::Vec2>& claimed,
                                          double spacing) const;

  /// Same choice by sorting all of G_t from scratch (reference for tests). O(|G| log |G|).
  static std::optional<Subgoal> select_brute_force(const safety::SafetyMap& safety,
                                                   std::optional<core::Vec2> goal, int n_frontier);

 private:
  double goal_distance(core::CellIndex k) const;
  static Subgoal make(const core::Grid& grid, const safety::SafetyMap& safety, core::CellIndex k,
                      std::optional<double> dist);

  core::Grid grid_;
  std::optional<core::Vec2> goal_;
  int n_frontier_;
  std::set<std::pair<double, core::CellIndex>> by_distance_;  // with a goal
  std::set<std::pair<double, core::CellIndex>> by_width_;     // goal-free: (-width, index)
  std::vector<double> width_key_;                             // goal-free: stored -width
};

}  // namespace saegt::explore
