#include "saegt/explore/explorer.hpp"

#include <cmath>
#include <string>

#include "saegt/core/error.hpp"
#include "saegt/core/format.hpp"

namespace saegt::explore {

using core::CellIndex;
using core::format_number;

void ExplorerParams::validate() const {
  gp.validate();
  safety.validate();
  SAEGT_THROW_UNLESS(n_frontier >= 0, "n_frontier", std::to_string(n_frontier), "an integer >= 0");
  if (goal) {
    SAEGT_THROW_UNLESS(std::isfinite(goal->x), "goal[0]", format_number(goal->x),
                       "a finite number (metres)");
    SAEGT_THROW_UNLESS(std::isfinite(goal->y), "goal[1]", format_number(goal->y),
                       "a finite number (metres)");
  }
}

Explorer::Explorer(const core::Grid& grid, const ExplorerParams& params,
                   const std::vector<CellIndex>& initial_safe)
    : grid_(grid),
      params_((params.validate(), params)),
      gp_(grid, params.gp),
      safety_(grid, params.safety, initial_safe),
      selector_(grid, params.goal, params.n_frontier),
      a_(params.safety.confidence_scale()),
      c_defined_(params.c0 == InitialInterval::kPrior) {}

std::vector<CellIndex> Explorer::cells_of_points(const core::Grid& grid,
                                                 const std::vector<core::Vec2>& points,
                                                 const char* key) {
  std::vector<CellIndex> out;
  out.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto cell = grid.cell_of(points[i]);
    SAEGT_THROW_UNLESS(cell.has_value(), std::string(key) + "[" + std::to_string(i) + "]",
                       "[" + format_number(points[i].x) + ", " + format_number(points[i].y) + "]",
                       "a point inside the grid [" + format_number(grid.origin().x) + ", " +
                           format_number(grid.x_max()) + ") x [" + format_number(grid.origin().y) +
                           ", " + format_number(grid.y_max()) + ")");
    out.push_back(*cell);
  }
  return out;
}

std::pair<double, double> Explorer::confidence_interval(CellIndex k) const {
  const double mu = gp_.mean()[k];
  const double sd = gp_.stddev(k);
  return {mu - a_ * sd, mu + a_ * sd};
}

std::optional<Subgoal> Explorer::subgoal_unclaimed(const std::vector<core::Vec2>& claimed,
                                                   double spacing) const {
  if (claimed.empty() || t_ == 0) return subgoal_;
  auto s = selector_.select_unclaimed(safety_, claimed, spacing);
  return s ? s : subgoal_;
}

void Explorer::set_goal(std::optional<core::Vec2> goal) {
  params_.goal = goal;
  params_.validate();
  selector_.set_goal(goal, safety_);
  if (t_ > 0) {
    subgoal_ = selector_.select(safety_);
    last_.subgoal_index =
        subgoal_ ? std::optional<CellIndex>(subgoal_->index) : std::optional<CellIndex>();
  }
}

const std::optional<Subgoal>& Explorer::advance() {
  ++t_;
  safety_.begin_step();
  // Line 5: C_t = C_{t-1} ∩ c_{t-1}; only cells whose c changed (the operation is idempotent).
  if (c_defined_) {
    if (!c_applied_) {
      for (CellIndex k = 0; k < grid_.size(); ++k) {
        const auto [lo, hi] = confidence_interval(k);
        safety_.intersect(k, lo, hi);
      }
      c_applied_ = true;
    } else {
      for (CellIndex k : gp_.changed_cells()) {
        const auto [lo, hi] = confidence_interval(k);
        safety_.intersect(k, lo, hi);
      }
    }
    gp_.clear_changed_cells();
  }
  safety_.update_safe_set();  // line 6
  safety_.update_frontier();  // line 7
  selector_.sync(safety_);
  subgoal_ = selector_.select(safety_);  // lines 8-10
  last_.t = t_;
  last_.n_safe = safety_.safe_count();
  last_.n_frontier = safety_.frontier_count();
  last_.n_empty_intersections = safety_.empty_intersections();
  last_.subgoal_index =
      subgoal_ ? std::optional<CellIndex>(subgoal_->index) : std::optional<CellIndex>();
  return subgoal_;
}

ObserveResult Explorer::observe(const std::vector<gp::Measurement>& batch) {
  ObserveResult result;
  for (std::size_t i = 0; i < batch.size(); ++i) {
    if (gp_.add(batch[i]) == gp::AddStatus::kOk) {
      ++result.added;
    } else {
      ++skipped_;
      if (!result.degenerate_index) result.degenerate_index = i;
    }
  }
  c_defined_ = true;  // c_t is the GP interval from now on (line 14)
  return result;
}

}  // namespace saegt::explore
