#include "saegt/safety/safe_set.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "saegt/core/error.hpp"
#include "saegt/core/format.hpp"
#include "saegt/core/target_clones.hpp"

namespace saegt::safety {

using core::CellIndex;
using core::format_number;

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace

double SafetyParams::confidence_scale() const {
  return beta_convention == BetaConvention::kSqrt ? std::sqrt(beta) : beta;
}

void SafetyParams::validate() const {
  SAEGT_THROW_UNLESS(std::isfinite(beta) && beta >= 0.0, "beta", format_number(beta),
                     "a finite number >= 0");
  SAEGT_THROW_UNLESS(std::isfinite(lipschitz) && lipschitz >= 0.0, "L", format_number(lipschitz),
                     "a finite number >= 0 (units of f per metre)");
  SAEGT_THROW_UNLESS(std::isfinite(h), "h", format_number(h), "a finite number");
}

SafetyMap::SafetyMap(const core::Grid& grid, const SafetyParams& params,
                     const std::vector<CellIndex>& initial_safe)
    : grid_(grid), params_(params) {
  params_.validate();
  SAEGT_THROW_UNLESS(!initial_safe.empty(), "initial_safe", "[]", "at least one cell");
  const std::size_t n = static_cast<std::size_t>(grid_.size());
  lo_.assign(n, -kInf);
  hi_.assign(n, kInf);
  safe_flag_.assign(n, 0);
  frontier_flag_.assign(n, 0);
  initial_flag_.assign(n, 0);
  changed_flag_.assign(n, 0);
  empty_flag_.assign(n, 0);
  stamp_.assign(n, 0);
  painted_q_.assign(n, -1);
  witness_.assign(n, -1);
  dependents_.resize(n);
  safe_bits_ = CellBitset(grid_.nx(), grid_.ny());
  frontier_bits_ = CellBitset(grid_.nx(), grid_.ny());
  for (std::size_t i = 0; i < initial_safe.size(); ++i) {
    const CellIndex k = initial_safe[i];
    SAEGT_THROW_UNLESS(k >= 0 && k < grid_.size(), "initial_safe[" + std::to_string(i) + "]",
                       std::to_string(k),
                       "a flat cell index in [0, " + std::to_string(grid_.size() - 1) + "]");
    initial_flag_[k] = 1;
  }
  for (CellIndex k = 0; k < grid_.size(); ++k) {
    if (!initial_flag_[k]) continue;
    lo_[k] = params_.h;  // C_0 = [h, inf) on S_0
    safe_flag_[k] = 1;
    safe_bits_.set(grid_.ix(k), grid_.iy(k));
    safe_cells_.push_back(k);
    pending_sources_.push_back(k);
  }
}

void SafetyMap::begin_step() {
  for (CellIndex k : changed_) changed_flag_[k] = 0;
  changed_.clear();
  newly_safe_.clear();
  frontier_added_.clear();
  frontier_removed_.clear();
}

void SafetyMap::intersect(CellIndex k, double c_lo, double c_hi) {
  const double l0 = lo_[k], u0 = hi_[k];
  const bool empty = std::max(l0, c_lo) > std::min(u0, c_hi);
  double l1, u1;
  if (params_.empty_intersection == EmptyIntersection::kClamp) {
    l1 = std::max(l0, std::min(c_lo, u0));
    u1 = std::min(u0, std::max(c_hi, l1));
  } else {
    l1 = std::max(l0, c_lo);
    u1 = std::min(u0, c_hi);
  }
  if (empty != static_cast<bool>(empty_flag_[k])) {
    empty_flag_[k] = empty;
    if (empty) {
      ++empty_count_;
    } else {
      --empty_count_;
    }
  }
  lo_[k] = l1;
  hi_[k] = u1;
  if ((l1 > l0 || u1 < u0) && !changed_flag_[k]) {
    changed_flag_[k] = 1;
    changed_.push_back(k);
  }
}

int SafetyMap::max_offset_cells(double value) const {
  const int whole = std::max(grid_.nx(), grid_.ny());
  const double L = params_.lipschitz;
  if (!(L > 0.0) || value == kInf) return whole;
  const double cells = value / L / grid_.resolution();
  if (!(cells < whole)) return whole;
  return static_cast<int>(std::floor(cells)) + 1;
}

// The largest dix with pred(distance of (dix, dy)) (at most nx), or -1; rho_cells is the radius
// pred's threshold gives, in cells (a first guess, corrected by pred itself).
template <typename Pred>
int SafetyMap::half_width(double rho_cells, int dy, Pred&& pred) const {
  const int nx = grid_.nx();
  if (rho_cells == kInf) return nx;
  const double rem = rho_cells * rho_cells - static_cast<double>(dy) * dy;
  // Clamped before the conversion: rho may be far beyond any int (a huge value over a tiny L),
  // and converting such a double to int is undefined (found by fuzz_replay).
  const double r = rem > 0.0 ? std::floor(std::sqrt(rem)) : 0.0;
  int m = r < static_cast<double>(nx) ? static_cast<int>(r) : nx;
  while (m < nx && pred(grid_.offset_distance(m + 1, dy))) ++m;
  while (m >= 0 && !pred(grid_.offset_distance(m, dy))) --m;
  return m;
}

// Visits, row by row, the span of cells (dix, diy) around (cx, cy) where pred(distance) holds;
// pred must be monotone (true up to some distance). Rows are visited from diy = 0 outward.
// visit(iy, lo, hi) returns true to stop early; scan_disc returns whether it stopped.
template <typename Pred, typename Visit>
bool SafetyMap::scan_disc(int cx, int cy, double value, Pred&& pred, Visit&& visit) const {
  if (!pred(0.0)) return false;
  const int R = max_offset_cells(value);
  const double L = params_.lipschitz;
  const double rho_cells = (L > 0.0 && value != kInf) ? value / L / grid_.resolution() : kInf;
  const int nx = grid_.nx(), ny = grid_.ny();
  for (int step = 0; step <= 2 * R; ++step) {
    const int dy = (step & 1) ? (step + 1) / 2 : -(step / 2);
    const int iy = cy + dy;
    if (iy < 0 || iy >= ny) continue;
    const int m = half_width(rho_cells, dy, pred);
    if (m < 0) continue;
    const int lo = std::max(0, cx - m), hi = std::min(nx - 1, cx + m);
    if (lo > hi) continue;
    if (visit(iy, lo, hi)) return true;
  }
  return false;
}

void SafetyMap::paint_from(CellIndex source, std::vector<CellIndex>& added) {
  const double l = lo_[source], h = params_.h, L = params_.lipschitz;
  auto pred = [l, h, L](double d) { return (l - L * d) - h >= 0.0; };
  // The disc is {(i, j) : pred(res sqrt(i^2 + j^2))}; pred is monotone in q = i^2 + j^2, so the
  // disc is unchanged unless the next q beyond the painted one now passes.
  constexpr std::int64_t kAll = std::numeric_limits<std::int64_t>::max();
  std::int64_t& painted = painted_q_[source];
  if (painted == kAll) return;
  const double res = grid_.resolution();
  if (painted >= 0 && !pred(res * std::sqrt(static_cast<double>(painted + 1)))) return;
  if (!pred(0.0)) return;
  if (!(L > 0.0)) {
    painted = kAll;
  } else {
    const double rc = (l - h) / L / res;
    const double cap = 4.0 * (static_cast<double>(grid_.nx()) * grid_.nx() +
                              static_cast<double>(grid_.ny()) * grid_.ny());
    if (!(rc * rc < cap)) {
      painted = kAll;  // the disc covers the whole grid
    } else {
      // The largest q with pred(res sqrt(q)), from the estimate rc^2. pred is monotone in the
      // distance, so the search upwards gallops and then bisects: with a tiny L, l - L d rounds
      // to l far beyond rc, and stepping q by one took ~1e12 steps (found by fuzz_replay). A q
      // beyond `cap` covers the whole grid. O(log cap) evaluations of pred.
      const auto passes = [&](std::int64_t x) {
        return pred(res * std::sqrt(static_cast<double>(x)));
      };
      const auto cap_q = static_cast<std::int64_t>(cap);
      std::int64_t q = static_cast<std::int64_t>(std::floor(rc * rc));
      if (passes(q + 1)) {
        std::int64_t lo = q + 1, hi = lo, step = 1;  // passes(lo); find a failing hi
        while (true) {
          hi = lo + step;
          if (hi > cap_q) {
            hi = cap_q + 1;
            break;
          }
          if (!passes(hi)) break;
          lo = hi;
          step *= 2;
        }
        if (hi == cap_q + 1 && passes(cap_q)) {
          lo = kAll;  // the disc covers the whole grid
        } else {
          while (hi - lo > 1) {
            const std::int64_t mid = lo + (hi - lo) / 2;
            (passes(mid) ? lo : hi) = mid;
          }
        }
        q = lo;
      }
      while (q != kAll && q > 0 && !passes(q)) --q;
      painted = q;
    }
  }
  scan_disc(grid_.ix(source), grid_.iy(source), l - h, pred, [&](int iy, int lo, int hi) {
    safe_bits_.set_span(iy, lo, hi, [&](int ix) {
      const CellIndex k = grid_.index(ix, iy);
      safe_flag_[k] = 1;
      added.push_back(k);
    });
    return false;
  });
}

void SafetyMap::update_safe_set() {
  // Sources: cells of S_{t-1} whose l rose this step, and cells not yet used as sources.
  ++epoch_;
  std::vector<CellIndex> sources;
  auto consider = [&](CellIndex k) {
    if (stamp_[k] == epoch_) return;
    stamp_[k] = epoch_;
    if (safe_flag_[k] && lo_[k] >= params_.h) sources.push_back(k);
  };
  for (CellIndex k : pending_sources_) consider(k);
  for (CellIndex k : changed_) consider(k);
  pending_sources_.clear();
  newly_safe_.clear();
  while (!sources.empty()) {
    std::vector<CellIndex> added;
    for (CellIndex s : sources) paint_from(s, added);
    newly_safe_.insert(newly_safe_.end(), added.begin(), added.end());
    if (params_.safe_update == SafeUpdate::kOneHop) {
      pending_sources_ = std::move(added);
      break;
    }
    sources.clear();
    for (CellIndex k : added) {
      if (lo_[k] >= params_.h) sources.push_back(k);
    }
  }
  safe_cells_.insert(safe_cells_.end(), newly_safe_.begin(), newly_safe_.end());
}

bool SafetyMap::can_expand(CellIndex k) const {
  const double u = hi_[k], h = params_.h, L = params_.lipschitz;
  if (!(u >= h)) return false;
  if (u == kInf) return safe_cells_.size() < static_cast<std::size_t>(grid_.size());
  auto pred = [u, h, L](double d) { return (u - L * d) >= h; };
  return scan_disc(grid_.ix(k), grid_.iy(k), u - h, pred,
                   [&](int iy, int lo, int hi) { return safe_bits_.any_clear(iy, lo, hi); });
}

std::int64_t SafetyMap::expansion_count(CellIndex k) const {
  const double u = hi_[k], h = params_.h, L = params_.lipschitz;
  if (!(u >= h)) return 0;
  if (u == kInf) return grid_.size() - static_cast<std::int64_t>(safe_cells_.size());
  auto pred = [u, h, L](double d) { return (u - L * d) >= h; };
  std::int64_t count = 0;
  scan_disc(grid_.ix(k), grid_.iy(k), u - h, pred, [&](int iy, int lo, int hi) {
    count += safe_bits_.count_clear(iy, lo, hi);
    return false;
  });
  return count;
}

SAEGT_TARGET_CLONES std::vector<std::int64_t> SafetyMap::expansion_counts() const {
  const std::size_t n = static_cast<std::size_t>(grid_.size());
  std::vector<std::int64_t> out(n, 0);
  const double h = params_.h, L = params_.lipschitz;
  const auto unsafe_total = static_cast<std::int64_t>(n - safe_cells_.size());
  const int nx = grid_.nx(), ny = grid_.ny();
  // The disc's half-widths depend on u only: kept while consecutive cells share u (all the cells
  // no measurement has reached do).
  double cached = std::numeric_limits<double>::quiet_NaN();
  std::vector<int> half;  // half[|dy|], -1 for an empty row
  for (std::size_t k = 0; k < n; ++k) {
    const double u = hi_[k];
    if (!(u >= h)) continue;
    if (u == kInf) {
      out[k] = unsafe_total;
      continue;
    }
    if (!(u == cached)) {
      cached = u;
      auto pred = [u, h, L](double d) { return (u - L * d) >= h; };
      const int R = max_offset_cells(u - h);
      const double rho_cells = L > 0.0 ? (u - h) / L / grid_.resolution() : kInf;
      half.assign(static_cast<std::size_t>(R) + 1, -1);
      for (int dy = 0; dy <= R; ++dy) half[dy] = half_width(rho_cells, dy, pred);
    }
    const CellIndex c = static_cast<CellIndex>(k);
    const int cx = grid_.ix(c), cy = grid_.iy(c);
    const int R = static_cast<int>(half.size()) - 1;
    std::int64_t count = 0;
    for (int iy = std::max(0, cy - R); iy <= std::min(ny - 1, cy + R); ++iy) {
      const int m = half[static_cast<std::size_t>(std::abs(iy - cy))];
      if (m < 0) continue;
      const int lo = std::max(0, cx - m), hi = std::min(nx - 1, cx + m);
      if (lo <= hi) count += safe_bits_.count_clear(iy, lo, hi);
    }
    out[k] = count;
  }
  return out;
}

void SafetyMap::set_frontier(CellIndex k, bool on) {
  if (static_cast<bool>(frontier_flag_[k]) == on) return;
  frontier_flag_[k] = on;
  if (on) {
    frontier_bits_.set(grid_.ix(k), grid_.iy(k));
    ++frontier_count_;
    frontier_added_.push_back(k);
  } else {
    frontier_bits_.reset(grid_.ix(k), grid_.iy(k));
    --frontier_count_;
    frontier_removed_.push_back(k);
  }
}

// An unsafe cell x' with u(k) - L |k - x'| >= h, or -1. Prefers, in each row, the clear cell
// farthest from k: the S boundary moves outward, so far witnesses stay unsafe longer.
CellIndex SafetyMap::find_witness(CellIndex k) const {
  const double u = hi_[k], h = params_.h, L = params_.lipschitz;
  if (!(u >= h)) return -1;
  const int cx = grid_.ix(k), cy = grid_.iy(k);
  CellIndex found = -1;
  auto pred = [u, h, L](double d) { return (u - L * d) >= h; };
  scan_disc(cx, cy, u - h, pred, [&](int iy, int lo, int hi) {
    const int a = safe_bits_.find_clear(iy, lo, hi, false);
    if (a < 0) return false;
    const int b = safe_bits_.find_clear(iy, lo, hi, true);
    found = grid_.index(std::abs(a - cx) >= std::abs(b - cx) ? a : b, iy);
    return true;
  });
  return found;
}

void SafetyMap::retest(CellIndex k) {
  const CellIndex w = find_witness(k);
  witness_[k] = w;
  if (w >= 0) dependents_[w].push_back(k);
  set_frontier(k, w >= 0);
}

void SafetyMap::recompute_frontier() {
  for (CellIndex k : safe_cells_) retest(k);
  frontier_valid_ = true;
}

void SafetyMap::update_frontier() {
  if (!frontier_valid_) {
    recompute_frontier();
    return;
  }
  ++epoch_;
  std::vector<CellIndex> queue;
  auto enqueue = [&](CellIndex k) {
    if (stamp_[k] == epoch_) return;
    stamp_[k] = epoch_;
    queue.push_back(k);
  };
  for (CellIndex w : newly_safe_) {
    for (CellIndex k : dependents_[w]) {
      if (frontier_flag_[k] && witness_[k] == w) enqueue(k);
    }
    std::vector<CellIndex>().swap(dependents_[w]);  // w is safe for good: never a witness again
    enqueue(w);
  }
  const double h = params_.h, L = params_.lipschitz;
  for (CellIndex k : changed_) {
    if (!frontier_flag_[k] || stamp_[k] == epoch_) continue;
    const CellIndex w = witness_[k];
    // u fell: the witness still counts if it is within the smaller radius.
    if (w >= 0 && !safe_flag_[w] && (hi_[k] - L * grid_.distance(k, w)) >= h) continue;
    enqueue(k);
  }
  for (CellIndex k : queue) retest(k);
}

std::vector<CellIndex> SafetyMap::frontier_cells() const {
  std::vector<CellIndex> out;
  out.reserve(frontier_count_);
  for (CellIndex k = 0; k < grid_.size(); ++k) {
    if (frontier_flag_[k]) out.push_back(k);
  }
  return out;
}

double SafetyMap::safe_margin(CellIndex k) const {
  double best = -kInf;
  for (CellIndex s : safe_cells_) {
    best = std::max(best, lo_[s] - params_.lipschitz * grid_.distance(s, k));
  }
  return best - params_.h;
}

}  // namespace saegt::safety
