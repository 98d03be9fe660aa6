// Motion-quality figures of a walked path.
#include "record.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace saegt::record {
namespace {

using core::Vec2;

TEST(HeadingReversals, ASmoothPathHasNone) {
  std::vector<Vec2> arc;
  for (int i = 0; i <= 100; ++i) {
    const double t = i * 0.03;  // a 3 rad arc: turning, never back
    arc.push_back({std::cos(t), std::sin(t)});
  }
  EXPECT_EQ(heading_reversals(arc), 0);
  // A right-angle corner is a turn, not a reversal.
  EXPECT_EQ(heading_reversals({{0, 0}, {1, 0}, {1, 1}}), 0);
  EXPECT_EQ(heading_reversals({}), 0);
  EXPECT_EQ(heading_reversals({{0, 0}, {1, 0}}), 0);
}

TEST(HeadingReversals, AnOscillationCountsEveryReversal) {
  // Forward, back, forward, back: three reversals.
  EXPECT_EQ(heading_reversals({{0, 0}, {1, 0}, {0.5, 0}, {1.5, 0}, {1, 0}}), 3);
  // A turn of 135 degrees is a reversal; one of 90 degrees is not.
  EXPECT_EQ(heading_reversals({{0, 0}, {1, 0}, {0, 1}}), 1);
}

}  // namespace
}  // namespace saegt::record
