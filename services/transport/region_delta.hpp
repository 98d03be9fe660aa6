#pragma once
/// @file
/// Certificates as deltas against a keyframe (msg::SafeRegionDelta), so that an update's size
/// follows what changed in it rather than the size of the certified set. DDS-free (the generated
/// message structs only).
///
/// **Why a delta is small.** S_t only grows, the disc cells (S_{t-1} with l_t >= h) only grow and
/// their radii only rise (l never decreases), and a time step changes l only near the new
/// measurements. So against a keyframe, the entries that differ are the cells near the
/// measurements since that keyframe, plus the cells whose polygon label changed (the certified
/// polygons grow where the certificate did).
///
/// **The protocol.** A scout writes a keyframe, a whole SafeRegion on saegt/<agent>/safe_region,
/// then deltas against it on saegt/<agent>/safe_region_delta, each against the same keyframe
/// (never against the previous delta), until a delta would exceed DeltaParams::max_delta_bytes or
/// the keyframe itself; then it writes a new keyframe. The keyframe topic keeps its last sample
/// (certificate QoS: TRANSIENT_LOCAL, KEEP_LAST 1) and the delta topic its last 8 (stream QoS,
/// so that a reader matching while the first time steps go by still gets them); a late joiner
/// needs the keyframe and the last delta. Every update has its own header.seq, so a receiver's
/// acceptance (seq increasing, growth monotone) runs on the rebuilt certificates exactly as on
/// whole ones.
///
/// **Cost** per update, n cells, p polygons: the writer O(n (1 + p)) (the cells decoded and
/// compared with the keyframe's, then the delta rebuilt once as a receiver would); a receiver
/// O(n (1 + p)) to rebuild, then the verification of a whole certificate. bench_certificate:
/// 80 ms and 54 ms at 2000 x 2000 with 1.09 x 10^6 certified cells.
///
/// **What a receiver checks** (RegionAssembler): the delta's own CRC, that it holds the keyframe
/// the delta names (seq and CRC), the delta's sizes, and that the rebuilt SafeRegion's CRC is the
/// one the scout computed over its whole certificate (`region_crc32`), so a rebuild that differs
/// from what the scout certified in any bit is refused. The rebuilt certificate is then verified
/// exactly (mission::verify_certificate), as every SafeRegion: nothing here is trusted.
///
/// **Polygons.** A polygon is carried as the label of the cells whose centre it contains
/// (polygon_labels) and rebuilt as the exact outline of those cells (geometry::trace_outline).
/// That reproduces the scout's polygons exactly when they are such outlines (what the scout
/// publishes: mission::published_polygons); the encoder rebuilds every delta itself and writes a
/// keyframe instead whenever the rebuild would differ, so any polygon still reaches receivers.

#include <algorithm>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "saegt/core/grid.hpp"
#include "saegt_msgs.h"

namespace saegt::transport {

/// The per-cell entries of a SafeRegion, the unit a delta changes.
struct RegionCells {
  static constexpr std::uint8_t kSafe = 1;  ///< flag bit: the cell is in S_t
  static constexpr std::uint8_t kDisc = 2;  ///< flag bit: the cell carries a disc
  std::vector<std::uint8_t> flags;          ///< per cell, row-major
  std::vector<std::uint16_t> radii;         ///< per cell: its disc's radius units (0 without)
  std::vector<std::uint8_t> labels;         ///< per cell: 0, or k + 1 inside polygon k
};

/// Polygon label of every cell of `grid`: k + 1 when polygon k's even-odd interior (outer ring
/// and holes) contains the cell's centre, 0 when none does. nullopt when two polygons contain
/// one centre or there are more than 255 polygons. Scanline over cell-centre rows, half-open in
/// y: O(cells + sum over edges of the rows they span + crossings log crossings).
std::optional<std::vector<std::uint8_t>> polygon_labels(
    const core::Grid& grid, const std::vector<msg::PolygonWithHoles>& polygons);

/// The cells of `region` on `grid` (which must be the region's grid), or nullopt and `why` (the
/// field, the value, what was expected) when its masks do not sum to the grid's cells, the
/// radii are not one per disc cell, or its polygons cannot be labelled. O(cells + polygons).
std::optional<RegionCells> region_cells(const msg::SafeRegion& region, const core::Grid& grid,
                                        std::string& why);

/// CRC-32 (zlib) of a SafeRegionDelta, the value `crc32` must hold: the fields in IDL order by
/// the rule of safe_region_crc (codec.hpp), skipping header.stamp_ns, header.stamp_utc_ns and
/// crc32; octet sequences as a uint64 LE count then one byte each. O(message).
std::uint32_t safe_region_delta_crc(const msg::SafeRegionDelta& delta);
/// Sets `delta.crc32`.
void seal(msg::SafeRegionDelta& delta);

/// Bytes of the XCDR1 body of a message (without the 4-byte encapsulation header), computed
/// from its field sizes with CDR alignment. O(polygon vertices) for a SafeRegion, O(1) for a
/// delta.
std::size_t cdr_size(const msg::SafeRegion& region);
std::size_t cdr_size(const msg::SafeRegionDelta& delta);

/// Most polygons a delta carries (a fleet's components holding its agents: at most 65 agents;
/// more polygons travel as keyframes). Bounds a receiver's rebuild cost, O(cells) per polygon.
inline constexpr std::uint32_t kMaxDeltaPolygons = 64;

/// Rebuilds the SafeRegion that `delta` stands for from `keyframe` (a decoded keyframe: its
/// message and cells) or returns nullopt and `why`. Checks, in order: the delta's CRC; that
/// base_seq and base_crc32 are the keyframe's; changed_runs summing to the grid's cells; one
/// flag (bits 0-1 only) and one label (at most polygon_count, at most kMaxDeltaPolygons) per
/// changed cell; one
/// radius per changed disc cell; every label's cells making exactly one outline; the rebuilt
/// message's CRC equal to region_crc32. Cost O(cells x (1 + polygon_count) + boundary) and a
/// copy of the keyframe's sequences.
std::optional<msg::SafeRegion> apply_delta(const msg::SafeRegion& keyframe,
                                           const RegionCells& keyframe_cells,
                                           const msg::SafeRegionDelta& delta, std::string& why);

/// Parameters of the writer's choice between a delta and a keyframe.
struct DeltaParams {
  bool enabled = true;                   ///< false: every update is a keyframe
  std::size_t max_delta_bytes = 65'536;  ///< a delta above this (cdr_size) becomes a keyframe
};

/// The writer's side: for each sealed SafeRegion the scout would write, a delta against the
/// last keyframe, or nothing (write the SafeRegion, which becomes the keyframe).
///
/// A keyframe is written for the first update, when the grid, beta, lipschitz, h, the radius
/// quantum or the agent change, when the delta would be larger than max_delta_bytes or than the
/// whole SafeRegion, and when rebuilding the delta (apply_delta, as a receiver does) would not
/// give back the SafeRegion bit for bit (for example polygons that are not outlines of cells).
/// Cost per update O(cells x (1 + polygons) + boundary); memory O(cells) for the keyframe.
class RegionDeltaEncoder {
 public:
  explicit RegionDeltaEncoder(DeltaParams params = {}) : params_(params) {}
  /// The delta (sealed, its header the region's) to write instead of `region`, or nullopt to
  /// write `region` itself as the new keyframe. `region` must be sealed.
  std::optional<msg::SafeRegionDelta> encode(const msg::SafeRegion& region);
  std::uint64_t keyframes() const { return keyframes_; }
  std::uint64_t deltas() const { return deltas_; }
  /// Why the last keyframe was written (for logs): "no keyframe yet", "a delta of N bytes", ...
  const std::string& last_keyframe_reason() const { return reason_; }

 private:
  bool take_as_keyframe(const msg::SafeRegion& region);

  DeltaParams params_;
  std::optional<msg::SafeRegion> keyframe_;
  RegionCells keyframe_cells_;
  std::uint64_t keyframes_ = 0, deltas_ = 0;
  std::string reason_;
};

/// A receiver's verification and acceptance of one whole certificate (CertificateIntake::offer
/// for the rover and the simulator): true when it accepted it.
using AcceptRegion = std::function<bool(const msg::SafeRegion&)>;

/// The receiver's side, for one scout: turns keyframes and deltas, in any order of arrival,
/// into whole SafeRegions and hands each to the receiver's `accept`, exactly as if the scout had
/// written them whole.
///
/// A keyframe becomes the base only when `accept` accepted it, or when it is bit for bit (seq and
/// CRC) the last certificate `accept` accepted (a restarted scout sends its current certificate
/// again as a keyframe, which acceptance refuses as not newer), and it is newer than the base.
/// So a forged keyframe, which verification refuses, cannot displace the genuine base and starve
/// the genuine deltas. A delta against the base is rebuilt (apply_delta) and handed on; a delta
/// against an older keyframe is outdated and dropped (stale()); a delta against a newer keyframe
/// than the base waits (at most kMaxWaiting, the lowest seqs kept) until that keyframe is
/// accepted, then they are rebuilt in seq order. Memory: one keyframe and kMaxWaiting deltas.
/// Receivers that know the mission's grid pass it, so a foreign grid is refused before anything is
/// allocated for it.
class RegionAssembler {
 public:
  /// `expected_grid` (copied) or, without it, grids of at most `max_cells` cells.
  explicit RegionAssembler(const core::GridParams* expected_grid = nullptr,
                           long long max_cells = core::GridParams::kMaxCells);

  /// Hands `keyframe` to `accept`, and then the SafeRegion of a waiting delta against it; a
  /// refusal of the assembler's own (masks that do not decode, a delta that does not rebuild)
  /// goes to `rejected` as one line.
  void add(const msg::SafeRegion& keyframe, const AcceptRegion& accept,
           std::vector<std::string>& rejected);
  /// Hands the SafeRegion `delta` stands for to `accept`, or its one-line refusal to `rejected`
  /// (nothing when it waits or is outdated).
  void add(const msg::SafeRegionDelta& delta, const AcceptRegion& accept,
           std::vector<std::string>& rejected);

  /// The receiver holds an accepted certificate of seq `seq` from elsewhere (another scout of a
  /// fleet, whose certificates are the same): from now on a delta up to that seq is neither
  /// rebuilt nor handed to `accept` (it could not replace what the receiver holds), only counted
  /// (superseded()). Keyframes are still handed on, so the base and its protection against
  /// forged keyframes are unchanged. Lowering it is ignored. O(1).
  void hold(std::uint64_t seq) { held_ = std::max(held_, seq); }

  /// The seq of the keyframe held as the base.
  std::optional<std::uint64_t> base_seq() const;
  std::uint64_t stale() const { return stale_; }
  std::uint64_t superseded() const { return superseded_; }
  static constexpr std::size_t kMaxWaiting = 8;

 private:
  bool grid_acceptable(const msg::GridGeometry& grid, std::string& why) const;
  void rebuild(const msg::SafeRegionDelta& delta, const AcceptRegion& accept,
               std::vector<std::string>& rejected);

  std::optional<core::GridParams> expected_;
  long long max_cells_;
  std::optional<msg::SafeRegion> base_;
  RegionCells base_cells_;
  std::map<std::uint64_t, msg::SafeRegionDelta> waiting_;  ///< by header.seq
  std::uint64_t stale_ = 0;
  std::uint64_t held_ = 0, superseded_ = 0;
  std::optional<std::pair<std::uint64_t, std::uint32_t>> last_accepted_;  ///< (seq, crc32)
};

}  // namespace saegt::transport
