#include "saegt/mission/certificate_acceptance.hpp"

#include <algorithm>
#include <cmath>

#include "saegt/core/format.hpp"
#include "saegt/geometry/polygon_check.hpp"

namespace saegt::mission {

namespace {

std::string num(double v) {
  return core::format_number(v);
}

std::string grid_text(const core::GridParams& g) {
  return std::to_string(g.nx) + "x" + std::to_string(g.ny) + " cells of " + num(g.resolution) +
         " m at (" + num(g.origin.x) + ", " + num(g.origin.y) + ")";
}

bool same_grid(const core::GridParams& a, const core::GridParams& b) {
  return a.nx == b.nx && a.ny == b.ny && a.resolution == b.resolution && a.origin.x == b.origin.x &&
         a.origin.y == b.origin.y;
}

// Membership in M (a disc of the claim covers the cell's whole square, geometry::square_in_disc)
// cell by cell: the cell's own disc first (it covers its square whenever r >= res / sqrt(2), the
// common case), then the discs within reach. With large radii (reach above kMaxReach cells) the
// whole mask is built once instead (geometry::strictly_certified_cells), the same set.
class SquareCoverage {
 public:
  static constexpr int kMaxReach = 12;

  SquareCoverage(const core::Grid& grid, const CertificateClaim& c)
      : grid_(grid), discs_(c.discs), disc_of_(c.disc_cells.size(), -1) {
    double max_finite = 0.0;
    bool infinite = false;
    for (std::size_t k = 0, i = 0; k < c.disc_cells.size(); ++k) {
      if (c.disc_cells[k] == 0) continue;
      disc_of_[k] = static_cast<std::int32_t>(i);
      const double r = discs_[i++].radius;
      if (std::isinf(r))
        infinite = true;
      else
        max_finite = std::max(max_finite, r);
    }
    const double reach = std::floor(max_finite / grid.resolution()) + 1.0;
    if (infinite || reach > kMaxReach) {
      full_ = geometry::strictly_certified_cells(grid, safety::Certificate(grid, discs_));
    }
    reach_ = static_cast<int>(std::min(reach, static_cast<double>(kMaxReach)));
    own_square_ = 0.7072 * grid.resolution();
  }

  bool operator()(core::CellIndex k) const {
    if (!full_.empty()) return full_[static_cast<std::size_t>(k)] != 0;
    // The own disc: r >= 0.7072 res covers the own square with a wide margin (the farthest
    // corner is at res / sqrt(2) = 0.70711 res), so square_in_disc would say yes too.
    const std::int32_t own = disc_of_[static_cast<std::size_t>(k)];
    if (own >= 0 && discs_[static_cast<std::size_t>(own)].radius >= own_square_) return true;
    const int ix = grid_.ix(k), iy = grid_.iy(k);
    if (covers(k, ix, iy)) return true;
    for (int dy = -reach_; dy <= reach_; ++dy) {
      for (int dx = -reach_; dx <= reach_; ++dx) {
        if ((dx != 0 || dy != 0) && grid_.in_bounds(ix + dx, iy + dy) &&
            covers(grid_.index(ix + dx, iy + dy), ix, iy)) {
          return true;
        }
      }
    }
    return false;
  }

 private:
  // Whether the disc of cell `source` (if any) covers the square of (ix, iy).
  bool covers(core::CellIndex source, int ix, int iy) const {
    const std::int32_t i = disc_of_[static_cast<std::size_t>(source)];
    return i >= 0 && geometry::square_in_disc(grid_, ix, iy, discs_[static_cast<std::size_t>(i)]);
  }

  const core::Grid& grid_;
  const std::vector<safety::Disc>& discs_;
  std::vector<std::int32_t> disc_of_;
  geometry::CellMask full_;
  int reach_ = 0;
  double own_square_ = 0.0;
};

}  // namespace

std::optional<Rejection> verify_certificate(const CertificateClaim& c, const AcceptanceParams& p,
                                            const AcceptedCertificate* prev,
                                            AcceptedCertificate* out) {
  // 1. Mission, grid, parameters.
  if (c.mission_id != p.mission_id) {
    return Rejection{"header.mission_id",
                     "got '" + c.mission_id + "', expected '" + p.mission_id + "'"};
  }
  if (!same_grid(c.grid, p.grid)) {
    return Rejection{"grid", "got " + grid_text(c.grid) + ", expected " + grid_text(p.grid)};
  }
  auto param = [&](const char* field, double got,
                   const std::optional<double>& want) -> std::optional<Rejection> {
    if (want && !(got == *want)) {
      return Rejection{field, "got " + num(got) + ", expected the mission's " + num(*want)};
    }
    return std::nullopt;
  };
  if (auto r = param("h", c.h, p.h)) return r;
  if (auto r = param("lipschitz", c.lipschitz, p.lipschitz)) return r;
  if (auto r = param("beta", c.beta, p.beta)) return r;
  if (!(std::isfinite(c.lipschitz) && c.lipschitz >= 0.0)) {
    return Rejection{"lipschitz", "got " + num(c.lipschitz) + ", expected finite >= 0"};
  }
  // 2. Order.
  if (prev != nullptr) {
    if (c.seq <= prev->claim.seq) {
      return Rejection{"header.seq", "got " + std::to_string(c.seq) + ", expected > " +
                                         std::to_string(prev->claim.seq) +
                                         " (stale or replayed certificate)"};
    }
    if (c.sim_time_ns < prev->claim.sim_time_ns) {
      return Rejection{"header.sim_time_ns",
                       "got " + std::to_string(c.sim_time_ns) + ", expected >= " +
                           std::to_string(prev->claim.sim_time_ns) + " (time went backwards)"};
    }
  }
  // 3. Sizes and discs.
  const core::Grid grid(p.grid);
  const std::size_t n = static_cast<std::size_t>(grid.size());
  if (c.safe.size() != n) {
    return Rejection{"safe_runs", "got " + std::to_string(c.safe.size()) + " cells, expected " +
                                      std::to_string(n)};
  }
  if (c.disc_cells.size() != n) {
    return Rejection{"disc_runs", "got " + std::to_string(c.disc_cells.size()) +
                                      " cells, expected " + std::to_string(n)};
  }
  std::size_t i = 0, safe_count = 0;
  for (std::size_t k = 0; k < n; ++k) {
    safe_count += c.safe[k] != 0 ? 1 : 0;
    if (c.disc_cells[k] == 0) continue;
    // 4. Discs belong to S_t.
    if (c.safe[k] == 0) {
      return Rejection{"disc_runs", "cell " + std::to_string(k) +
                                        " carries a disc but is not in safe_runs, expected a "
                                        "subset of S_t"};
    }
    if (i >= c.discs.size()) {
      return Rejection{
          "radii", "got " + std::to_string(c.discs.size()) + " discs, expected one per disc cell"};
    }
    const safety::Disc& d = c.discs[i++];
    const core::Vec2 centre = grid.centre(static_cast<core::CellIndex>(k));
    if (!(d.centre == centre)) {
      return Rejection{"radii", "disc " + std::to_string(i - 1) + " is not centred on cell " +
                                    std::to_string(k) + "'s centre"};
    }
    const bool ok_radius = std::isinf(d.radius) ? (d.radius > 0.0 && c.lipschitz == 0.0)
                                                : d.radius >= 0.0;  // false for NaN
    if (!ok_radius) {
      return Rejection{"radii", "disc " + std::to_string(i - 1) + ": got radius " + num(d.radius) +
                                    ", expected finite metres >= 0 (+inf only when lipschitz "
                                    "is 0)"};
    }
  }
  if (i != c.discs.size()) {
    return Rejection{"radii", "got " + std::to_string(c.discs.size()) +
                                  " discs, expected one per disc cell (" + std::to_string(i) + ")"};
  }
  // 5. Monotone growth: S_t, the disc cells and every radius (l never decreases, and the
  // radius quantum is fixed per grid).
  if (prev != nullptr) {
    std::size_t i_new = 0, i_old = 0;
    for (std::size_t k = 0; k < n; ++k) {
      if (prev->claim.safe[k] != 0 && c.safe[k] == 0) {
        return Rejection{"safe_runs", "cell " + std::to_string(k) +
                                          " was certified and is not any more, expected S_t "
                                          "to contain the previous S_t (it only grows)"};
      }
      const bool had = prev->claim.disc_cells[k] != 0, has = c.disc_cells[k] != 0;
      if (had && !has) {
        return Rejection{"disc_runs", "cell " + std::to_string(k) +
                                          " lost its disc, expected the disc cells to contain "
                                          "the previous ones (l never decreases)"};
      }
      if (had && c.discs[i_new].radius < prev->claim.discs[i_old].radius) {
        return Rejection{"radii", "cell " + std::to_string(k) + ": got radius " +
                                      num(c.discs[i_new].radius) + ", expected at least the " +
                                      "previous " + num(prev->claim.discs[i_old].radius) +
                                      " (l never decreases)"};
      }
      i_old += had ? 1 : 0;
      i_new += has ? 1 : 0;
    }
  }
  // 6. Rings.
  for (std::size_t j = 0; j < c.polygons.size(); ++j) {
    std::string why;
    if (!geometry::rings_valid(c.polygons[j], &why)) {
      return Rejection{"polygons[" + std::to_string(j) + "]", why};
    }
  }
  // 7. Polygons inside the discs: M is asked only for the cells the polygons meet.
  const SquareCoverage in_m(grid, c);
  for (std::size_t j = 0; j < c.polygons.size(); ++j) {
    if (auto why = geometry::find_uncovered_cell(grid, in_m, c.polygons[j])) {
      return Rejection{"polygons[" + std::to_string(j) + "]",
                       "reaches outside the union of the certified discs: " + *why};
    }
  }
  if (out != nullptr) out->safe_count = safe_count;
  return std::nullopt;
}

Verdict CertificateAcceptor::offer(CertificateClaim claim, double now_s) {
  Verdict v;
  auto a = std::make_shared<AcceptedCertificate>();
  v.rejection = verify_certificate(claim, params_, current_.get(), a.get());
  if (v.rejection) {
    ++rejected_;
    return v;
  }
  // The query index of the discs (for segment checks), built once the claim is trusted.
  a->certificate =
      std::make_shared<const safety::Certificate>(core::Grid(params_.grid), claim.discs);
  a->claim = std::move(claim);
  a->accepted_at_s = now_s;
  current_ = a;
  v.accepted = std::move(a);
  ++accepted_;
  return v;
}

std::optional<double> CertificateAcceptor::age(double now_s) const {
  if (!current_) return std::nullopt;
  return now_s - current_->accepted_at_s;
}

}  // namespace saegt::mission
