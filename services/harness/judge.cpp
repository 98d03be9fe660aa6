#include "judge.hpp"

#include <cmath>

namespace saegt::harness {

void CertificateJudge::set(std::shared_ptr<const safety::Certificate> discs,
                           std::shared_ptr<const geometry::CellMask> strict) {
  if (discs == discs_) return;
  discs_ = std::move(discs);
  strict_ = std::move(strict);
  region_.reset();
}

bool CertificateJudge::segment_certified(core::Vec2 a, core::Vec2 b) const {
  return discs_ != nullptr && discs_->covers_segment(a, b);
}

bool CertificateJudge::footprint_certified(const sim::Sweep& motion, double radius) {
  if (discs_ == nullptr) return false;
  if (!region_ || region_radius_ != radius) {
    if (!strict_) {
      strict_ = std::make_shared<const geometry::CellMask>(
          geometry::strictly_certified_cells(grid_, *discs_));
    }
    planning::FootprintParams fp;
    fp.radius = radius;
    region_ = std::make_shared<const planning::FootprintRegion>(
        geometry::trace_outline(grid_, *strict_), fp);
    region_radius_ = radius;
  }
  if (!motion.arc) return region_->contains_capsule(motion.a, motion.b);
  const int pieces = std::max(1, static_cast<int>(std::ceil(std::abs(motion.dtheta) / (M_PI / 8))));
  const double step = std::abs(motion.dtheta) / pieces;
  const double sagitta = motion.r * (1.0 - std::cos(0.5 * step));
  for (int i = 0; i < pieces; ++i) {
    if (!region_->contains_capsule(motion.at(static_cast<double>(i) / pieces),
                                   motion.at(static_cast<double>(i + 1) / pieces), sagitta)) {
      return false;
    }
  }
  return true;
}

}  // namespace saegt::harness
