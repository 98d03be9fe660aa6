#pragma once
/// @file
/// SAEGT (Algorithm 1 of the paper) as one object that is stepped by its owner.
///
/// ```
/// Explorer ex(grid, params, initial_safe);
/// for each time step:
///   auto subgoal = ex.advance();   // lines 5-10: C_t, S_t, G_t, subgoal x_t
///   ... move to the subgoal, measure ...
///   ex.observe(batch);             // lines 12-14: add the batch to the GP, c_t for all cells
/// ex.advance();                    // the final state t = T + 1 uses every measurement
/// ```
/// No I/O, no clock, no randomness: the same inputs give the same state.
///
/// Cost of one advance() after observe(): O(cells whose posterior changed) for the intervals,
/// plus the safe-set and frontier costs of safety::SafetyMap, plus O(changes * log |G|) for the
/// subgoal structures; observe() costs what GpMap::add() costs per measurement. The one exception
/// is the first advance() after the first observe(): c changes from R to the GP interval on every
/// cell, an O(|D|) pass.

#include <cstddef>
#include <optional>
#include <vector>

#include "saegt/core/grid.hpp"
#include "saegt/explore/subgoal.hpp"
#include "saegt/gp/gp_map.hpp"
#include "saegt/gp/measurement.hpp"
#include "saegt/safety/safe_set.hpp"

namespace saegt::explore {

/// What c_0 is (Algorithm 1 line 3 says R; `kPrior` uses the GP prior interval, a reference
/// option).
enum class InitialInterval { kReals, kPrior };

/// Parameters of one exploration.
struct ExplorerParams {
  gp::GpMapParams gp;              ///< GP hyperparameters and truncation tolerance
  safety::SafetyParams safety;     ///< beta, L, h, modes
  std::optional<core::Vec2> goal;  ///< mission goal (metres) or nullopt: goal-free
  int n_frontier = 10;             ///< nearest frontier cells considered, >= 0
  InitialInterval c0 = InitialInterval::kReals;

  /// @throws core::ConfigError naming the field (`n_frontier`, `goal`, `kernel.*`, ...).
  void validate() const;
};

/// Summary of one time step (the reference's `history` entry).
struct StepSummary {
  int t = 0;                              ///< time step, 1-based
  std::size_t n_safe = 0;                 ///< |S_t|
  std::size_t n_frontier = 0;             ///< |G_t|
  std::size_t n_empty_intersections = 0;  ///< cells whose C_{t-1} ∩ c_{t-1} was empty
  std::optional<core::CellIndex> subgoal_index;
};

/// Result of observe().
struct ObserveResult {
  std::size_t added = 0;                        ///< measurements added to the GP
  std::optional<std::size_t> degenerate_index;  ///< first measurement of the batch that was
                                                ///< skipped as degenerate (see GpMap::add)
  explicit operator bool() const { return !degenerate_index.has_value(); }
};

/// Algorithm 1, stepped.
class Explorer {
 public:
  /// @param initial_safe S_0 as flat cell indices (non-empty, in range).
  /// @throws core::ConfigError for invalid parameters or S_0.
  Explorer(const core::Grid& grid, const ExplorerParams& params,
           const std::vector<core::CellIndex>& initial_safe);

  /// S_0 from points: the cell containing each point.
  /// @throws core::ConfigError naming `<key>[i]` when a point is outside the grid.
  static std::vector<core::CellIndex> cells_of_points(const core::Grid& grid,
                                                      const std::vector<core::Vec2>& points,
                                                      const char* key = "initial_safe");

  /// Lines 5-10 for t = t() + 1. Returns the subgoal x_t (nullopt: no frontier).
  const std::optional<Subgoal>& advance();
  /// Continues towards another goal (a mission's next waypoint): the safe set, the GP and the
  /// frontier are goal-independent; only the subgoal choice (lines 8-10) changes, and the current
  /// subgoal is chosen again for the new goal. O(grid cells + |G| log |G|).
  void set_goal(std::optional<core::Vec2> goal);

  /// Lines 12-14: adds a batch (possibly empty) of measurements observed in one step. Degenerate
  /// measurements (see GpMap::add) are skipped and counted; the result names the first.
  /// @pre every position and value is finite.
  ObserveResult observe(const std::vector<gp::Measurement>& batch);

  int t() const { return t_; }
  const std::optional<Subgoal>& subgoal() const { return subgoal_; }
  /// A fleet scout's subgoal: lines 8-10 without the frontier cells within `spacing` metres of
  /// the other scouts' subgoals `claimed` (SubgoalSelector::select_unclaimed). When every
  /// candidate is claimed, subgoal() (sharing a subgoal beats stopping early). Empty `claimed`
  /// gives subgoal(); the exact Algorithm 1 state is untouched. Cost: select_unclaimed.
  std::optional<Subgoal> subgoal_unclaimed(const std::vector<core::Vec2>& claimed,
                                           double spacing) const;
  const StepSummary& last_step() const { return last_; }
  const gp::GpMap& gp() const { return gp_; }
  const safety::SafetyMap& safety() const { return safety_; }
  const ExplorerParams& params() const { return params_; }
  const core::Grid& grid() const { return grid_; }
  std::size_t measurements() const { return gp_.num_measurements(); }
  std::size_t skipped_measurements() const { return skipped_; }

  /// The confidence interval c(x) = [mu - a sigma, mu + a sigma] of cell k from the current GP.
  std::pair<double, double> confidence_interval(core::CellIndex k) const;

 private:
  core::Grid grid_;
  ExplorerParams params_;
  gp::GpMap gp_;
  safety::SafetyMap safety_;
  SubgoalSelector selector_;
  double a_;
  bool c_defined_;          // false while c = R (before the first observe with c0 = R)
  bool c_applied_ = false;  // the first full pass of line 5 has been done
  int t_ = 0;
  std::size_t skipped_ = 0;
  std::optional<Subgoal> subgoal_;
  StepSummary last_;
};

}  // namespace saegt::explore
