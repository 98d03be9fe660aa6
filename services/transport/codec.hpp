#pragma once
/// @file
/// Conversions between the algorithm's types and the wire types of idl/saegt_msgs.idl, and the
/// decoding of a certificate's encoding into a mission::CertificateClaim, which receivers then
/// verify with mission::CertificateAcceptor. No Fast DDS headers (the message structs need only
/// Fast CDR).
///
/// SafeRegion wire format: S_t and the disc cells as run-length masks (runs alternate off/on,
/// starting with off), one 16-bit radius per disc cell in units of `radius_quantum_m`, rounded
/// down so that the decoded union of discs lies inside the scout's (conservative), polygons in
/// metres, and a zlib CRC-32 of a canonical little-endian serialisation of every field except
/// `crc32` and the header's two stamps (safe_region_crc). The CRC only detects corruption; whether
/// a certificate may be trusted is mission::CertificateAcceptor's decision.

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "saegt/core/grid.hpp"
#include "saegt/geometry/cell_region.hpp"
#include "saegt/mission/certificate_acceptance.hpp"
#include "saegt/mission/rover_agent.hpp"
#include "saegt/mission/scout_agent.hpp"
#include "saegt/safety/certificate.hpp"
#include "saegt_msgs.h"

namespace saegt::transport {

/// Radius unit value meaning +inf (L = 0).
inline constexpr std::uint16_t kInfiniteRadius = safety::kInfiniteRadiusUnits;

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

/// CRC-32 (zlib) of a SafeRegion's content, the value `crc32` must hold. It is computed over a
/// canonical byte string that any language can rebuild from the IDL alone: the fields in IDL
/// order (agent_id, header.mission_id, header.frame_id, header.seq, header.sim_time_ns, epoch,
/// iteration,
/// grid.origin_x, grid.origin_y, grid.resolution, grid.nx, grid.ny, beta, lipschitz, h,
/// measurement_count, safe_runs, disc_runs, radius_quantum_m, radii, polygons), skipping
/// header.stamp_ns, header.stamp_utc_ns and crc32; integers little-endian at their IDL width,
/// doubles as their IEEE-754 binary64 bit pattern little-endian, strings and sequences as a uint64
/// LE count followed by their elements (strings: bytes), polygons as a count, then per polygon its
/// outer ring, a count of holes and the holes, a ring being a count of points then x, y per point.
std::uint32_t safe_region_crc(const msg::SafeRegion& region);
/// Sets `region.crc32`.
void seal(msg::SafeRegion& region);

/// Decodes the encoding of a SafeRegion into a claim for mission::CertificateAcceptor, which
/// decides whether it may be trusted. On failure returns nullopt and sets `why` to one line
/// naming the field, the value and what was expected. Checks only the encoding: finite grid
/// geometry of at most `max_cells` cells (equal to `expected_grid` when given, so a receiver
/// never allocates for a foreign grid), finite beta/L/h, mask runs summing to nx * ny, one
/// radius per disc cell, a finite positive radius quantum, finite polygon vertices inside the
/// grid, rings of at least 3 points, and the CRC. O(|D| + discs + vertices).
std::optional<mission::CertificateClaim> decode_safe_region(
    const msg::SafeRegion& region, const core::GridParams* expected_grid, std::string& why,
    long long max_cells = core::GridParams::kMaxCells);

/// Grid geometry conversions.
msg::GridGeometry to_msg(const core::GridParams& grid);
core::GridParams from_msg(const msg::GridGeometry& grid);

/// Polygon conversions.
msg::PolygonWithHoles to_msg(const geometry::PolygonWithHoles& polygon);
geometry::PolygonWithHoles from_msg(const msg::PolygonWithHoles& polygon);

// --- The lockstep protocol: ticks, answers, histories (round trips in codec_test.cpp). ---------
// Encoders set every header field but stamp_ns/stamp_utc_ns (make_header's) from their
// arguments; decoders assume the caller checked mission_id and agent_id. Times: sim seconds in
// the domain, nanoseconds on the wire (round to nearest).

std::uint64_t to_ns(double seconds);
double to_seconds(std::uint64_t ns);

/// The scout's tick: its AgentState (seq = tick, pending_measurements = readings) and, when it
/// has readings, the Measurement with the same seq.
struct ScoutTickMessages {
  msg::AgentState state;
  std::optional<msg::Measurement> readings;
};
ScoutTickMessages encode_scout_tick(const std::string& agent, const std::string& mission_id,
                                    const mission::ScoutTick& tick);
/// `readings` must be the Measurement of the same seq when state.pending_measurements > 0.
mission::ScoutTick decode_scout_tick(const msg::AgentState& state,
                                     const msg::Measurement* readings);

msg::AgentState encode_rover_tick(const std::string& agent, const std::string& mission_id,
                                  const mission::RoverTick& tick);
mission::RoverTick decode_rover_tick(const msg::AgentState& state);

/// A scout's answer for `tick` (vx, vy, measure, done, certificate_seq).
msg::VelocityCommand encode_answer(const std::string& agent, const std::string& mission_id,
                                   std::uint64_t tick, double now_s,
                                   const mission::ScoutAnswer& answer);
/// time_step is set when the certificate_seq differs from `previous_certificate_seq`.
mission::ScoutAnswer decode_answer(const msg::VelocityCommand& command,
                                   std::uint64_t previous_certificate_seq);

/// A rover's answer for `tick` (vx = forward speed, omega; `plan_seq` the certificate its plan
/// was checked against).
msg::VelocityCommand encode_rover_command(const std::string& agent, const std::string& mission_id,
                                          std::uint64_t tick, double now_s,
                                          const mission::RoverCommand& command, bool done,
                                          std::uint64_t plan_seq);

msg::ScoutHistory encode_history(const std::string& agent, const std::string& mission_id,
                                 double now_s, const mission::ScoutHistory& history);
mission::ScoutHistory decode_history(const msg::ScoutHistory& history);

/// Fallback reasons as {reason, count}, sorted by reason.
std::vector<msg::ReasonCount> encode_reasons(const std::map<std::string, long>& reasons);
std::map<std::string, long> decode_reasons(const std::vector<msg::ReasonCount>& reasons);

// --- What the scout publishes after a time step. ----------------------------------------------

/// The certificate content of the scout's current state, with `polygons` (built by the scout
/// from the quantised discs).
CertificateContent certificate_content(const mission::ScoutMission& scout,
                                       const core::GridParams& grid,
                                       std::vector<geometry::PolygonWithHoles> polygons);
/// G_t and the expansion counts g_t. O(|G_t|).
msg::Frontier encode_frontier(const mission::ScoutMission& scout);
/// The target and the planned path. O(path).
msg::Subgoal encode_subgoal(const mission::ScoutMission& scout);

/// Everything the scout publishes after a time step (headers and agent ids left to the caller).
struct TimeStepMessages {
  msg::SafeRegion region;  ///< not sealed yet (seal() after setting the header)
  msg::Frontier frontier;
  msg::Subgoal subgoal;
  std::vector<msg::TraversabilityMap> tiles;  ///< all tiles with `all_tiles`, else changed ones
};
TimeStepMessages encode_time_step(const mission::ScoutMission& scout, const core::GridParams& grid,
                                  core::Vec2 position, bool all_tiles);
/// The same for a fleet's scout: the polygons of the components that hold any of `positions`
/// (mission::published_polygons over positions).
TimeStepMessages encode_time_step(const mission::ScoutMission& scout, const core::GridParams& grid,
                                  const std::vector<core::Vec2>& positions, bool all_tiles);

/// Cells per side of a map tile.
inline constexpr std::uint32_t kMapTile = 64;
/// The map tiles (mu, l, u quantised to 16 bits per tile: l rounded down, u up) that `all`
/// or whose intervals changed in the last update. O(cells of the tiles).
std::vector<msg::TraversabilityMap> encode_map_tiles(const mission::ScoutMission& scout,
                                                     const core::GridParams& grid, bool all);

// --- Statuses (header and agent_id set by the caller). ---------------------------------------

/// The scout's status: counters, certified area (|S_t| res^2), distance to `goal` (-1 without
/// one), compute-time quantiles, in `state`.
msg::MissionStatus encode_scout_status(const mission::ScoutAgent& scout, msg::AgentMode state,
                                       core::Vec2 position, double resolution,
                                       const std::optional<core::Vec2>& goal);
/// The rover's status (state, REACHED_GOAL once done, the reason as detail, counters) at
/// `position`.
msg::MissionStatus encode_rover_status(const mission::RoverMission& rover, core::Vec2 position);
/// The rover's plan (status NONE before the first attempt) and the certificate it was checked
/// against.
msg::RoverPlan encode_rover_plan(const mission::RoverMission& rover);

}  // namespace saegt::transport
