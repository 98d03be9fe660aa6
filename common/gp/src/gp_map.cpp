#include "saegt/gp/gp_map.hpp"

#include <algorithm>
#include <cmath>
#include <functional>

#include "saegt/core/error.hpp"
#include "saegt/core/format.hpp"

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
}  // namespace

GpMap::GpMap(const core::Grid& grid, const GpMapParams& params) : grid_(grid), params_(params) {
  params_.validate();
  const KernelParams& k = params_.kernel;
  sf2_ = k.signal_variance();
  inv_two_l2_ = 1.0 / (2.0 * k.lengthscale * k.lengthscale);
  tau_ = params_.truncation_tolerance;
  cutoff_ = k.cutoff_radius(tau_);
  cutoff2_ = cutoff_ * cutoff_;

  const std::size_t n = static_cast<std::size_t>(grid_.size());
  mean_.assign(n, k.prior_mean);
  var_.assign(n, sf2_);
  changed_flag_.assign(n, 0);
  cell_acc_.assign(n, 0.0);
  row_lo_.assign(static_cast<std::size_t>(grid_.ny()), 1);
  row_hi_.assign(static_cast<std::size_t>(grid_.ny()), 0);
  ex_.assign(static_cast<std::size_t>(grid_.nx()), 0.0);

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

// Solves L l = rhs (rhs sparse) by increasing index; entries |l_i| < tau sigma_f are dropped
// and not propagated (threshold incomplete factorisation; see the header for the bound).
void GpMap::forward_solve(const std::vector<Entry>& rhs, std::vector<Entry>& out) const {
  out.clear();
  auto& val = scratch_val_;
  auto& flag = scratch_flag_;
  auto& heap = scratch_heap_;
  heap.clear();
  const std::greater<std::int32_t> min_first;
  for (const Entry& e : rhs) {
    val[e.index] = e.value;
    flag[e.index] = 1;
    heap.push_back(e.index);
  }
  std::make_heap(heap.begin(), heap.end(), min_first);
  const double drop = tau_ * std::sqrt(sf2_);
  while (!heap.empty()) {
    std::pop_heap(heap.begin(), heap.end(), min_first);
    const std::int32_t i = heap.back();
    heap.pop_back();
    const double li = val[i] / diag_[i];
    val[i] = 0.0;
    flag[i] = 0;
    if (!(std::abs(li) >= drop)) continue;
    out.push_back({i, li});
    for (const Entry& e : cols_[i]) {
      if (!flag[e.index]) {
        flag[e.index] = 1;
        val[e.index] = 0.0;
        heap.push_back(e.index);
        std::push_heap(heap.begin(), heap.end(), min_first);
      }
      val[e.index] -= e.value * li;
    }
  }
}

// Solves L^T w = l (l sparse) by decreasing index; |w_j| < tau dropped and not propagated.
void GpMap::backward_solve(const std::vector<Entry>& l, std::vector<Entry>& out) const {
  out.clear();
  auto& val = scratch_val_;
  auto& flag = scratch_flag_;
  auto& heap = scratch_heap_;
  heap.clear();
  for (const Entry& e : l) {
    val[e.index] = e.value;
    flag[e.index] = 1;
    heap.push_back(e.index);
  }
  std::make_heap(heap.begin(), heap.end());
  while (!heap.empty()) {
    std::pop_heap(heap.begin(), heap.end());
    const std::int32_t k = heap.back();
    heap.pop_back();
    const double wk = val[k] / diag_[k];
    val[k] = 0.0;
    flag[k] = 0;
    if (!(std::abs(wk) >= tau_)) continue;
    out.push_back({k, wk});
    for (const Entry& e : rows_[k]) {
      if (!flag[e.index]) {
        flag[e.index] = 1;
        val[e.index] = 0.0;
        heap.push_back(e.index);
        std::push_heap(heap.begin(), heap.end());
      }
      val[e.index] -= e.value * wk;
    }
  }
}

// Adds amplitude * exp(-|x - p|^2 / (2 l^2)) to cell_acc_ on the cells where the term is at least
// tau * sigma_f^2 (a disc), one exp per column and per row (the kernel is separable).
void GpMap::accumulate_term(Vec2 p, double amplitude) {
  const double thresh = tau_ * sf2_;
  const double a = std::abs(amplitude);
  if (!(a >= thresh)) return;
  const double rho2 = std::log(a / thresh) / inv_two_l2_;
  const double res = grid_.resolution();
  const double ox = grid_.origin().x, oy = grid_.origin().y;
  const int nx = grid_.nx(), ny = grid_.ny();
  // A huge lengthscale gives a radius beyond any int index (undefined when converted; found by
  // fuzz_replay under UBSan): clamp it, before the conversions below, to one that covers the
  // whole grid from p, which selects the same cells.
  const double reach = std::abs(p.x - ox) + std::abs(p.y - oy) + (nx + ny + 2) * res;
  double rho = std::sqrt(rho2);
  if (!(rho <= reach)) rho = reach;
  const int ix0 = std::max(0, static_cast<int>(std::ceil((p.x - rho - ox) / res - 0.5)));
  const int ix1 = std::min(nx - 1, static_cast<int>(std::floor((p.x + rho - ox) / res - 0.5)));
  const int iy0 = std::max(0, static_cast<int>(std::ceil((p.y - rho - oy) / res - 0.5)));
  const int iy1 = std::min(ny - 1, static_cast<int>(std::floor((p.y + rho - oy) / res - 0.5)));
  if (ix0 > ix1 || iy0 > iy1) return;
  for (int ix = ix0; ix <= ix1; ++ix) {
    const double dx = grid_.centre_x(ix) - p.x;
    ex_[ix] = std::exp(-dx * dx * inv_two_l2_);
  }
  // Whole rows of the bounding box: the cells outside the disc get terms below the tolerance,
  // which are kept (harmless and slightly more exact) because a branch-free row is cheaper.
  const double* ex = ex_.data();
  for (int iy = iy0; iy <= iy1; ++iy) {
    const double dy = grid_.centre_y(iy) - p.y;
    const double ey = amplitude * std::exp(-dy * dy * inv_two_l2_);
    if (!(std::abs(ey) >= thresh)) continue;
    double* row = cell_acc_.data() + static_cast<std::size_t>(iy) * nx;
    for (int ix = ix0; ix <= ix1; ++ix) row[ix] += ey * ex[ix];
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

AddStatus GpMap::add(const Measurement& m) {
  SAEGT_DEMAND(std::isfinite(m.position.x) && std::isfinite(m.position.y) &&
               std::isfinite(m.value));
  const std::size_t n = px_.size();
  scratch_val_.resize(n + 1, 0.0);
  scratch_flag_.resize(n + 1, 0);

  std::vector<Entry> rhs, l, w;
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

  // Cells: c_n(x) = k(x, x_n) - sum_j w_j k(x, x_j).
  accumulate_term(m.position, sf2_);
  for (const Entry& e : w) accumulate_term({px_[e.index], py_[e.index]}, -e.value * sf2_);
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
  px_.push_back(m.position.x);
  py_.push_back(m.position.y);
  diag_.push_back(d);
  z_.push_back(zn);
  for (const Entry& e : l) cols_[e.index].push_back({static_cast<std::int32_t>(n), e.value});
  factor_nnz_ += l.size();
  rows_.push_back(l);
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
