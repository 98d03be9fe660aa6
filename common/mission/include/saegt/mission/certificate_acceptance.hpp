#pragma once
/// @file
/// The acceptance policy every receiver of a scout's certificate applies before it trusts it
/// (the rover, the simulator, any tool that acts on it). DDS-free: the transport decodes the
/// wire message into a CertificateClaim (checking only its encoding), this decides whether the
/// claim may be used, and the clock is injected.
///
/// A claim is accepted only when all of these hold (checked in this order, cheapest first; the
/// first failure is reported with the SafeRegion field it concerns):
/// 1. `header.mission_id` is the mission's; `grid` is the mission's grid, bit for bit; `h`,
///    `lipschitz` and `beta` equal the mission's values where the receiver knows them.
/// 2. `header.seq` is above the current certificate's, `header.sim_time_ns` not below it.
/// 3. Sizes: one S_t flag and one disc flag per cell, one disc per disc cell, centred exactly on
///    its cell's centre, with a radius that is >= 0 and finite (+inf only when lipschitz = 0).
/// 4. The disc cells are a subset of S_t (`disc_runs`): discs belong to S_{t-1} ⊆ S_t.
/// 5. Monotone growth: S_t and the disc cells contain the current certificate's, and no radius
///    is smaller than before (the safe set never shrinks, l never decreases, and the radius
///    quantum is fixed per grid: safety::radius_quantum). So the certified region, and the
///    squares polygons are checked against, only grow.
/// 6. Every ring of every polygon is simple and correctly oriented (outer counter-clockwise,
///    holes clockwise), decided with exact predicates.
/// 7. **Every polygon lies inside the union of the decoded discs.** Argument: M =
///    `geometry::strictly_certified_cells` of the decoded discs (a cell counts when one disc
///    covers its whole square, decided conservatively, so each square of M is inside a disc);
///    `geometry::find_uncovered_cell` then decides exactly (exact orientation predicates on the
///    given doubles) that the polygon's even-odd interior lies inside the union of the squares of
///    M. Hence polygon ⊆ squares(M) ⊆ union of discs. The scout builds the polygons it publishes
///    from exactly these decoded discs and squares, so its own certificates always pass.
///    M is asked only for the cells the polygons meet, each cell's own disc first (it covers
///    its square in the common case r >= res / sqrt(2)), then the discs within reach; with
///    radii above 12 cells the whole mask is built instead.
///    Cost O(|D| + cells the polygons meet x (2 reach + 1)^2 in the worst case, typically
///    O(1) per cell) + O(cells along the polygon edges); bench_safety: about 6 ms at 1000 x
///    1000 (see the README).
/// A rejected claim changes nothing: the previous certificate stays in force.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "saegt/core/grid.hpp"
#include "saegt/geometry/cell_region.hpp"
#include "saegt/safety/certificate.hpp"

namespace saegt::mission {

/// A certificate as received, not yet trusted (the decoded content of a SafeRegion message).
struct CertificateClaim {
  std::string mission_id;
  std::uint64_t seq = 0;
  std::uint64_t sim_time_ns = 0;
  std::uint32_t epoch = 0, iteration = 0, measurement_count = 0;
  core::GridParams grid;
  geometry::CellMask safe;        ///< S_t, one flag per cell, row-major
  geometry::CellMask disc_cells;  ///< cells carrying a disc, row-major
  /// The discs, in row-major order of `disc_cells`; metres.
  std::vector<safety::Disc> discs;
  std::vector<geometry::PolygonWithHoles> polygons;  ///< metres
  double beta = 0.0, lipschitz = 0.0, h = 0.0;
};

/// A claim that passed acceptance: immutable, shared between readers.
struct AcceptedCertificate {
  CertificateClaim claim;
  std::shared_ptr<const safety::Certificate> certificate;  ///< the claim's discs
  std::size_t safe_count = 0;                              ///< |S_t|
  double accepted_at_s = 0.0;  ///< the injected clock's time of acceptance
};

/// What a receiver expects of every certificate of its mission.
struct AcceptanceParams {
  std::string mission_id;
  core::GridParams grid;
  std::optional<double> h, lipschitz, beta;  ///< checked for exact equality when set
};

/// Why a claim was refused: the SafeRegion field and one line naming the value and what was
/// expected.
struct Rejection {
  std::string field;
  std::string reason;
  std::string text() const { return field + ": " + reason; }
};

/// Checks `claim` against `params` and the current certificate `previous` (nullptr: none yet).
/// On success returns nullopt and, when `out` is given, fills its `safe_count` (not its claim
/// nor its certificate: CertificateAcceptor::offer builds the disc index once it trusts the
/// claim). Cost as in the file comment; O(|D|)
/// memory.
std::optional<Rejection> verify_certificate(const CertificateClaim& claim,
                                            const AcceptanceParams& params,
                                            const AcceptedCertificate* previous,
                                            AcceptedCertificate* out = nullptr);

/// The result of offering a claim.
struct Verdict {
  std::shared_ptr<const AcceptedCertificate> accepted;  ///< set when accepted
  std::optional<Rejection> rejection;                   ///< set when refused
  explicit operator bool() const { return accepted != nullptr; }
};

/// Holds the certificate in force for one receiver and counts what it accepted and refused.
class CertificateAcceptor {
 public:
  explicit CertificateAcceptor(AcceptanceParams params) : params_(std::move(params)) {}

  /// Verifies `claim` (verify_certificate); when it passes it becomes the current certificate,
  /// stamped with `now_s` (the caller's clock, seconds). A refusal leaves everything unchanged.
  Verdict offer(CertificateClaim claim, double now_s);

  /// The certificate in force (nullptr before the first acceptance).
  const std::shared_ptr<const AcceptedCertificate>& current() const { return current_; }
  /// Seconds since the current certificate was accepted, by the injected clock.
  std::optional<double> age(double now_s) const;
  std::uint64_t accepted() const { return accepted_; }
  std::uint64_t rejected() const { return rejected_; }
  const AcceptanceParams& params() const { return params_; }

 private:
  AcceptanceParams params_;
  std::shared_ptr<const AcceptedCertificate> current_;
  std::uint64_t accepted_ = 0, rejected_ = 0;
};

}  // namespace saegt::mission
