#pragma once
/// @file
/// Conversions between the algorithm's types and the wire types of idl/saegt_msgs.idl, and the
/// validation every receiver applies before trusting a certificate. No Fast DDS headers (the
/// message structs need only Fast CDR).
///
/// SafeRegion wire format: S_t and the disc cells as run-length masks (runs alternate off/on,
/// starting with off), one 16-bit radius per disc cell in units of `radius_quantum_m`, rounded
/// down so that the decoded union of discs lies inside the scout's (conservative), polygons in
/// metres, and a zlib CRC-32 over every field except `crc32` and `header.stamp_ns`.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "saegt/core/grid.hpp"
#include "saegt/geometry/cell_region.hpp"
#include "saegt/safety/certificate.hpp"
#include "saegt_msgs.h"

namespace saegt::transport {

/// Radius unit value meaning +inf (L = 0).
inline constexpr std::uint16_t kInfiniteRadius = 65535;

/// Run-length encoding of a 0/1 mask (alternating runs, first run "off", possibly 0). O(n).
std::vector<std::uint32_t> encode_runs(const std::vector<std::uint8_t>& mask);
/// Inverse of encode_runs; nullopt unless the runs sum to exactly `n` (and no run after the
/// first is 0).
std::optional<std::vector<std::uint8_t>> decode_runs(const std::vector<std::uint32_t>& runs,
                                                     std::size_t n);

/// What the scout certifies at one time step.
struct CertificateContent {
  core::GridParams grid;
  std::vector<std::uint8_t> safe;                    ///< S_t, row-major
  const safety::Certificate* certificate = nullptr;  ///< discs centred on cell centres
  std::vector<geometry::PolygonWithHoles> polygons;  ///< certified polygon(s), metres
  double beta = 0.0, lipschitz = 0.0, h = 0.0;
  std::uint32_t epoch = 0, iteration = 0, measurement_count = 0;
};

/// Builds a SafeRegion (header fields other than stamp_ns must be set by the caller before
/// seal()). O(|D| + discs + polygon vertices).
msg::SafeRegion encode_safe_region(const CertificateContent& content);

/// CRC-32 (zlib) of a SafeRegion's content, the value `crc32` must hold.
std::uint32_t safe_region_crc(const msg::SafeRegion& region);
/// Sets `region.crc32`.
void seal(msg::SafeRegion& region);

/// A received certificate that passed validation: immutable, shared between readers.
struct DecodedSafeRegion {
  core::GridParams grid;
  std::vector<std::uint8_t> safe;
  std::shared_ptr<const safety::Certificate> certificate;
  std::vector<geometry::PolygonWithHoles> polygons;
  std::uint64_t seq = 0;
  std::uint32_t epoch = 0, iteration = 0, measurement_count = 0;
  double beta = 0.0, lipschitz = 0.0, h = 0.0;
  std::size_t safe_count = 0;
};

/// Validates and decodes. On failure returns nullopt and sets `why` to one line naming the field,
/// the value and what was expected. `expected_grid`, when given, must match exactly.
/// Checks: finite geometry, mask runs summing to nx * ny, disc cells inside S_t, one radius per
/// disc cell, finite beta/L/h in range, finite polygon vertices inside the grid, rings of at
/// least 3 points, and the CRC. (Sequence order is the receiver's business.)
std::optional<DecodedSafeRegion> decode_safe_region(const msg::SafeRegion& region,
                                                    const core::GridParams* expected_grid,
                                                    std::string& why);

/// Grid geometry conversions.
msg::GridGeometry to_msg(const core::GridParams& grid);
core::GridParams from_msg(const msg::GridGeometry& grid);

/// Polygon conversions.
msg::PolygonWithHoles to_msg(const geometry::PolygonWithHoles& polygon);
geometry::PolygonWithHoles from_msg(const msg::PolygonWithHoles& polygon);

}  // namespace saegt::transport
