#include "codec.hpp"

#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>

#include "canonical_crc.hpp"
#include "saegt/core/error.hpp"
#include "saegt/core/format.hpp"

namespace saegt::transport {

std::vector<std::uint32_t> encode_runs(const std::vector<std::uint8_t>& mask) {
  std::vector<std::uint32_t> runs;
  std::uint8_t current = 0;
  std::uint32_t length = 0;
  for (std::uint8_t v : mask) {
    const std::uint8_t b = v != 0 ? 1 : 0;
    if (b != current) {
      runs.push_back(length);
      current = b;
      length = 0;
    }
    ++length;
  }
  runs.push_back(length);
  return runs;
}

std::optional<std::vector<std::uint8_t>> decode_runs(const std::vector<std::uint32_t>& runs,
                                                     std::size_t n) {
  std::vector<std::uint8_t> mask;
  mask.reserve(n);
  std::uint8_t value = 0;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    if (i > 0 && runs[i] == 0) return std::nullopt;
    if (runs[i] > n - mask.size()) return std::nullopt;
    mask.insert(mask.end(), runs[i], value);
    value ^= 1;
  }
  if (mask.size() != n) return std::nullopt;
  return mask;
}

msg::GridGeometry to_msg(const core::GridParams& g) {
  msg::GridGeometry m;
  m.origin_x(g.origin.x);
  m.origin_y(g.origin.y);
  m.resolution(g.resolution);
  m.nx(static_cast<std::uint32_t>(g.nx));
  m.ny(static_cast<std::uint32_t>(g.ny));
  return m;
}

core::GridParams from_msg(const msg::GridGeometry& m) {
  core::GridParams g;
  g.origin = {m.origin_x(), m.origin_y()};
  g.resolution = m.resolution();
  g.nx = static_cast<int>(std::min<std::uint32_t>(m.nx(), std::numeric_limits<int>::max()));
  g.ny = static_cast<int>(std::min<std::uint32_t>(m.ny(), std::numeric_limits<int>::max()));
  return g;
}

namespace {
msg::Ring ring_to_msg(const geometry::Ring& r) {
  msg::Ring m;
  m.points().reserve(r.size());
  for (const core::Vec2& p : r) {
    msg::Point2 q;
    q.x(p.x);
    q.y(p.y);
    m.points().push_back(q);
  }
  return m;
}
geometry::Ring ring_from_msg(const msg::Ring& m) {
  geometry::Ring r;
  r.reserve(m.points().size());
  for (const auto& p : m.points()) r.push_back({p.x(), p.y()});
  return r;
}
}  // namespace

msg::PolygonWithHoles to_msg(const geometry::PolygonWithHoles& p) {
  msg::PolygonWithHoles m;
  m.outer(ring_to_msg(p.outer));
  for (const auto& h : p.holes) m.holes().push_back(ring_to_msg(h));
  return m;
}

geometry::PolygonWithHoles from_msg(const msg::PolygonWithHoles& m) {
  geometry::PolygonWithHoles p;
  p.outer = ring_from_msg(m.outer());
  for (const auto& h : m.holes()) p.holes.push_back(ring_from_msg(h));
  return p;
}

msg::SafeRegion encode_safe_region(const CertificateContent& c) {
  SAEGT_DEMAND(c.certificate != nullptr);
  const core::Grid grid(c.grid);
  SAEGT_DEMAND(c.safe.size() == static_cast<std::size_t>(grid.size()));
  msg::SafeRegion m;
  m.epoch(c.epoch);
  m.iteration(c.iteration);
  m.grid(to_msg(c.grid));
  m.beta(c.beta);
  m.lipschitz(c.lipschitz);
  m.h(c.h);
  m.measurement_count(c.measurement_count);
  m.safe_runs(encode_runs(c.safe));

  // Discs in row-major order of their cells; radii quantised down (safety::radius_units).
  std::vector<std::pair<core::CellIndex, double>> cells;
  cells.reserve(c.certificate->discs().size());
  for (const auto& d : c.certificate->discs()) {
    const auto k = grid.cell_of(d.centre);
    SAEGT_DEMAND(k.has_value());
    cells.push_back({*k, d.radius});
  }
  std::sort(cells.begin(), cells.end());
  std::vector<std::uint8_t> disc_mask(c.safe.size(), 0);
  for (const auto& [k, r] : cells) disc_mask[k] = 1;
  m.disc_runs(encode_runs(disc_mask));
  const double q = safety::radius_quantum(grid);
  m.radius_quantum_m(q);
  std::vector<std::uint16_t> radii;
  radii.reserve(cells.size());
  for (const auto& [k, r] : cells) radii.push_back(safety::radius_units(r, q));
  m.radii(std::move(radii));
  for (const auto& p : c.polygons) m.polygons().push_back(to_msg(p));
  return m;
}

std::uint32_t safe_region_crc(const msg::SafeRegion& m) {
  CanonicalCrc c;
  c.key_and_header(m.agent_id(), m.header());
  c.u32(m.epoch());
  c.u32(m.iteration());
  c.f64(m.grid().origin_x());
  c.f64(m.grid().origin_y());
  c.f64(m.grid().resolution());
  c.u32(m.grid().nx());
  c.u32(m.grid().ny());
  c.f64(m.beta());
  c.f64(m.lipschitz());
  c.f64(m.h());
  c.u32(m.measurement_count());
  c.u32s(m.safe_runs());
  c.u32s(m.disc_runs());
  c.f64(m.radius_quantum_m());
  c.u16s(m.radii());
  c.u64(m.polygons().size());
  for (const auto& p : m.polygons()) {
    c.ring(p.outer());
    c.u64(p.holes().size());
    for (const auto& h : p.holes()) c.ring(h);
  }
  return c.value();
}

void seal(msg::SafeRegion& region) {
  region.crc32(safe_region_crc(region));
}

namespace {

template <typename T>
std::string str(T v) {
  if constexpr (std::is_floating_point_v<T>) {
    return core::format_number(static_cast<double>(v));
  } else {
    return std::to_string(v);
  }
}

bool check_ring(const msg::Ring& r, const core::GridParams& g, const std::string& field,
                std::string& why) {
  if (r.points().size() < 3) {
    why = field + ": got " + str(r.points().size()) + " vertices, expected at least 3";
    return false;
  }
  const double tol = g.resolution * 1e-6;
  const double x0 = g.origin.x - tol, y0 = g.origin.y - tol;
  const double x1 = g.origin.x + g.nx * g.resolution + tol;
  const double y1 = g.origin.y + g.ny * g.resolution + tol;
  for (std::size_t i = 0; i < r.points().size(); ++i) {
    const auto& p = r.points()[i];
    if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || p.x() < x0 || p.x() > x1 || p.y() < y0 ||
        p.y() > y1) {
      why = field + ".points[" + str(i) + "]: got (" + str(p.x()) + ", " + str(p.y()) +
            "), expected a finite point inside the grid";
      return false;
    }
  }
  return true;
}

}  // namespace

std::optional<mission::CertificateClaim> decode_safe_region(const msg::SafeRegion& m,
                                                            const core::GridParams* expected,
                                                            std::string& why, long long max_cells) {
  const auto& gm = m.grid();
  if (!std::isfinite(gm.origin_x()) || !std::isfinite(gm.origin_y())) {
    why = "grid.origin: got (" + str(gm.origin_x()) + ", " + str(gm.origin_y()) +
          "), expected finite metres";
    return std::nullopt;
  }
  if (!(std::isfinite(gm.resolution()) && gm.resolution() > 0.0)) {
    why = "grid.resolution: got " + str(gm.resolution()) + ", expected finite metres > 0";
    return std::nullopt;
  }
  const long long cap = std::min<long long>(max_cells, core::GridParams::kMaxCells);
  // In 64-bit unsigned arithmetic: two 32-bit factors cannot overflow it (in long long they could,
  // and a wrapped product would pass the cap: found by fuzz_certificate).
  if (gm.nx() < 1 || gm.ny() < 1 ||
      static_cast<unsigned long long>(gm.nx()) * gm.ny() > static_cast<unsigned long long>(cap)) {
    why = "grid.nx, grid.ny: got " + str(gm.nx()) + " x " + str(gm.ny()) +
          ", expected >= 1 each and at most " + str(cap) + " cells";
    return std::nullopt;
  }
  const core::GridParams g = from_msg(gm);
  if (expected != nullptr &&
      (g.nx != expected->nx || g.ny != expected->ny || g.resolution != expected->resolution ||
       g.origin.x != expected->origin.x || g.origin.y != expected->origin.y)) {
    why = "grid: got " + str(g.nx) + "x" + str(g.ny) + " cells of " + str(g.resolution) +
          " m at (" + str(g.origin.x) + ", " + str(g.origin.y) + "), expected " +
          str(expected->nx) + "x" + str(expected->ny) + " cells of " + str(expected->resolution) +
          " m at (" + str(expected->origin.x) + ", " + str(expected->origin.y) + ")";
    return std::nullopt;
  }
  if (!(std::isfinite(m.beta()) && m.beta() >= 0.0)) {
    why = "beta: got " + str(m.beta()) + ", expected finite >= 0";
    return std::nullopt;
  }
  if (!(std::isfinite(m.lipschitz()) && m.lipschitz() >= 0.0)) {
    why = "lipschitz: got " + str(m.lipschitz()) + ", expected finite >= 0";
    return std::nullopt;
  }
  if (!std::isfinite(m.h())) {
    why = "h: got " + str(m.h()) + ", expected finite";
    return std::nullopt;
  }
  const std::size_t n = static_cast<std::size_t>(g.nx) * static_cast<std::size_t>(g.ny);
  auto safe = decode_runs(m.safe_runs(), n);
  if (!safe) {
    why = "safe_runs: got " + str(m.safe_runs().size()) + " runs not summing to the grid's " +
          str(n) + " cells";
    return std::nullopt;
  }
  auto discs = decode_runs(m.disc_runs(), n);
  if (!discs) {
    why = "disc_runs: got " + str(m.disc_runs().size()) + " runs not summing to the grid's " +
          str(n) + " cells";
    return std::nullopt;
  }
  std::size_t disc_count = 0;
  for (std::size_t k = 0; k < n; ++k) disc_count += (*discs)[k];
  if (m.radii().size() != disc_count) {
    why = "radii: got " + str(m.radii().size()) + " values, expected one per disc cell (" +
          str(disc_count) + ")";
    return std::nullopt;
  }
  if (!(std::isfinite(m.radius_quantum_m()) && m.radius_quantum_m() > 0.0)) {
    why = "radius_quantum_m: got " + str(m.radius_quantum_m()) + ", expected finite metres > 0";
    return std::nullopt;
  }
  for (std::size_t i = 0; i < m.polygons().size(); ++i) {
    const auto& p = m.polygons()[i];
    const std::string f = "polygons[" + str(i) + "]";
    if (!check_ring(p.outer(), g, f + ".outer", why)) return std::nullopt;
    for (std::size_t j = 0; j < p.holes().size(); ++j) {
      if (!check_ring(p.holes()[j], g, f + ".holes[" + str(j) + "]", why)) return std::nullopt;
    }
  }
  const std::uint32_t crc = safe_region_crc(m);
  if (crc != m.crc32()) {
    why = "crc32: got " + str(m.crc32()) + ", expected " + str(crc) + " (content corrupted)";
    return std::nullopt;
  }

  mission::CertificateClaim d;
  d.mission_id = m.header().mission_id();
  d.seq = m.header().seq();
  d.sim_time_ns = m.header().sim_time_ns();
  d.epoch = m.epoch();
  d.iteration = m.iteration();
  d.measurement_count = m.measurement_count();
  d.grid = g;
  d.beta = m.beta();
  d.lipschitz = m.lipschitz();
  d.h = m.h();
  const core::Grid grid(g);
  d.discs.reserve(disc_count);
  std::size_t i = 0;
  for (std::size_t k = 0; k < n; ++k) {
    if ((*discs)[k] == 0) continue;
    d.discs.push_back({grid.centre(static_cast<core::CellIndex>(k)),
                       safety::radius_of_units(m.radii()[i++], m.radius_quantum_m())});
  }
  d.safe = std::move(*safe);
  d.disc_cells = std::move(*discs);
  d.polygons.reserve(m.polygons().size());
  for (const auto& p : m.polygons()) d.polygons.push_back(from_msg(p));
  return d;
}

}  // namespace saegt::transport
