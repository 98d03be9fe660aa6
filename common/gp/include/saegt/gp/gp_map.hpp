#pragma once
/// @file
/// GP traversability map over the grid, updated incrementally and locally (paper Sec. III-A).
///
/// ## Model
/// `mu(x) = m0 + k(x,X) K^-1 (y - m0)`, `sigma^2(x) = sigma_f^2 - k(x,X) K^-1 k(X,x)` (clipped at
/// 0 by stddev()), `K = k(X,X) + (sigma_noise^2 + jitter) I`: the noise-free posterior of f.
///
/// ## Algorithm (sequential Bayes with a sparse Cholesky factor)
/// With `K = L L^T` (rows appended one measurement at a time), the posterior is the sum of rank-1
/// terms `phi_i(x) = (L^-1 k(X, x))_i`: `mu = m0 + sum_i phi_i(x) z_i`, `sigma^2 = sigma_f^2 -
/// sum_i phi_i(x)^2`, where `z = L^-1 (y - m0)` are whitened innovations. Adding measurement n:
///  1. `l = L^-1 k(X, x_n)`: sparse forward substitution from the measurements that interact with
///     x_n (kernel above tolerance), propagated only along non-negligible entries of L (a linear
///     scan of the reached index range when it is short or dense, a heap otherwise; a column of L
///     with consecutive indices is one vectorised loop);
///  2. `d_n^2 = sigma_f^2 + sigma_noise^2 + jitter - |l|^2`, `z_n = (y_n - m0 - l.z) / d_n`;
///  3. `w = L^-T l = K^-1 k(X, x_n)`: sparse backward substitution, the same way;
///  4. the posterior covariance column `c_n(x) = k(x, x_n) - sum_j w_j k(x, x_j)` is accumulated
///     on the cells where the terms exceed the tolerance. The kernel is separable,
///     `k = sigma_f^2 e_x(dx) e_y(dy)`. Each measurement's axis factors are computed once, when it
///     is added (a two-term multiplicative recurrence, three exps per axis), over the box where a
///     term of amplitude 1e6 sigma_f^2 is above the tolerance, and kept; a term then copies them
///     (zero beyond that box, outside its own box, where it is below the tolerance), and only a
///     weight |w_j| > 1e6 recomputes them. When the
///     terms' boxes overlap (the usual case) the sum over T terms on their union box of H x W
///     cells is one product (H x T)(T x W), register-blocked, with an AVX2 clone chosen at run
///     time; otherwise each term is added over its own box. Then `mu += (c_n / d_n) z_n` and
///     `sigma^2 -= (c_n / d_n)^2` on the cells accumulated. The clones never fuse multiply-adds
///     (gp_map.cpp is built with -ffp-contract=off), so every x86-64 computes the same bits.
///
/// ## Tolerance and error bound
/// One relative tolerance `tau` (default 1e-14) drops, and only drops, terms smaller than
/// `tau * sigma_f^2` (kernel values and covariance contributions) or `tau * sigma_f` (entries of
/// l, units of sqrt(f^2)) or `tau` (entries of w, dimensionless). Hence a measurement changes only
/// the cells within `r_n = lengthscale * sqrt(2 ln(1/tau))` of x_n (8.03 lengthscales) plus the
/// cells within `lengthscale * sqrt(2 ln(|w_j| / tau))` of those earlier measurements whose weight
/// `|w_j| >= tau` (the posterior correlation that measurement n really has with them); each disc
/// is rounded out to the rows of its bounding square, whose corners receive the (sub-tolerance)
/// exact terms too, because whole rows vectorise better than disc spans. The dropped
/// part of `c_n(x)` is below `(1 + |W|) tau sigma_f^2` per cell and update, |W| the number of
/// retained weights, so `|d mu| <= (1 + |W|) tau sigma_f^2 |z_n| / d_n` and
/// `|d sigma^2| <= 2 (1 + |W|) tau sigma_f^2 |c_n| / d_n^2` per update, plus the (same-order)
/// effect of the entries dropped from L. The dropped terms are amplified by the conditioning of K
/// (dense data, small noise). Measured against the exact dense recomputation (exact_gp.hpp) on
/// persistent random walks of 150-600 measurements, 1-3 cells per step, lengthscale 1.5-4 cells,
/// sigma_noise / sigma_f 0.006-0.1, the largest difference relative to sigma_f (mean) or
/// sigma_f^2 (variance) was: tau 1e-12 -> 1.7e-8, tau 1e-14 -> 2.2e-10, tau 1e-16 -> 1.7e-11,
/// growing linearly with tau. The default 1e-14 costs ~17 % more cells per update than 1e-12.
///
/// ## Cost (per add(), n measurements so far)
/// O(min(R log R, span) + sum over retained l_i of |column i of L| + sum over retained w_j of
/// |row j of L| + cells changed x terms), where R is the number of measurements reached, span the
/// index range scanned linearly (at most max(2048, 16 R)), and cells changed x terms is the union
/// box times 1 + |w| (at most 3 times the sum of the terms' own boxes, else their sum). This
/// follows the neighbourhood a measurement changes, not |D| or n. Memory: O(|D| + nnz(L) + n r/h),
/// the last the kept axis factors (2 (2 r/h + 1) doubles per measurement, r = lengthscale
/// sqrt(2 ln(1e6 / tau)), 9.6 lengthscales at the default tau; about 1 KB per measurement at a
/// lengthscale of 3 cells).

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "saegt/core/grid.hpp"
#include "saegt/core/types.hpp"
#include "saegt/gp/kernel.hpp"
#include "saegt/gp/measurement.hpp"

namespace saegt::gp {

/// Parameters of GpMap.
struct GpMapParams {
  KernelParams kernel;                  ///< hyperparameters (fixed)
  double truncation_tolerance = 1e-14;  ///< relative drop tolerance tau, in [1e-16, 1e-6]

  /// @throws core::ConfigError naming `kernel.<field>` or `gp.truncation_tolerance`.
  void validate() const;
};

/// Posterior of f at one point.
struct PointPosterior {
  double mean = 0.0;      ///< mu(x), units of f
  double variance = 0.0;  ///< sigma^2(x) clipped at 0, units of f^2
};

/// Outcome of GpMap::add().
enum class AddStatus {
  kOk,          ///< the measurement was added
  kDegenerate,  ///< `d_n^2 = sigma^2(x_n) + sigma_noise^2 + jitter` is not positive (a repeated
                ///< position with zero noise and zero jitter): nothing was changed
};

/// Work done by the last add(), for benchmarks and diagnostics.
struct UpdateStats {
  std::size_t interacting = 0;      ///< measurements with k(x_i, x_n) above tolerance
  std::size_t forward_entries = 0;  ///< retained entries of l (the new row of L)
  std::size_t weights = 0;          ///< retained entries of w = K^-1 k(X, x_n)
  std::size_t cells_changed = 0;    ///< cells whose mean or variance changed
};

/// The GP map: per-cell posterior mean and variance, kept exact up to the documented tolerance.
class GpMap {
 public:
  /// @throws core::ConfigError when `params` is invalid.
  GpMap(const core::Grid& grid, const GpMapParams& params);

  /// Adds one measurement and updates every cell it changes (see the file comment for cost).
  /// @pre m.position and m.value are finite.
  AddStatus add(const Measurement& m);

  /// Posterior at an arbitrary point (not necessarily a cell centre). Cost: one sparse forward
  /// substitution, O(R log R + sum of column sizes).
  PointPosterior predict(core::Vec2 p) const;

  /// Posterior mean per cell (row-major), units of f.
  const std::vector<double>& mean() const { return mean_; }
  /// Posterior variance per cell as accumulated (may be a rounding error below 0; use stddev()).
  const std::vector<double>& raw_variance() const { return var_; }
  /// sqrt(max(sigma^2(x), 0)) at cell k.
  double stddev(core::CellIndex k) const { return var_[k] > 0.0 ? std::sqrt(var_[k]) : 0.0; }

  /// Cells whose posterior changed since the last clear_changed_cells(), each listed once.
  const std::vector<core::CellIndex>& changed_cells() const { return changed_; }
  /// Forgets the changed-cell list (the consumer has processed it). O(list size).
  void clear_changed_cells();

  std::size_t num_measurements() const { return px_.size(); }
  /// Stored off-diagonal entries of the sparse factor L.
  std::size_t factor_nonzeros() const { return factor_nnz_; }
  const UpdateStats& last_update() const { return stats_; }
  const core::Grid& grid() const { return grid_; }
  const GpMapParams& params() const { return params_; }
  /// Radius beyond which a single kernel term is below tau * sigma_f^2, metres.
  double cutoff_radius() const { return cutoff_; }

 private:
  struct Entry {
    std::int32_t index;
    double value;
  };

  /// A sparse vector with increasing indices, structure of arrays.
  struct SparseVec {
    std::vector<std::int32_t> index;
    std::vector<double> value;
  };
  static void subtract_scaled(const SparseVec& v, double s, double* val);
  void collect_neighbours(core::Vec2 p, std::vector<Entry>& out) const;
  void forward_solve(const std::vector<Entry>& rhs, std::vector<Entry>& out) const;
  void backward_solve(const std::vector<Entry>& l, std::vector<Entry>& out) const;
  struct Box {
    int ix0, ix1, iy0, iy1;  // inclusive cell ranges (empty when lo > hi)
  };
  struct Term {
    std::int32_t source;  // the measurement at p
    core::Vec2 p;
    double amplitude;
    Box box;      // the box where the term is at least tau sigma_f^2
    bool cached;  // box lies in the source's cache box
  };
  /// A measurement's unit axis factors e(c_i - p) over its cache box, in factor_store_.
  struct AxisCache {
    Box box;
    std::size_t x_at, y_at;  // offsets of the x factors (box.ix0..ix1) and y factors
  };
  Box box_around(core::Vec2 p, double rho) const;
  void push_axis_cache(core::Vec2 p);
  void pop_axis_cache();
  void add_term(std::int32_t source, double amplitude);
  void term_factors(const Term& term, bool y_axis, int i0, int i1, double amplitude,
                    double* out) const;
  void accumulate_terms();
  void touch_rows(int iy0, int iy1, int ix0, int ix1);
  std::size_t bucket_of(double x, double y) const;

  core::Grid grid_;
  GpMapParams params_;
  double sf2_;
  double inv_two_l2_;
  double cutoff_;
  double cutoff2_;
  double tau_;
  double axis_ratio_;  // exp(-2 res^2 / (2 l^2)), the axis factors' second ratio

  // Per cell.
  std::vector<double> mean_;
  std::vector<double> var_;
  std::vector<core::CellIndex> changed_;
  std::vector<std::uint8_t> changed_flag_;

  // Per measurement.
  std::vector<double> px_, py_;
  std::vector<double> diag_;     // d_i = L_ii
  std::vector<double> z_;        // whitened innovations
  std::vector<SparseVec> rows_;  // row i of L: (j < i, L_ij)
  std::vector<SparseVec> cols_;  // column i of L: (k > i, L_ki)
  std::vector<AxisCache> axis_cache_;
  std::vector<double> factor_store_;
  std::size_t factor_nnz_ = 0;

  // Spatial buckets of measurements (square buckets of side bucket_size_).
  double bucket_size_;
  int nbx_, nby_;
  std::vector<std::vector<std::int32_t>> buckets_;

  // Scratch (mutable: predict() is logically const).
  mutable std::vector<double> scratch_val_;
  mutable std::vector<std::uint8_t> scratch_flag_;
  mutable std::vector<std::int32_t> scratch_heap_;
  std::vector<double> cell_acc_;      // c_n per cell, zero outside the touched spans
  std::vector<int> row_lo_, row_hi_;  // touched span per row (lo > hi: untouched)
  std::vector<int> touched_rows_;
  std::vector<Term> terms_;                     // the terms of c_n being collected
  std::vector<Entry> add_rhs_, add_l_, add_w_;  // add(): k(X, x_n), l and w
  std::vector<double> box_rows_;                // row factors of the union box (H x T)
  std::vector<double> box_cols_;                // column factors of the union box (T x W, padded)
  std::vector<double> axis_scratch_;            // per-term axis factors
  UpdateStats stats_;
};

}  // namespace saegt::gp
