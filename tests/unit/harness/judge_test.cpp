// The simulator's certificate judge: whole step segments for the scout, the rover's footprint
// swept along straight motions and arcs, against the certificate valid for the period.
#include <gtest/gtest.h>

#include <cmath>

#include "judge.hpp"
#include "test_util.hpp"

namespace saegt::harness {
namespace {

using core::Vec2;

core::Grid grid() {
  return test::grid_of(40, 40, 0.1);
}

// An L-shaped certified region: discs covering the cells of x < 1 or y < 1 (metres).
std::shared_ptr<const safety::Certificate> l_shape() {
  const core::Grid g = grid();
  std::vector<safety::Disc> discs;
  for (core::CellIndex k = 0; k < g.size(); ++k) {
    const Vec2 c = g.centre(k);
    if (c.x < 1.0 || c.y < 1.0) discs.push_back({c, 0.08});
  }
  return std::make_shared<const safety::Certificate>(g, discs);
}

sim::Sweep segment(Vec2 a, Vec2 b) {
  sim::Sweep s;
  s.a = a;
  s.b = b;
  return s;
}

TEST(CertificateJudge, NothingIsCertifiedWithoutACertificate) {
  CertificateJudge j(grid());
  EXPECT_FALSE(j.segment_certified({0.5, 0.5}, {0.6, 0.5}));
  EXPECT_FALSE(j.footprint_certified(segment({0.5, 0.5}, {0.6, 0.5}), 0.1));
}

// A step whose end points are certified but which cuts the inner corner of the L is not.
TEST(CertificateJudge, ScoutStepsAreJudgedWhole) {
  CertificateJudge j(grid());
  j.set(l_shape());
  EXPECT_TRUE(j.segment_certified({0.5, 0.5}, {3.5, 0.5}));
  EXPECT_TRUE(j.segment_certified({0.5, 3.0}, {0.5, 0.5}));
  EXPECT_FALSE(j.segment_certified({1.5, 0.7}, {0.7, 1.5}));  // passes (1.1, 1.1)
}

// The footprint: a disc of 0.25 m swept along the motion; the same motion of a smaller body
// passes where the larger one does not, and an arc is judged along the arc, not its chord.
TEST(CertificateJudge, RoverFootprintsAreSweptWhole) {
  CertificateJudge j(grid());
  j.set(l_shape());
  EXPECT_TRUE(j.footprint_certified(segment({0.4, 0.4}, {3.0, 0.4}), 0.25));
  EXPECT_FALSE(j.footprint_certified(segment({0.4, 0.8}, {3.0, 0.8}), 0.25));  // top edge y = 1
  EXPECT_TRUE(j.footprint_certified(segment({0.4, 0.8}, {3.0, 0.8}), 0.1));
  // Standing still: the disc itself.
  EXPECT_TRUE(j.footprint_certified(segment({0.5, 0.5}, {0.5, 0.5}), 0.4));
  EXPECT_FALSE(j.footprint_certified(segment({0.5, 0.5}, {0.5, 0.5}), 0.6));
  // A half turn of radius 0.6 around (1.5, 0.2), from (2.1, 0.2) to (0.9, 0.2) over the top:
  // its chord stays low, the arc rises to y = 0.8 and the 0.25 m body beyond y = 1.
  sim::Sweep arc;
  arc.arc = true;
  arc.centre = {1.5, 0.2};
  arc.r = 0.6;
  arc.theta0 = 0.0;
  arc.dtheta = M_PI;
  arc.a = arc.at(0.0);
  arc.b = arc.at(1.0);
  EXPECT_TRUE(j.footprint_certified(segment(arc.a, arc.b), 0.15));
  EXPECT_FALSE(j.footprint_certified(arc, 0.25));
  EXPECT_TRUE(j.footprint_certified(arc, 0.15));
}

}  // namespace
}  // namespace saegt::harness
