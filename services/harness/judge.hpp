#pragma once
/// @file
/// The harness's certificate judge.

#include <memory>

#include "saegt/core/grid.hpp"
#include "saegt/geometry/cell_region.hpp"
#include "saegt/planning/footprint_region.hpp"
#include "saegt/safety/certificate.hpp"
#include "saegt/sim/world.hpp"

namespace saegt::harness {

/// Judges every simulated period against the certificate valid for it (both runners use it, so
/// `uncertified_steps` means the same in process and over DDS). Whole steps and whole bodies:
/// - a point agent's step is certified when the whole segment lies in the union of discs
///   (safety::Certificate::covers_segment, exact up to rounding);
/// - a disc body's step is certified when the disc swept along the whole motion lies inside U,
///   the union of the strictly certified squares (U ⊆ the discs; the rover only ever drives in
///   polygons inside U). Decided with planning::FootprintRegion on U's exact outline (exact
///   predicates): a straight motion as its capsule, an arc as chords of at most pi/8 whose
///   capsules are widened by their sagitta (a superset of the arc's sweep, so a step judged
///   certified is certified).
/// Building U's region costs O(|D| + outline) once per certificate, lazily.
class CertificateJudge {
 public:
  explicit CertificateJudge(const core::Grid& grid) : grid_(grid) {}
  /// The certificate valid from now on; `strict` (its strictly certified cells) is computed when
  /// null.
  void set(std::shared_ptr<const safety::Certificate> discs,
           std::shared_ptr<const geometry::CellMask> strict = nullptr);
  bool has_certificate() const { return discs_ != nullptr; }
  /// Whether the whole segment [a, b] is certified (false without a certificate).
  bool segment_certified(core::Vec2 a, core::Vec2 b) const;
  /// Whether the body disc of `radius` swept along `motion` lies inside U (false without one).
  bool footprint_certified(const sim::Sweep& motion, double radius);

 private:
  core::Grid grid_;
  std::shared_ptr<const safety::Certificate> discs_;
  std::shared_ptr<const geometry::CellMask> strict_;
  double region_radius_ = -1.0;
  std::shared_ptr<const planning::FootprintRegion> region_;  // U for region_radius_
};

}  // namespace saegt::harness
