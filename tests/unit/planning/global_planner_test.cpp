// The OMPL planner inside certified regions: status codes, every planner, Reeds-Shepp, and 100
// random start/goal pairs in random certified regions checked against the certificate's discs.
#include "saegt/planning/global_planner.hpp"

#include <gtest/gtest.h>

#include "planning_cases.hpp"
#include "saegt/core/error.hpp"

namespace saegt::planning {
namespace {

using core::Vec2;

std::shared_ptr<const FootprintRegion> box_with_hole(double r) {
  geometry::PolygonWithHoles p;
  p.outer = {{0, 0}, {20, 0}, {20, 10}, {0, 10}};
  p.holes.push_back({{8, 2}, {8, 8}, {12, 8}, {12, 2}});
  geometry::PolygonWithHoles island;
  island.outer = {{25, 0}, {30, 0}, {30, 5}, {25, 5}};
  FootprintParams fp;
  fp.radius = r;
  return std::make_shared<const FootprintRegion>(std::vector<geometry::PolygonWithHoles>{p, island},
                                                 fp);
}

TEST(GlobalPlanner, StatusCodes) {
  PlannerParams pp;
  pp.planner = PlannerKind::kRRTConnect;
  pp.time_budget_s = 0.2;
  GlobalPlanner planner(pp);
  const auto region = box_with_hole(0.5);
  EXPECT_EQ(planner.plan(region, {{{0.2, 5}, 0}, {{18, 5}, 0}}).status,
            PlanStatus::kStartOutsideCertified);  // too close to the border for r = 0.5
  EXPECT_EQ(planner.plan(region, {{{2, 5}, 0}, {{10, 5}, 0}}).status,
            PlanStatus::kGoalOutsideCertified);  // in the hole
  EXPECT_EQ(planner.plan(region, {{{2, 5}, 0}, {{27, 2}, 0}}).status, PlanStatus::kNoValidPath);
  EXPECT_EQ(planner.plan(nullptr, {{{2, 5}, 0}, {{18, 5}, 0}}).status,
            PlanStatus::kStartOutsideCertified);
  EXPECT_STREQ(to_string(PlanStatus::kTimeout), "TIMEOUT");
  EXPECT_THROW(planner_from_string("dubins"), core::ConfigError);
  PlannerParams bad;
  bad.time_budget_s = 0;
  EXPECT_THROW(GlobalPlanner{bad}, core::ConfigError);
  bad = {};
  bad.planner = PlannerKind::kPRMstar;
  bad.turning_radius = 1.0;
  EXPECT_THROW(GlobalPlanner{bad}, core::ConfigError);
}

TEST(GlobalPlanner, EveryPlannerGoesAroundTheHole) {
  const auto region = box_with_hole(0.5);
  // Optimum around the hole's corners (8, 8)-(12, 8) with clearance: about 2*sqrt(6^2+3^2)+4.
  const double lower_bound = 2 * std::sqrt(36.0 + 9.0) + 4.0;
  for (PlannerKind k :
       {PlannerKind::kRRTConnect, PlannerKind::kRRTstar, PlannerKind::kInformedRRTstar,
        PlannerKind::kPRMstar, PlannerKind::kBITstar}) {
    SCOPED_TRACE(to_string(k));
    PlannerParams pp;
    pp.planner = k;
    pp.time_budget_s = 0.3;
    GlobalPlanner planner(pp);
    const PlanResult r = planner.plan(region, {{{2, 5}, 0}, {{18, 5}, 0}});
    ASSERT_TRUE(r) << to_string(r.status);
    EXPECT_TRUE(path_inside(*region, r.path));
    EXPECT_GE(r.length, lower_bound - 1e-6);
    EXPECT_LE(r.length, 1.25 * lower_bound);
    EXPECT_NEAR(r.length, core::polyline_length(r.path), 1e-9);
  }
}

// The default planner is the exact one, in R² and with a turning radius; OMPL answers only as its
// fallback (here: never).
TEST(GlobalPlanner, DefaultIsTheExactPlanner) {
  const auto region = box_with_hole(0.5);
  PlannerParams pp;
  EXPECT_EQ(pp.planner, PlannerKind::kExact);
  const PlanResult r = GlobalPlanner(pp).plan(region, {{{2, 5}, 0}, {{18, 5}, 0}});
  ASSERT_TRUE(r);
  EXPECT_EQ(r.used, PlannerKind::kExact);
  // Closed form around the corners (8, 8) and (12, 8) with arcs of radius 0.5: tangents
  // sqrt(45 - 0.25), arcs 0.5 (acos(0.5 / sqrt(45)) - atan2(-3, -6) - 3 pi / 2) each, 4 m on top.
  const double d = std::sqrt(45.0);
  const double arc = 0.5 * (std::atan2(-3.0, -6.0) - std::acos(0.5 / d) + 2 * M_PI - M_PI / 2);
  EXPECT_NEAR(r.length, 2 * std::sqrt(d * d - 0.25) + 2 * arc + 4.0, 1e-3);
  pp.turning_radius = 0.8;
  const PlanResult c = GlobalPlanner(pp).plan(region, {{{2, 5}, M_PI / 2}, {{18, 5}, 0}});
  ASSERT_TRUE(c);
  EXPECT_EQ(c.used, PlannerKind::kExact);
  EXPECT_NEAR(c.path.front().theta, M_PI / 2, 1e-12);
  EXPECT_GT(c.length, r.length);
  EXPECT_EQ(planner_from_string("exact"), PlannerKind::kExact);
}

TEST(GlobalPlanner, ReedsSheppPathIsDenseAndInside) {
  const auto region = box_with_hole(0.4);
  PlannerParams pp;
  pp.planner = PlannerKind::kBITstar;
  pp.turning_radius = 1.5;
  pp.time_budget_s = 1.0;
  GlobalPlanner planner(pp);
  const PlanResult r = planner.plan(region, {{{2, 5}, M_PI / 2}, {{18, 5}, -M_PI / 2}});
  ASSERT_TRUE(r) << to_string(r.status);
  EXPECT_TRUE(path_inside(*region, r.path));
  for (std::size_t i = 1; i < r.path.size(); ++i) {
    EXPECT_LE((r.path[i].p - r.path[i - 1].p).norm(), 0.2 + 1e-9);
  }
  EXPECT_GE(r.length, core::polyline_length(r.path) - 1e-6);  // chords are shorter than the curve
}

// 100 feasible random pairs in random certified regions (fast planner; the default planner's run
// is the slow test planning_pairs_default).
TEST(GlobalPlanner, HundredRandomPairsStayInsideTheCertificate) {
  PlannerParams pp;
  pp.planner = PlannerKind::kRRTConnect;
  pp.time_budget_s = 0.2;
  const auto s = test::run_pairs(pp, 0.3, 100);
  std::cout << "pairs " << s.pairs << ", succeeded " << s.succeeded << ", failed " << s.failed
            << ", outside " << s.outside << "\n";
  EXPECT_EQ(s.pairs, 100);
  EXPECT_EQ(s.outside, 0);
  EXPECT_LE(s.failed, 5);
}

// Negative control of the dense check: a path through one uncertified point is caught, and so
// is a path that merely grazes the border with the footprint.
TEST(GlobalPlanner, DenseCheckCatchesLeavingPaths) {
  const auto c = test::random_case(1, 0.3);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 30.0);
  int tried = 0, caught = 0;
  while (tried < 50) {
    const auto a = test::random_valid(*c.region, rng), b = test::random_valid(*c.region, rng);
    const Vec2 q{u(rng), u(rng)};
    if (!a || !b || c.certificate->contains(q)) continue;
    ++tried;
    caught += test::inside_certificate(*c.certificate, {{*a, 0}, {q, 0}, {*b, 0}}, 0.3) ? 0 : 1;
  }
  EXPECT_EQ(caught, tried);
  // A footprint centre inside the certificate whose footprint pokes out: caught.
  int grazing = 0;
  for (const auto& d : c.certificate->discs()) {
    const Vec2 p = d.centre + Vec2{d.radius - 0.1, 0.0};
    if (!c.certificate->contains(p + Vec2{0.3, 0.0})) {
      ++grazing;
      EXPECT_FALSE(test::inside_certificate(*c.certificate, {{p, 0}}, 0.3));
    }
  }
  EXPECT_GT(grazing, 0);
}

}  // namespace
}  // namespace saegt::planning
