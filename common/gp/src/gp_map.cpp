#include "saegt/gp/gp_map.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>

#include "saegt/core/error.hpp"
#include "saegt/core/format.hpp"
#include "saegt/core/target_clones.hpp"

namespace saegt::gp {

using core::CellIndex;
using core::format_number;
using core::Vec2;

void KernelParams::validate() const {
  SAEGT_THROW_UNLESS(std::isfinite(sigma_f) && sigma_f > 0.0, "kernel.sigma_f",
                     format_number(sigma_f), "a finite number > 0");
  SAEGT_THROW_UNLESS(std::isfinite(lengthscale) && lengthscale > 0.0, "kernel.lengthscale",
                     format_number(lengthscale), "a finite number > 0 (metres)");
  SAEGT_THROW_UNLESS(std::isfinite(sigma_noise) && sigma_noise >= 0.0, "kernel.sigma_noise",
                     format_number(sigma_noise), "a finite number >= 0");
  SAEGT_THROW_UNLESS(std::isfinite(prior_mean), "kernel.prior_mean", format_number(prior_mean),
                     "a finite number");
  SAEGT_THROW_UNLESS(std::isfinite(jitter) && jitter >= 0.0, "kernel.jitter", format_number(jitter),
                     "a finite number >= 0");
}

void GpMapParams::validate() const {
  kernel.validate();
  SAEGT_THROW_UNLESS(truncation_tolerance >= 1e-16 && truncation_tolerance <= 1e-6,
                     "gp.truncation_tolerance", format_number(truncation_tolerance),
                     "a number in [1e-16, 1e-6]");
}

namespace {
// Degenerate threshold on d_n^2, relative to sigma_f^2: below it the new measurement carries no
// independent information (repeated position without noise) and K would be singular.
constexpr double kDegenerateRelative = 1e-13;
// Reached ranges up to this many measurements are scanned linearly by the triangular solves.
constexpr std::size_t kLinearScan = 2048;
// A measurement's axis factors are kept over the box where a term of this amplitude (relative to
// sigma_f^2) is above the tolerance: every term whose |w_j| is below it finds its box in them.
constexpr double kCachedAmplitude = 1e6;
// The column factors of one chunk of terms in accumulate_terms(): half an L1 data cache.
constexpr std::size_t kChunkBytes = 16 * 1024;
}  // namespace

GpMap::GpMap(const core::Grid& grid, const GpMapParams& params) : grid_(grid), params_(params) {
  params_.validate();
  const KernelParams& k = params_.kernel;
  sf2_ = k.signal_variance();
  inv_two_l2_ = 1.0 / (2.0 * k.lengthscale * k.lengthscale);
  tau_ = params_.truncation_tolerance;
  cutoff_ = k.cutoff_radius(tau_);
  cutoff2_ = cutoff_ * cutoff_;
  axis_ratio_ = std::exp(-2.0 * grid_.resolution() * grid_.resolution() * inv_two_l2_);

  const std::size_t n = static_cast<std::size_t>(grid_.size());
  mean_.assign(n, k.prior_mean);
  var_.assign(n, sf2_);
  changed_flag_.assign(n, 0);
  cell_acc_.assign(n, 0.0);
  row_lo_.assign(static_cast<std::size_t>(grid_.ny()), 1);
  row_hi_.assign(static_cast<std::size_t>(grid_.ny()), 0);

  // Buckets of side cutoff/2 (a query scans at most 5x5), never more buckets than cells.
  const double wx = grid_.nx() * grid_.resolution();
  const double wy = grid_.ny() * grid_.resolution();
  bucket_size_ = std::max(cutoff_ / 2.0, grid_.resolution());
  nbx_ = std::max(1, static_cast<int>(std::ceil(wx / bucket_size_)));
  nby_ = std::max(1, static_cast<int>(std::ceil(wy / bucket_size_)));
  buckets_.resize(static_cast<std::size_t>(nbx_) * nby_);
}

std::size_t GpMap::bucket_of(double x, double y) const {
  const int bx =
      std::clamp(static_cast<int>(std::floor((x - grid_.origin().x) / bucket_size_)), 0, nbx_ - 1);
  const int by =
      std::clamp(static_cast<int>(std::floor((y - grid_.origin().y) / bucket_size_)), 0, nby_ - 1);
  return static_cast<std::size_t>(by) * nbx_ + bx;
}

void GpMap::clear_changed_cells() {
  for (CellIndex k : changed_) changed_flag_[k] = 0;
  changed_.clear();
}

void GpMap::collect_neighbours(Vec2 p, std::vector<Entry>& out) const {
  out.clear();
  const double ox = grid_.origin().x, oy = grid_.origin().y;
  auto bucket_range = [&](double lo, double hi, double o, int nb) {
    int a = static_cast<int>(std::floor((lo - o) / bucket_size_));
    int b = static_cast<int>(std::floor((hi - o) / bucket_size_));
    return std::pair<int, int>{std::clamp(a, 0, nb - 1), std::clamp(b, 0, nb - 1)};
  };
  const auto [bx0, bx1] = bucket_range(p.x - cutoff_, p.x + cutoff_, ox, nbx_);
  const auto [by0, by1] = bucket_range(p.y - cutoff_, p.y + cutoff_, oy, nby_);
  const double thresh = tau_ * sf2_;
  for (int by = by0; by <= by1; ++by) {
    for (int bx = bx0; bx <= bx1; ++bx) {
      for (std::int32_t j : buckets_[static_cast<std::size_t>(by) * nbx_ + bx]) {
        const double dx = px_[j] - p.x, dy = py_[j] - p.y;
        const double d2 = dx * dx + dy * dy;
        if (d2 > cutoff2_) continue;
        const double kv = sf2_ * std::exp(-d2 * inv_two_l2_);
        if (kv >= thresh) out.push_back({j, kv});
      }
    }
  }
}

namespace {

/// val[v.index[k]] -= v.value[k] * s for every k: one contiguous, vectorised loop when the
/// indices are consecutive (the usual case where measurements are dense), a scatter otherwise.
/// Each element is one multiply and one subtract either way, so the results are identical.
SAEGT_TARGET_CLONES
void subtract_scaled_impl(const std::int32_t* __restrict index, const double* __restrict value,
                          std::size_t n, double s, double* __restrict val) {
  if (n == 0) return;
  if (static_cast<std::size_t>(index[n - 1] - index[0]) + 1 == n) {
    double* dst = val + index[0];
    for (std::size_t k = 0; k < n; ++k) dst[k] -= value[k] * s;
  } else {
    for (std::size_t k = 0; k < n; ++k) val[index[k]] -= value[k] * s;
  }
}

}  // namespace

void GpMap::subtract_scaled(const SparseVec& v, double s, double* val) {
  subtract_scaled_impl(v.index.data(), v.value.data(), v.index.size(), s, val);
}

// Solves L l = rhs (rhs sparse) by increasing index; entries |l_i| < tau sigma_f are dropped
// and not propagated (threshold incomplete factorisation; see the header for the bound). The
// reached indices are visited in increasing order, by a linear scan of [min index, n) when that
// range is short or the reach dense (no heap), by a min-heap otherwise: the same order, the same
// arithmetic, the same result.
void GpMap::forward_solve(const std::vector<Entry>& rhs, std::vector<Entry>& out) const {
  out.clear();
  auto& val = scratch_val_;
  auto& flag = scratch_flag_;
  auto& heap = scratch_heap_;
  heap.clear();
  const double drop = tau_ * std::sqrt(sf2_);
  const auto n = static_cast<std::int32_t>(px_.size());
  std::int32_t lo = n;
  for (const Entry& e : rhs) {
    val[e.index] = e.value;
    lo = std::min(lo, e.index);
  }
  // One step of the recurrence for reached index i.
  auto visit = [&](std::int32_t i) {
    const double li = val[i] / diag_[i];
    val[i] = 0.0;
    flag[i] = 0;
    if (!(std::abs(li) >= drop)) return;
    out.push_back({i, li});
    const SparseVec& col = cols_[i];
    for (std::size_t k = 0; k < col.index.size(); ++k) {
      const std::int32_t j = col.index[k];
      if (!flag[j]) {
        flag[j] = 1;
        val[j] = 0.0;
        heap.push_back(j);
        std::push_heap(heap.begin(), heap.end(), std::greater<std::int32_t>());
      }
      val[j] -= col.value[k] * li;
    }
  };
  if (static_cast<std::size_t>(n - lo) <= std::max<std::size_t>(kLinearScan, 16 * rhs.size())) {
    // val is zero outside the reached entries (every visit leaves it so), and a reached entry
    // whose value is exactly zero would be dropped: skipping the zeros needs no flags.
    for (std::int32_t i = lo; i < n; ++i) {
      const double v = val[i];
      if (v == 0.0) continue;
      val[i] = 0.0;
      const double li = v / diag_[i];
      if (!(std::abs(li) >= drop)) continue;
      out.push_back({i, li});
      subtract_scaled(cols_[i], li, val.data());
    }
    return;
  }
  for (const Entry& e : rhs) {
    flag[e.index] = 1;
    heap.push_back(e.index);
  }
  std::make_heap(heap.begin(), heap.end(), std::greater<std::int32_t>());
  while (!heap.empty()) {
    std::pop_heap(heap.begin(), heap.end(), std::greater<std::int32_t>());
    const std::int32_t i = heap.back();
    heap.pop_back();
    visit(i);
  }
}

// Solves L^T w = l (l sparse) by decreasing index; |w_j| < tau dropped and not propagated. As
// forward_solve(): a linear scan of [0, max index] when that range is short or the reach dense,
// a max-heap otherwise.
void GpMap::backward_solve(const std::vector<Entry>& l, std::vector<Entry>& out) const {
  out.clear();
  auto& val = scratch_val_;
  auto& flag = scratch_flag_;
  auto& heap = scratch_heap_;
  heap.clear();
  std::int32_t hi = -1;
  for (const Entry& e : l) {
    val[e.index] = e.value;
    hi = std::max(hi, e.index);
  }
  if (static_cast<std::size_t>(hi + 1) <= std::max<std::size_t>(kLinearScan, 16 * l.size())) {
    for (std::int32_t k = hi; k >= 0; --k) {
      const double v = val[k];
      if (v == 0.0) continue;
      val[k] = 0.0;
      const double wk = v / diag_[k];
      if (!(std::abs(wk) >= tau_)) continue;
      out.push_back({k, wk});
      subtract_scaled(rows_[k], wk, val.data());
    }
    return;
  }
  for (const Entry& e : l) {
    flag[e.index] = 1;
    heap.push_back(e.index);
  }
  auto visit = [&](std::int32_t k) {
    const double wk = val[k] / diag_[k];
    val[k] = 0.0;
    flag[k] = 0;
    if (!(std::abs(wk) >= tau_)) return;
    out.push_back({k, wk});
    const SparseVec& row = rows_[k];
    for (std::size_t q = 0; q < row.index.size(); ++q) {
      const std::int32_t j = row.index[q];
      if (!flag[j]) {
        flag[j] = 1;
        val[j] = 0.0;
        heap.push_back(j);
        std::push_heap(heap.begin(), heap.end());
      }
      val[j] -= row.value[q] * wk;
    }
  };
  std::make_heap(heap.begin(), heap.end());
  while (!heap.empty()) {
    std::pop_heap(heap.begin(), heap.end());
    const std::int32_t k = heap.back();
    heap.pop_back();
    visit(k);
  }
}

namespace {

/// amplitude * exp(-(c_i - p)^2 * s) for the cell centres c_i = c0 + i h, i in [i0, i1], into
/// out[0 .. i1 - i0]. Two exps and a multiplicative recurrence outward from the centre nearest p
/// (e_{i+1} = e_i r_i, r_{i+1} = r_i q, q = exp(-2 h^2 s) given), so every ratio is at most 1 and
/// the values only shrink: no overflow, a relative error of about 2 (i1 - i0) ulps. O(i1 - i0).
void axis_factors(double p, double c0, double h, double s, double q, int i0, int i1,
                  double amplitude, double* out) {
  const double t = (p - c0) / h;
  int m = static_cast<int>(
      std::lround(std::clamp(t, static_cast<double>(i0), static_cast<double>(i1))));
  m = std::clamp(m, i0, i1);
  const double d = c0 + m * h - p;
  out[m - i0] = amplitude * std::exp(-d * d * s);
  // The two directions are independent chains, run side by side (their latencies overlap).
  double er = out[m - i0], el = er;
  double rr = std::exp(-(2.0 * d * h + h * h) * s);
  // rl = exp(-(-2 d h + h^2) s) = q / rr, by the exp where q or rr underflow (a lengthscale far
  // below the resolution).
  double rl = rr > 1e-250 && q > 1e-250 ? q / rr : std::exp(-(-2.0 * d * h + h * h) * s);
  const int right = i1 - m, left = m - i0;
  for (int k = 1; k <= std::max(right, left); ++k) {
    er *= rr;
    rr *= q;
    el *= rl;
    rl *= q;
    if (k <= right) out[m - i0 + k] = er;
    if (k <= left) out[m - i0 - k] = el;
  }
}

/// C[y * ldc + x] += sum_t A[y * lda + t] * B[t * ldb + x] for y < H, x < W, t < T: the
/// accumulation of T separable terms over one box, register-blocked (4 rows x 8 columns of C held
/// in registers while t runs, so each element of B is loaded once per 4 rows). A has at least
/// round_up(H, 4) rows and B a row stride ldb >= round_up(W, 8), both zero-padded.
/// O(H W T) multiply-adds; on x86-64 built for AVX2 + FMA as well and chosen at run time.
SAEGT_TARGET_CLONES
void accumulate_box(int H, int W, int T, const double* __restrict A, int lda,
                    const double* __restrict B, int ldb, double* __restrict C, int ldc) {
  // GCC/Clang vector extensions: 4 doubles, one AVX register (two SSE2 registers by default).
  using v4d = double __attribute__((vector_size(32)));
  constexpr int kRows = 4, kCols = 8;
  for (int y0 = 0; y0 < H; y0 += kRows) {
    const double* a0 = A + static_cast<std::size_t>(y0) * lda;
    const double* a1 = a0 + lda;
    const double* a2 = a1 + lda;
    const double* a3 = a2 + lda;
    for (int x0 = 0; x0 < W; x0 += kCols) {
      v4d c00{}, c01{}, c10{}, c11{}, c20{}, c21{}, c30{}, c31{};
      const double* b = B + x0;
      for (int t = 0; t < T; ++t, b += ldb) {
        v4d b0, b1;
        std::memcpy(&b0, b, sizeof b0);
        std::memcpy(&b1, b + 4, sizeof b1);
        const double s0 = a0[t], s1 = a1[t], s2 = a2[t], s3 = a3[t];
        c00 += s0 * b0;
        c01 += s0 * b1;
        c10 += s1 * b0;
        c11 += s1 * b1;
        c20 += s2 * b0;
        c21 += s2 * b1;
        c30 += s3 * b0;
        c31 += s3 * b1;
      }
      const v4d acc[kRows][2] = {{c00, c01}, {c10, c11}, {c20, c21}, {c30, c31}};
      const int rows = std::min(kRows, H - y0), cols = std::min(kCols, W - x0);
      for (int r = 0; r < rows; ++r) {
        double* c = C + static_cast<std::size_t>(y0 + r) * ldc + x0;
        for (int x = 0; x < cols; ++x) c[x] += acc[r][x / 4][x % 4];
      }
    }
  }
}

}  // namespace

// The cells whose centre is within rho of p along each axis (the bounding square of the disc),
// clipped to the grid; empty ranges where the square misses the grid.
GpMap::Box GpMap::box_around(Vec2 p, double rho) const {
  const double res = grid_.resolution();
  const double ox = grid_.origin().x, oy = grid_.origin().y;
  const int nx = grid_.nx(), ny = grid_.ny();
  // A huge lengthscale gives a radius beyond any int index (undefined when converted; found by
  // fuzz_replay under UBSan): clamp it, before the conversions below, to one that covers the
  // whole grid from p, which selects the same cells.
  const double reach = std::abs(p.x - ox) + std::abs(p.y - oy) + (nx + ny + 2) * res;
  if (!(rho <= reach)) rho = reach;
  Box b;
  b.ix0 = std::max(0, static_cast<int>(std::ceil((p.x - rho - ox) / res - 0.5)));
  b.ix1 = std::min(nx - 1, static_cast<int>(std::floor((p.x + rho - ox) / res - 0.5)));
  b.iy0 = std::max(0, static_cast<int>(std::ceil((p.y - rho - oy) / res - 0.5)));
  b.iy1 = std::min(ny - 1, static_cast<int>(std::floor((p.y + rho - oy) / res - 0.5)));
  return b;
}

// Appends the axis factors of a measurement at p over its cache box (the box of a term of
// relative amplitude kCachedAmplitude), unit amplitude.
void GpMap::push_axis_cache(Vec2 p) {
  const double rho = std::sqrt(std::log(kCachedAmplitude / tau_) / inv_two_l2_);
  const Box b = box_around(p, rho);
  AxisCache c;
  c.box = b;
  c.x_at = factor_store_.size();
  const int w = std::max(0, b.ix1 - b.ix0 + 1), h = std::max(0, b.iy1 - b.iy0 + 1);
  c.y_at = c.x_at + static_cast<std::size_t>(w);
  factor_store_.resize(c.y_at + static_cast<std::size_t>(h));
  if (w > 0) {
    axis_factors(p.x, grid_.centre_x(0), grid_.resolution(), inv_two_l2_, axis_ratio_, b.ix0, b.ix1,
                 1.0, factor_store_.data() + c.x_at);
  }
  if (h > 0) {
    axis_factors(p.y, grid_.centre_y(0), grid_.resolution(), inv_two_l2_, axis_ratio_, b.iy0, b.iy1,
                 1.0, factor_store_.data() + c.y_at);
  }
  axis_cache_.push_back(c);
}

void GpMap::pop_axis_cache() {
  factor_store_.resize(axis_cache_.back().x_at);
  axis_cache_.pop_back();
}

// Collects one term amplitude * exp(-|x - p|^2 / (2 l^2)) of c_n (p the position of measurement
// `source`), with the box of cells where it is at least tau * sigma_f^2 (the bounding square of a
// disc, clipped to the grid); terms below the tolerance everywhere are dropped.
void GpMap::add_term(std::int32_t source, double amplitude) {
  const double thresh = tau_ * sf2_;
  const double a = std::abs(amplitude);
  if (!(a >= thresh)) return;
  Term term;
  term.source = source;
  term.p = {px_[source], py_[source]};
  term.amplitude = amplitude;
  term.box = box_around(term.p, std::sqrt(std::log(a / thresh) / inv_two_l2_));
  if (term.box.ix0 > term.box.ix1 || term.box.iy0 > term.box.iy1) return;
  const Box& c = axis_cache_[source].box;
  term.cached = term.box.ix0 >= c.ix0 && term.box.ix1 <= c.ix1 && term.box.iy0 >= c.iy0 &&
                term.box.iy1 <= c.iy1;
  terms_.push_back(term);
}

namespace {

/// out[0, lead) = 0, out[lead + k] = s f[k] for k < len, out[lead + len, n) = 0. O(n).
void scaled_window(const double* __restrict f, double s, int lead, int len, int n,
                   double* __restrict out) {
  std::fill_n(out, lead, 0.0);
  for (int k = 0; k < len; ++k) out[lead + k] = s * f[k];
  std::fill_n(out + lead + len, n - lead - len, 0.0);
}

}  // namespace

// amplitude * e(c_i - p) along one axis for i in [i0, i1], into out[0 .. i1 - i0]. From the
// source's cached factors when the term's own box lies in its cache box: they cover the own box,
// and beyond the cache box, which is outside the own box, the term is below the tolerance and is
// written as 0. Computed otherwise (a weight above kCachedAmplitude). O(i1 - i0).
void GpMap::term_factors(const Term& term, bool y_axis, int i0, int i1, double amplitude,
                         double* out) const {
  if (!term.cached) {
    const double res = grid_.resolution();
    if (y_axis) {
      axis_factors(term.p.y, grid_.centre_y(0), res, inv_two_l2_, axis_ratio_, i0, i1, amplitude,
                   out);
    } else {
      axis_factors(term.p.x, grid_.centre_x(0), res, inv_two_l2_, axis_ratio_, i0, i1, amplitude,
                   out);
    }
    return;
  }
  const AxisCache& c = axis_cache_[term.source];
  const int c0 = y_axis ? c.box.iy0 : c.box.ix0, c1 = y_axis ? c.box.iy1 : c.box.ix1;
  const int a = std::max(i0, c0), b = std::min(i1, c1);
  const int n = i1 - i0 + 1;
  if (b < a) {
    std::fill_n(out, n, 0.0);
    return;
  }
  scaled_window(factor_store_.data() + (y_axis ? c.y_at : c.x_at) + (a - c0), amplitude, a - i0,
                b - a + 1, n, out);
}

void GpMap::touch_rows(int iy0, int iy1, int ix0, int ix1) {
  for (int iy = iy0; iy <= iy1; ++iy) {
    if (row_lo_[iy] > row_hi_[iy]) {
      touched_rows_.push_back(iy);
      row_lo_[iy] = ix0;
      row_hi_[iy] = ix1;
    } else {
      row_lo_[iy] = std::min(row_lo_[iy], ix0);
      row_hi_[iy] = std::max(row_hi_[iy], ix1);
    }
  }
}

// Adds every collected term to cell_acc_. When the terms' boxes overlap well (the common case:
// the weights w_j belong to measurements near x_n) all of them go over the union box at once, as
// the product of the per-term row factors (H x T) and column factors (T x W) the separable kernel
// gives; the cells of the union box outside a term's own box receive its sub-tolerance values,
// which only makes c_n more exact. Otherwise each term is added over its own box.
void GpMap::accumulate_terms() {
  if (terms_.empty()) return;
  const int nx = grid_.nx();
  int ux0 = terms_[0].box.ix0, ux1 = terms_[0].box.ix1;
  int uy0 = terms_[0].box.iy0, uy1 = terms_[0].box.iy1;
  double own = 0.0;
  for (const Term& term : terms_) {
    const Box& t = term.box;
    ux0 = std::min(ux0, t.ix0);
    ux1 = std::max(ux1, t.ix1);
    uy0 = std::min(uy0, t.iy0);
    uy1 = std::max(uy1, t.iy1);
    own += static_cast<double>(t.ix1 - t.ix0 + 1) * (t.iy1 - t.iy0 + 1);
  }
  const int W = ux1 - ux0 + 1, H = uy1 - uy0 + 1;
  const int T = static_cast<int>(terms_.size());
  const double together = static_cast<double>(W) * H * T;
  if (T >= 4 && together <= 3.0 * own) {
    const int ldb = (W + 7) / 8 * 8, hp = (H + 3) / 4 * 4;
    // Every entry is written below except the padding, which is zeroed here.
    box_cols_.resize(static_cast<std::size_t>(T) * ldb);
    box_rows_.resize(static_cast<std::size_t>(hp) * T);
    for (int t = 0; t < T; ++t) {
      std::fill_n(box_cols_.data() + static_cast<std::size_t>(t) * ldb + W, ldb - W, 0.0);
    }
    std::fill(box_rows_.begin() + static_cast<std::ptrdiff_t>(H) * T, box_rows_.end(), 0.0);
    axis_scratch_.resize(static_cast<std::size_t>(std::max(W, H)));
    for (int t = 0; t < T; ++t) {
      const Term& term = terms_[t];
      term_factors(term, false, ux0, ux1, 1.0,
                   box_cols_.data() + static_cast<std::size_t>(t) * ldb);
      term_factors(term, true, uy0, uy1, term.amplitude, axis_scratch_.data());
      for (int y = 0; y < H; ++y) box_rows_[static_cast<std::size_t>(y) * T + t] = axis_scratch_[y];
    }
    // In chunks of terms whose column factors stay in the L1 cache while every block of the box
    // runs over them.
    const int chunk = std::max(8, static_cast<int>(kChunkBytes / (sizeof(double) * ldb)));
    for (int t0 = 0; t0 < T; t0 += chunk) {
      accumulate_box(H, W, std::min(chunk, T - t0), box_rows_.data() + t0, T,
                     box_cols_.data() + static_cast<std::size_t>(t0) * ldb, ldb,
                     cell_acc_.data() + static_cast<std::size_t>(uy0) * nx + ux0, nx);
    }
    touch_rows(uy0, uy1, ux0, ux1);
  } else {
    const double thresh = tau_ * sf2_;
    for (const Term& term : terms_) {
      const Box& b = term.box;
      const int w = b.ix1 - b.ix0 + 1, h = b.iy1 - b.iy0 + 1;
      axis_scratch_.resize(static_cast<std::size_t>(w + h));
      double* ex = axis_scratch_.data();
      double* ey = ex + w;
      term_factors(term, false, b.ix0, b.ix1, 1.0, ex);
      term_factors(term, true, b.iy0, b.iy1, term.amplitude, ey);
      // Whole rows of the bounding box: the cells outside the disc get terms below the
      // tolerance, which are kept (harmless and slightly more exact) because a branch-free row is
      // cheaper.
      for (int y = 0; y < h; ++y) {
        const double eyv = ey[y];
        if (!(std::abs(eyv) >= thresh)) continue;
        double* row = cell_acc_.data() + static_cast<std::size_t>(b.iy0 + y) * nx + b.ix0;
        for (int x = 0; x < w; ++x) row[x] += eyv * ex[x];
        touch_rows(b.iy0 + y, b.iy0 + y, b.ix0, b.ix1);
      }
    }
  }
  terms_.clear();
}

AddStatus GpMap::add(const Measurement& m) {
  SAEGT_DEMAND(std::isfinite(m.position.x) && std::isfinite(m.position.y) &&
               std::isfinite(m.value));
  const std::size_t n = px_.size();
  scratch_val_.resize(n + 1, 0.0);
  scratch_flag_.resize(n + 1, 0);

  // Kept between calls (no allocation per measurement once they have grown).
  std::vector<Entry>& rhs = add_rhs_;
  std::vector<Entry>& l = add_l_;
  std::vector<Entry>& w = add_w_;
  collect_neighbours(m.position, rhs);
  forward_solve(rhs, l);

  double ll = 0.0, lz = 0.0;
  for (const Entry& e : l) {
    ll += e.value * e.value;
    lz += e.value * z_[e.index];
  }
  const double d2 = sf2_ + params_.kernel.diagonal_term() - ll;
  if (!(d2 > kDegenerateRelative * sf2_)) return AddStatus::kDegenerate;
  const double d = std::sqrt(d2);
  const double zn = (m.value - params_.kernel.prior_mean - lz) / d;

  backward_solve(l, w);

  // Cells: c_n(x) = k(x, x_n) - sum_j w_j k(x, x_j). Measurement n's position and axis factors
  // are stored first (its term reads them like the others).
  px_.push_back(m.position.x);
  py_.push_back(m.position.y);
  push_axis_cache(m.position);
  add_term(static_cast<std::int32_t>(n), sf2_);
  for (const Entry& e : w) add_term(e.index, -e.value * sf2_);
  accumulate_terms();
  std::size_t cells = 0;
  const int nx = grid_.nx();
  for (int iy : touched_rows_) {
    double* acc = cell_acc_.data() + static_cast<std::size_t>(iy) * nx;
    for (int ix = row_lo_[iy]; ix <= row_hi_[iy]; ++ix) {
      const double c = acc[ix];
      if (c == 0.0) continue;
      acc[ix] = 0.0;
      const double phi = c / d;
      const CellIndex k = grid_.index(ix, iy);
      mean_[k] += phi * zn;
      var_[k] -= phi * phi;
      ++cells;
      if (!changed_flag_[k]) {
        changed_flag_[k] = 1;
        changed_.push_back(k);
      }
    }
    row_lo_[iy] = 1;
    row_hi_[iy] = 0;
  }
  touched_rows_.clear();

  // Append row n of L.
  diag_.push_back(d);
  z_.push_back(zn);
  SparseVec row;
  row.index.reserve(l.size());
  row.value.reserve(l.size());
  for (const Entry& e : l) {
    cols_[e.index].index.push_back(static_cast<std::int32_t>(n));
    cols_[e.index].value.push_back(e.value);
    row.index.push_back(e.index);
    row.value.push_back(e.value);
  }
  factor_nnz_ += l.size();
  rows_.push_back(std::move(row));
  cols_.emplace_back();
  buckets_[bucket_of(m.position.x, m.position.y)].push_back(static_cast<std::int32_t>(n));

  stats_.interacting = rhs.size();
  stats_.forward_entries = l.size();
  stats_.weights = w.size();
  stats_.cells_changed = cells;
  return AddStatus::kOk;
}

PointPosterior GpMap::predict(Vec2 p) const {
  scratch_val_.resize(px_.size() + 1, 0.0);
  scratch_flag_.resize(px_.size() + 1, 0);
  std::vector<Entry> rhs, l;
  collect_neighbours(p, rhs);
  forward_solve(rhs, l);
  double ll = 0.0, lz = 0.0;
  for (const Entry& e : l) {
    ll += e.value * e.value;
    lz += e.value * z_[e.index];
  }
  return {params_.kernel.prior_mean + lz, std::max(0.0, sf2_ - ll)};
}

}  // namespace saegt::gp
