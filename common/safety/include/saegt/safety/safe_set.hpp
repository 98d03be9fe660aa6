#pragma once
/// @file
/// Confidence intervals C_t, the Lipschitz safe set S_t, expansion counts g_t and the frontier
/// G_t (paper Eq. 3-8, Algorithm 1 lines 5-7), maintained incrementally.
///
/// Conventions (saegt-algorithm.md): `C_0 = [h, inf)` on S_0 and `(-inf, inf)` elsewhere;
/// `C_t = C_{t-1} ∩ c_{t-1}`, an empty intersection collapsing to the point of C_{t-1} nearest to
/// c_{t-1} (`clamp`); `S_t = {x' : max_{x in S_{t-1}} (l_t(x) - L |x - x'|) >= h}` (`one_hop`) or
/// that update repeated with the same l_t until it stops changing (`closure`);
/// `g_t(x) = |{x' not in S_t : u_t(x) - L |x - x'| >= h}|`, `G_t = {x in S_t : g_t(x) > 0}`.
/// Distances are `resolution * sqrt(dix^2 + diy^2)` between centres, and every comparison is
/// evaluated in exactly the form above, so results are bit-identical to a brute-force evaluation.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "saegt/core/grid.hpp"
#include "saegt/core/types.hpp"
#include "saegt/safety/cell_bitset.hpp"

namespace saegt::safety {

/// How beta scales sigma in the confidence interval `mu ± a sigma`.
enum class BetaConvention {
  kSqrt,    ///< a = sqrt(beta), the paper's Eq. 3 (default)
  kLinear,  ///< a = beta, SafeOpt's library convention
};

/// How S_t is obtained from S_{t-1}.
enum class SafeUpdate {
  kOneHop,   ///< one Lipschitz hop per time step, exactly as the paper (default)
  kClosure,  ///< repeat the hop with the same l_t until S stops changing (sound, faster)
};

/// What an empty intersection C_{t-1} ∩ c_{t-1} becomes.
enum class EmptyIntersection {
  kClamp,  ///< the point of C_{t-1} nearest to c_{t-1} (default; keeps l <= u)
  kNaive,  ///< plain max/min of the bounds (l > u possible; reference option only)
};

/// Parameters of the safety computations.
struct SafetyParams {
  double beta = 9.0;  ///< confidence parameter, finite, >= 0 (9: 3 sigma with kSqrt)
  BetaConvention beta_convention = BetaConvention::kSqrt;
  double lipschitz = 1.0;  ///< Lipschitz constant L of f, units of f per metre, finite, >= 0
  double h = 0.0;          ///< safety threshold on f, finite
  SafeUpdate safe_update = SafeUpdate::kOneHop;
  EmptyIntersection empty_intersection = EmptyIntersection::kClamp;

  /// The interval half-width factor a: sqrt(beta) or beta.
  double confidence_scale() const;
  /// @throws core::ConfigError naming `beta`, `L` or `h`.
  void validate() const;
};

/// Intervals, safe set and frontier of one exploration. One time step (lines 5-7 of Algorithm 1)
/// is begin_step(), intersect() for each cell whose c changed since the last step (c unchanged
/// makes the intersection idempotent), update_safe_set(), update_frontier().
class SafetyMap {
 public:
  /// @param initial_safe S_0 as flat indices (duplicates allowed), non-empty, all in range.
  /// @throws core::ConfigError when S_0 is empty or an index is out of range, or params invalid.
  SafetyMap(const core::Grid& grid, const SafetyParams& params,
            const std::vector<core::CellIndex>& initial_safe);

  /// Starts a time step: forgets the per-step change lists (changed intervals, newly safe cells,
  /// frontier additions and removals). O(size of those lists).
  void begin_step();

  /// Line 5 for one cell: `C_t(k) = C_{t-1}(k) ∩ [c_lo, c_hi]`. Records the cell as changed when
  /// l rose or u fell, and tracks whether the intersection was empty. O(1).
  void intersect(core::CellIndex k, double c_lo, double c_hi);

  /// Line 6: grows S from the sources that can certify something new (cells of S whose l rose
  /// since the last call, and cells added to S that have not yet been used as sources). A source
  /// whose disc of certified cells is the same as when it was last painted is skipped in O(1).
  /// Cost: O(sources) + O(sum over repainted sources of (radius / res) * (1 + radius / 64)).
  void update_safe_set();

  /// Line 7: updates G. Every cell of G keeps a witness, an unsafe cell within its expansion
  /// radius `(u - h) / L`; only cells that joined S, cells whose witness became safe and cells
  /// whose u fell below their witness's distance are re-tested. Cells of S outside G are never
  /// re-tested: u only falls and the unsafe set only shrinks, so they cannot re-enter G.
  /// Cost: O(newly safe + changed cells) plus, per re-test, O((radius / res) (1 + radius / 64)).
  void update_frontier();

  /// Recomputes G from scratch over all of S (exact; used on the first step and in tests). O(|S|
  /// r^2/64).
  void recompute_frontier();

  // --- queries -------------------------------------------------------------------------------
  const core::Grid& grid() const { return grid_; }
  const SafetyParams& params() const { return params_; }
  const std::vector<double>& lower() const { return lo_; }
  const std::vector<double>& upper() const { return hi_; }
  double width(core::CellIndex k) const { return hi_[k] - lo_[k]; }
  bool is_safe(core::CellIndex k) const { return safe_flag_[k] != 0; }
  bool is_frontier(core::CellIndex k) const { return frontier_flag_[k] != 0; }
  bool in_initial_safe_set(core::CellIndex k) const { return initial_flag_[k] != 0; }
  std::size_t safe_count() const { return safe_cells_.size(); }
  std::size_t frontier_count() const { return frontier_count_; }
  /// Cells of S in the order they joined (S_0 first, in increasing index).
  const std::vector<core::CellIndex>& safe_cells() const { return safe_cells_; }
  /// Cells that joined S in the last update_safe_set().
  const std::vector<core::CellIndex>& newly_safe() const { return newly_safe_; }
  /// Cells that entered / left G in the last update_frontier() or recompute_frontier().
  const std::vector<core::CellIndex>& frontier_added() const { return frontier_added_; }
  const std::vector<core::CellIndex>& frontier_removed() const { return frontier_removed_; }
  /// Cells whose interval changed in this step (l rose or u fell), each once.
  const std::vector<core::CellIndex>& interval_changed() const { return changed_; }
  /// Number of cells whose last intersection was empty (clamped), i.e. at the current step.
  std::size_t empty_intersections() const { return empty_count_; }
  /// Sorted list of G.
  std::vector<core::CellIndex> frontier_cells() const;

  /// g_t(k) (Eq. 7) for any cell, counting cells outside S. O((radius/res)^2 / 64).
  std::int64_t expansion_count(core::CellIndex k) const;
  /// expansion_count() of every cell, row-major. The disc's row spans are computed once per
  /// distinct run of equal u: O(|D| (radius/res) + runs (radius/res)), radius the largest.
  std::vector<std::int64_t> expansion_counts() const;
  /// `u(k) - L * d >= h` for some cell outside S (the frontier test, for any cell).
  bool can_expand(core::CellIndex k) const;

  /// `max_{x in S} (l(x) - L |x - x'|) - h` for a cell x' (brute force over S; tests and
  /// diagnostics only). O(|S|).
  double safe_margin(core::CellIndex k) const;

 private:
  template <typename Pred, typename Visit>
  bool scan_disc(int cx, int cy, double value, Pred&& pred, Visit&& visit) const;
  void paint_from(core::CellIndex source, std::vector<core::CellIndex>& added);
  core::CellIndex find_witness(core::CellIndex k) const;
  void retest(core::CellIndex k);
  void set_frontier(core::CellIndex k, bool on);
  int max_offset_cells(double value) const;
  template <typename Pred>
  int half_width(double rho_cells, int dy, Pred&& pred) const;

  core::Grid grid_;
  SafetyParams params_;
  std::vector<double> lo_, hi_;
  std::vector<std::uint8_t> safe_flag_, frontier_flag_, initial_flag_, changed_flag_, empty_flag_;
  CellBitset safe_bits_, frontier_bits_;
  std::vector<core::CellIndex> safe_cells_, newly_safe_, pending_sources_, changed_;
  std::vector<core::CellIndex> frontier_added_, frontier_removed_;
  std::size_t frontier_count_ = 0;
  std::size_t empty_count_ = 0;
  std::vector<std::uint32_t> stamp_;
  std::vector<std::int64_t> painted_q_;   // largest i^2 + j^2 painted from this source, -1
  std::vector<core::CellIndex> witness_;  // an unsafe cell within reach of each G cell
  std::vector<std::vector<core::CellIndex>> dependents_;  // G cells (maybe stale) per witness
  std::uint32_t epoch_ = 0;
  bool frontier_valid_ = false;
};

}  // namespace saegt::safety
