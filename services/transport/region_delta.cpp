#include "region_delta.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>

#include "canonical_crc.hpp"
#include "codec.hpp"
#include "saegt/geometry/cell_region.hpp"

namespace saegt::transport {

namespace {

/// The first cell index whose centre is at or beyond coordinate `v` along an axis with lines
/// `origin + i res`: ceil((v - origin) / res - 0.5).
long long first_centre_at_or_after(double v, double origin, double res) {
  return static_cast<long long>(std::ceil((v - origin) / res - 0.5));
}

std::string count_text(std::size_t n) {
  return std::to_string(n);
}

}  // namespace

std::optional<std::vector<std::uint8_t>> polygon_labels(
    const core::Grid& grid, const std::vector<msg::PolygonWithHoles>& polygons) {
  if (polygons.size() > 255) return std::nullopt;
  const core::GridParams& g = grid.params();
  std::vector<std::uint8_t> labels(static_cast<std::size_t>(grid.size()), 0);
  std::vector<std::vector<double>> rows(static_cast<std::size_t>(g.ny));
  std::vector<int> touched;
  for (std::size_t j = 0; j < polygons.size(); ++j) {
    auto add_ring = [&](const msg::Ring& ring) {
      const auto& pts = ring.points();
      for (std::size_t i = 0; i < pts.size(); ++i) {
        const auto& a = pts[i];
        const auto& b = pts[(i + 1) % pts.size()];
        if (!(a.y() != b.y())) continue;  // horizontal (or NaN): crosses no centre row
        const double y0 = std::min(a.y(), b.y()), y1 = std::max(a.y(), b.y());
        // Rows whose centre y is in [y0, y1): half-open, so a vertex is counted once.
        const long long r0 = std::max(0LL, first_centre_at_or_after(y0, g.origin.y, g.resolution));
        const long long r1 =
            std::min<long long>(g.ny, first_centre_at_or_after(y1, g.origin.y, g.resolution));
        for (long long r = r0; r < r1; ++r) {
          const double yc = g.origin.y + (static_cast<double>(r) + 0.5) * g.resolution;
          const double x = a.x() + (yc - a.y()) * (b.x() - a.x()) / (b.y() - a.y());
          auto& row = rows[static_cast<std::size_t>(r)];
          if (row.empty()) touched.push_back(static_cast<int>(r));
          row.push_back(x);
        }
      }
    };
    add_ring(polygons[j].outer());
    for (const auto& h : polygons[j].holes()) add_ring(h);
    const auto label = static_cast<std::uint8_t>(j + 1);
    for (int r : touched) {
      auto& row = rows[static_cast<std::size_t>(r)];
      std::sort(row.begin(), row.end());
      for (std::size_t i = 0; i + 1 < row.size(); i += 2) {
        const long long c0 =
            std::max(0LL, first_centre_at_or_after(row[i], g.origin.x, g.resolution));
        const long long c1 = std::min<long long>(
            g.nx, first_centre_at_or_after(row[i + 1], g.origin.x, g.resolution));
        for (long long c = c0; c < c1; ++c) {
          std::uint8_t& l = labels[static_cast<std::size_t>(grid.index(static_cast<int>(c), r))];
          if (l != 0) return std::nullopt;  // two polygons (or an odd ring) hold one centre
          l = label;
        }
      }
      row.clear();
    }
    touched.clear();
  }
  return labels;
}

std::optional<RegionCells> region_cells(const msg::SafeRegion& region, const core::Grid& grid,
                                        std::string& why) {
  const std::size_t n = static_cast<std::size_t>(grid.size());
  const auto safe = decode_runs(region.safe_runs(), n);
  if (!safe) {
    why = "safe_runs: got " + count_text(region.safe_runs().size()) +
          " runs not summing to the grid's " + count_text(n) + " cells";
    return std::nullopt;
  }
  const auto discs = decode_runs(region.disc_runs(), n);
  if (!discs) {
    why = "disc_runs: got " + count_text(region.disc_runs().size()) +
          " runs not summing to the grid's " + count_text(n) + " cells";
    return std::nullopt;
  }
  RegionCells c;
  c.flags.resize(n);
  c.radii.assign(n, 0);
  std::size_t r = 0;
  for (std::size_t k = 0; k < n; ++k) {
    c.flags[k] = static_cast<std::uint8_t>(((*safe)[k] ? RegionCells::kSafe : 0) |
                                           ((*discs)[k] ? RegionCells::kDisc : 0));
    if ((*discs)[k]) {
      if (r == region.radii().size()) break;
      c.radii[k] = region.radii()[r++];
    }
  }
  const std::size_t disc_count =
      static_cast<std::size_t>(std::count(discs->begin(), discs->end(), 1));
  if (region.radii().size() != disc_count) {
    why = "radii: got " + count_text(region.radii().size()) +
          " values, expected one per disc cell (" + count_text(disc_count) + ")";
    return std::nullopt;
  }
  auto labels = polygon_labels(grid, region.polygons());
  if (!labels) {
    why = "polygons: got " + count_text(region.polygons().size()) +
          " polygons that cannot be labelled by cells (more than 255, or two holding one cell "
          "centre)";
    return std::nullopt;
  }
  c.labels = std::move(*labels);
  return c;
}

std::uint32_t safe_region_delta_crc(const msg::SafeRegionDelta& m) {
  CanonicalCrc c;
  c.key_and_header(m.agent_id(), m.header());
  c.u64(m.base_seq());
  c.u32(m.base_crc32());
  c.u32(m.epoch());
  c.u32(m.iteration());
  c.u32(m.measurement_count());
  c.u32s(m.changed_runs());
  c.u8s(m.flags());
  c.u16s(m.radii());
  c.u8s(m.labels());
  c.u32(m.polygon_count());
  c.u32(m.region_crc32());
  return c.value();
}

void seal(msg::SafeRegionDelta& delta) {
  delta.crc32(safe_region_delta_crc(delta));
}

std::size_t cdr_size(const msg::SafeRegion& region) {
  return msg::SafeRegion::getCdrSerializedSize(region);
}

std::size_t cdr_size(const msg::SafeRegionDelta& delta) {
  return msg::SafeRegionDelta::getCdrSerializedSize(delta);
}

std::optional<msg::SafeRegion> apply_delta(const msg::SafeRegion& keyframe, const RegionCells& base,
                                           const msg::SafeRegionDelta& d, std::string& why) {
  if (safe_region_delta_crc(d) != d.crc32()) {
    why = "crc32: got " + std::to_string(d.crc32()) + ", expected " +
          std::to_string(safe_region_delta_crc(d)) + " (the delta is corrupt)";
    return std::nullopt;
  }
  if (d.base_seq() != keyframe.header().seq() || d.base_crc32() != keyframe.crc32()) {
    why = "base_seq, base_crc32: got " + std::to_string(d.base_seq()) + ", " +
          std::to_string(d.base_crc32()) + ", expected the keyframe held (" +
          std::to_string(keyframe.header().seq()) + ", " + std::to_string(keyframe.crc32()) + ")";
    return std::nullopt;
  }
  const core::Grid grid(from_msg(keyframe.grid()));
  const std::size_t n = base.flags.size();
  const auto changed = decode_runs(d.changed_runs(), n);
  if (!changed) {
    why = "changed_runs: got " + count_text(d.changed_runs().size()) +
          " runs not summing to the grid's " + count_text(n) + " cells";
    return std::nullopt;
  }
  const std::size_t m = static_cast<std::size_t>(std::count(changed->begin(), changed->end(), 1));
  if (d.flags().size() != m || d.labels().size() != m) {
    why = "flags, labels: got " + count_text(d.flags().size()) + " and " +
          count_text(d.labels().size()) + " values, expected one per changed cell (" +
          count_text(m) + ")";
    return std::nullopt;
  }
  if (d.polygon_count() > kMaxDeltaPolygons) {
    why = "polygon_count: got " + std::to_string(d.polygon_count()) + ", expected at most " +
          std::to_string(kMaxDeltaPolygons);
    return std::nullopt;
  }
  std::size_t disc_changes = 0;
  for (std::size_t i = 0; i < m; ++i) {
    if (d.flags()[i] > (RegionCells::kSafe | RegionCells::kDisc)) {
      why = "flags[" + count_text(i) + "]: got " + std::to_string(d.flags()[i]) +
            ", expected bits 0 (S_t) and 1 (disc) only";
      return std::nullopt;
    }
    if (d.labels()[i] > d.polygon_count()) {
      why = "labels[" + count_text(i) + "]: got " + std::to_string(d.labels()[i]) +
            ", expected at most polygon_count (" + std::to_string(d.polygon_count()) + ")";
      return std::nullopt;
    }
    disc_changes += (d.flags()[i] & RegionCells::kDisc) != 0;
  }
  if (d.radii().size() != disc_changes) {
    why = "radii: got " + count_text(d.radii().size()) +
          " values, expected one per changed disc cell (" + count_text(disc_changes) + ")";
    return std::nullopt;
  }

  // The rebuilt entries: the keyframe's, with the changed cells' replaced.
  std::vector<std::uint8_t> safe(n), disc(n), labels(base.labels);
  std::vector<std::uint16_t> radii;
  radii.reserve(keyframe.radii().size() + disc_changes);
  std::size_t i = 0, r = 0;
  for (std::size_t k = 0; k < n; ++k) {
    std::uint8_t f = base.flags[k];
    std::uint16_t radius = base.radii[k];
    if ((*changed)[k]) {
      f = d.flags()[i];
      labels[k] = d.labels()[i];
      if (f & RegionCells::kDisc) radius = d.radii()[r++];
      ++i;
    }
    safe[k] = (f & RegionCells::kSafe) ? 1 : 0;
    disc[k] = (f & RegionCells::kDisc) ? 1 : 0;
    if (disc[k]) radii.push_back(radius);
  }

  msg::SafeRegion out;
  out.agent_id(d.agent_id());
  out.header(d.header());
  out.epoch(d.epoch());
  out.iteration(d.iteration());
  out.grid(keyframe.grid());
  out.beta(keyframe.beta());
  out.lipschitz(keyframe.lipschitz());
  out.h(keyframe.h());
  out.measurement_count(d.measurement_count());
  out.safe_runs(encode_runs(safe));
  out.disc_runs(encode_runs(disc));
  out.radius_quantum_m(keyframe.radius_quantum_m());
  out.radii(std::move(radii));
  geometry::CellMask mask(n);
  for (std::uint32_t j = 1; j <= d.polygon_count(); ++j) {
    for (std::size_t k = 0; k < n; ++k) mask[k] = labels[k] == j ? 1 : 0;
    const std::vector<geometry::PolygonWithHoles> outline = geometry::trace_outline(grid, mask);
    if (outline.size() != 1) {
      why = "labels: the cells of polygon " + std::to_string(j - 1) + " make " +
            count_text(outline.size()) + " outlines, expected 1";
      return std::nullopt;
    }
    out.polygons().push_back(to_msg(outline.front()));
  }
  out.crc32(d.region_crc32());
  if (const std::uint32_t crc = safe_region_crc(out); crc != d.region_crc32()) {
    why = "region_crc32: the rebuilt certificate's CRC is " + std::to_string(crc) + ", expected " +
          std::to_string(d.region_crc32());
    return std::nullopt;
  }
  return out;
}

// --- The writer. ----------------------------------------------------------------------------

bool RegionDeltaEncoder::take_as_keyframe(const msg::SafeRegion& region) {
  ++keyframes_;
  std::string why;
  const core::Grid grid(from_msg(region.grid()));
  auto cells = region_cells(region, grid, why);
  if (!cells) {  // cannot be a base: the next update is a keyframe too
    keyframe_.reset();
    return false;
  }
  keyframe_ = region;
  keyframe_cells_ = std::move(*cells);
  return true;
}

std::optional<msg::SafeRegionDelta> RegionDeltaEncoder::encode(const msg::SafeRegion& region) {
  const auto same_frame = [&](const msg::SafeRegion& k) {
    const auto &a = k.grid(), &b = region.grid();
    return k.agent_id() == region.agent_id() &&
           k.header().mission_id() == region.header().mission_id() &&
           a.origin_x() == b.origin_x() && a.origin_y() == b.origin_y() &&
           a.resolution() == b.resolution() && a.nx() == b.nx() && a.ny() == b.ny() &&
           k.beta() == region.beta() && k.lipschitz() == region.lipschitz() &&
           k.h() == region.h() && k.radius_quantum_m() == region.radius_quantum_m();
  };
  if (!params_.enabled || !keyframe_ || !same_frame(*keyframe_)) {
    reason_ = !params_.enabled ? "deltas off" : !keyframe_ ? "no keyframe yet" : "a new frame";
    take_as_keyframe(region);
    return std::nullopt;
  }
  std::string why;
  const core::Grid grid(from_msg(region.grid()));
  const auto cells = region_cells(region, grid, why);
  if (!cells) {
    reason_ = why;
    take_as_keyframe(region);
    return std::nullopt;
  }
  const std::size_t n = cells->flags.size();
  std::vector<std::uint8_t> changed(n, 0);
  msg::SafeRegionDelta d;
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint8_t f = cells->flags[k];
    if (f != keyframe_cells_.flags[k] || cells->labels[k] != keyframe_cells_.labels[k] ||
        ((f & RegionCells::kDisc) && cells->radii[k] != keyframe_cells_.radii[k])) {
      changed[k] = 1;
      d.flags().push_back(f);
      d.labels().push_back(cells->labels[k]);
      if (f & RegionCells::kDisc) d.radii().push_back(cells->radii[k]);
    }
  }
  if (region.polygons().size() > kMaxDeltaPolygons) {
    reason_ = std::to_string(region.polygons().size()) + " polygons";
    take_as_keyframe(region);
    return std::nullopt;
  }
  d.agent_id(region.agent_id());
  d.header(region.header());
  d.base_seq(keyframe_->header().seq());
  d.base_crc32(keyframe_->crc32());
  d.epoch(region.epoch());
  d.iteration(region.iteration());
  d.measurement_count(region.measurement_count());
  d.changed_runs(encode_runs(changed));
  d.polygon_count(static_cast<std::uint32_t>(region.polygons().size()));
  d.region_crc32(region.crc32());
  seal(d);
  if (cdr_size(d) > params_.max_delta_bytes || cdr_size(d) >= cdr_size(region)) {
    reason_ = "a delta of " + std::to_string(cdr_size(d)) + " bytes";
    take_as_keyframe(region);
    return std::nullopt;
  }
  // What a receiver will rebuild must be this region, bit for bit.
  if (!apply_delta(*keyframe_, keyframe_cells_, d, why)) {
    reason_ = "the delta would not rebuild it: " + why;
    take_as_keyframe(region);
    return std::nullopt;
  }
  ++deltas_;
  return d;
}

// --- The receiver. --------------------------------------------------------------------------

RegionAssembler::RegionAssembler(const core::GridParams* expected_grid, long long max_cells)
    : max_cells_(std::min(max_cells, core::GridParams::kMaxCells)) {
  if (expected_grid != nullptr) expected_ = *expected_grid;
}

std::optional<std::uint64_t> RegionAssembler::base_seq() const {
  if (!base_) return std::nullopt;
  return base_->header().seq();
}

bool RegionAssembler::grid_acceptable(const msg::GridGeometry& gm, std::string& why) const {
  // The same checks as decode_safe_region's, before anything is allocated for the grid.
  if (!std::isfinite(gm.origin_x()) || !std::isfinite(gm.origin_y()) ||
      !(std::isfinite(gm.resolution()) && gm.resolution() > 0.0) || gm.nx() < 1 || gm.ny() < 1 ||
      static_cast<unsigned long long>(gm.nx()) * gm.ny() >
          static_cast<unsigned long long>(max_cells_)) {
    why = "grid: got " + std::to_string(gm.nx()) + " x " + std::to_string(gm.ny()) +
          " cells, expected finite geometry of at most " + std::to_string(max_cells_) + " cells";
    return false;
  }
  if (expected_) {
    const core::GridParams g = from_msg(gm);
    if (g.nx != expected_->nx || g.ny != expected_->ny || g.resolution != expected_->resolution ||
        g.origin.x != expected_->origin.x || g.origin.y != expected_->origin.y) {
      why = "grid: got " + std::to_string(g.nx) + "x" + std::to_string(g.ny) +
            " cells, expected the mission's grid";
      return false;
    }
  }
  return true;
}

void RegionAssembler::add(const msg::SafeRegion& keyframe, const AcceptRegion& accept,
                          std::vector<std::string>& rejected) {
  const bool accepted = accept(keyframe);
  if (accepted) {
    last_accepted_ = {keyframe.header().seq(), keyframe.crc32()};
  } else if (last_accepted_ != std::pair(keyframe.header().seq(), keyframe.crc32())) {
    return;  // refused, and not the certificate in force sent again (a restarted scout does)
  }
  if (base_ && keyframe.header().seq() <= base_->header().seq()) return;
  std::string why;
  if (!grid_acceptable(keyframe.grid(), why)) {
    rejected.push_back("keyframe " + std::to_string(keyframe.header().seq()) + ": " + why);
    return;
  }
  const core::Grid grid(from_msg(keyframe.grid()));
  auto cells = region_cells(keyframe, grid, why);
  if (!cells) {
    rejected.push_back("keyframe " + std::to_string(keyframe.header().seq()) + ": " + why);
    return;
  }
  base_ = keyframe;
  base_cells_ = std::move(*cells);
  // The waiting deltas against it, in seq order; those against older keyframes are outdated.
  for (auto it = waiting_.begin(); it != waiting_.end();) {
    if (it->second.base_seq() > keyframe.header().seq()) {
      ++it;
      continue;
    }
    if (it->second.base_seq() == keyframe.header().seq()) {
      rebuild(it->second, accept, rejected);
    } else {
      ++stale_;
    }
    it = waiting_.erase(it);
  }
}

void RegionAssembler::add(const msg::SafeRegionDelta& delta, const AcceptRegion& accept,
                          std::vector<std::string>& rejected) {
  if (delta.header().seq() <= held_) {
    ++superseded_;
    return;
  }
  if (!base_ || delta.base_seq() > base_->header().seq()) {
    // Its keyframe has not been accepted yet: it waits, the kMaxWaiting lowest seqs kept (a CRC
    // check first, so a corrupt one takes no place; a flood of high seqs cannot push out the
    // genuine next one).
    if (safe_region_delta_crc(delta) != delta.crc32()) {
      rejected.push_back("delta " + std::to_string(delta.header().seq()) +
                         ": crc32: the delta is corrupt");
      return;
    }
    waiting_[delta.header().seq()] = delta;
    if (waiting_.size() > kMaxWaiting) waiting_.erase(std::prev(waiting_.end()));
    return;
  }
  if (delta.base_seq() < base_->header().seq()) {
    ++stale_;  // against an older keyframe: a newer certificate is held already
    return;
  }
  rebuild(delta, accept, rejected);
}

void RegionAssembler::rebuild(const msg::SafeRegionDelta& delta, const AcceptRegion& accept,
                              std::vector<std::string>& rejected) {
  if (delta.header().seq() <= held_) {
    ++superseded_;
    return;
  }
  std::string why;
  if (auto region = apply_delta(*base_, base_cells_, delta, why)) {
    if (accept(*region)) last_accepted_ = {region->header().seq(), region->crc32()};
  } else {
    rejected.push_back("delta " + std::to_string(delta.header().seq()) + ": " + why);
  }
}

}  // namespace saegt::transport
