// Slow: 100 feasible random pairs in random certified regions with the rover's default planner
// (InformedRRT*, 0.5 s each), every path checked densely against the certificate's discs.
#include <gtest/gtest.h>

#include "planning_cases.hpp"

namespace saegt::planning {
namespace {

TEST(GlobalPlannerSlow, HundredRandomPairsWithTheDefaultPlanner) {
  const PlannerParams pp;  // the default planner and budget
  const auto s = test::run_pairs(pp, 0.3, 100);
  std::cout << to_string(pp.planner) << ": pairs " << s.pairs << ", succeeded " << s.succeeded
            << ", failed " << s.failed << ", outside " << s.outside << "\n";
  EXPECT_EQ(s.pairs, 100);
  EXPECT_EQ(s.outside, 0);
  EXPECT_LE(s.failed, 5);
}

}  // namespace
}  // namespace saegt::planning
