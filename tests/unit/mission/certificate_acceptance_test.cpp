// The receivers' acceptance policy: every rule refuses with the field it concerns, genuine
// certificates (built as the scout builds them) always pass, the attack of a polygon larger than
// its discs is refused, and a refusal leaves the certificate in force.
#include "saegt/mission/certificate_acceptance.hpp"

#include <gtest/gtest.h>

#include "saegt_test/grids.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <random>

#include "saegt/geometry/certified_region.hpp"
#include "saegt/geometry/polygon_check.hpp"

namespace saegt::mission {
namespace {

using core::Vec2;

core::GridParams grid_params() {
  return test::grid_params(40, 32, 0.1, {-1.3, 0.7});
}

// A claim as the scout publishes it: discs quantised as on the wire, in row-major order, and
// the exact polygon of the component around `robot` built from those quantised discs.
CertificateClaim claim_of(const core::GridParams& gp, const std::vector<safety::Disc>& discs,
                          std::uint64_t seq, Vec2 robot) {
  const core::Grid grid(gp);
  const safety::Certificate q = safety::quantise_down(safety::Certificate(grid, discs));
  CertificateClaim c;
  c.mission_id = "test/seed=1";
  c.seq = seq;
  c.sim_time_ns = seq * 1000;
  c.grid = gp;
  c.h = 1000.0;
  c.lipschitz = 50.0;
  c.beta = 9.0;
  c.safe.assign(static_cast<std::size_t>(grid.size()), 0);
  c.disc_cells = c.safe;
  std::vector<std::pair<core::CellIndex, safety::Disc>> sorted;
  for (const auto& d : q.discs()) sorted.push_back({*grid.cell_of(d.centre), d});
  std::sort(sorted.begin(), sorted.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  for (const auto& [k, d] : sorted) {
    c.safe[k] = c.disc_cells[k] = 1;
    c.discs.push_back(d);
  }
  if (auto r = geometry::build_certified_region(grid, q, robot); r.region) {
    c.polygons.push_back(r.region->exact);
  }
  return c;
}

AcceptanceParams params() {
  AcceptanceParams p;
  p.mission_id = "test/seed=1";
  p.grid = grid_params();
  p.h = 1000.0;
  p.lipschitz = 50.0;
  p.beta = 9.0;
  return p;
}

// A blob of discs around the robot, growing with `step`.
std::vector<safety::Disc> blob(int step, std::mt19937_64& rng) {
  const core::Grid grid(grid_params());
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::vector<safety::Disc> d;
  const Vec2 c = grid.centre(grid.index(20, 16));
  for (core::CellIndex k = 0; k < grid.size(); ++k) {
    const Vec2 p = grid.centre(k);
    if ((p - c).norm() < 0.3 + 0.1 * step) d.push_back({p, 0.08 + 0.1 * u01(rng)});
  }
  return d;
}

TEST(CertificateAcceptance, GenuineGrowingCertificatesAllPass) {
  std::mt19937_64 rng(3);
  CertificateAcceptor a(params());
  const core::Grid grid(grid_params());
  const Vec2 robot = grid.centre(grid.index(20, 16));
  std::vector<safety::Disc> discs;
  for (int step = 0; step < 12; ++step) {
    // Discs only grow: keep the old radii (l never decreases), add new ones.
    std::vector<safety::Disc> fresh = blob(step, rng);
    for (auto& f : fresh) {
      for (const auto& old : discs) {
        if (old.centre == f.centre) f.radius = std::max(f.radius, old.radius);
      }
    }
    discs = fresh;
    const Verdict v = a.offer(claim_of(grid_params(), discs, 10 + step, robot), 0.5 * step);
    ASSERT_TRUE(v) << v.rejection->text();
    ASSERT_EQ(v.accepted->claim.polygons.size(), 1u);
  }
  EXPECT_EQ(a.accepted(), 12u);
  EXPECT_EQ(a.rejected(), 0u);
  EXPECT_DOUBLE_EQ(*a.age(7.0), 7.0 - 5.5);  // injected clock
}

// The scout's polygon built from full-precision discs can exceed the quantised discs the wire
// carries (one radius quantum): the receiver refuses it; built from the quantised discs, it
// passes.
TEST(CertificateAcceptance, PolygonsMustComeFromTheQuantisedDiscs) {
  const core::GridParams gp = grid_params();
  const core::Grid grid(gp);
  const Vec2 c = grid.centre(grid.index(10, 10));
  // Covers the 3x3 block at full precision by a hair, far less than the quantum (the grid's
  // diagonal / 65534, 7.8e-5 m); a second disc far away.
  const double corner = std::hypot(1.5 * gp.resolution, 1.5 * gp.resolution);
  std::vector<safety::Disc> discs{{c, corner * (1.0 + 1e-9)},
                                  {grid.centre(grid.index(35, 28)), 0.5}};
  CertificateClaim genuine = claim_of(gp, discs, 1, c);
  AcceptanceParams p = params();
  EXPECT_FALSE(verify_certificate(genuine, p, nullptr).has_value());
  CertificateClaim from_full = genuine;
  const safety::Certificate full(grid, discs);
  const auto r = geometry::build_certified_region(grid, full, c);
  ASSERT_TRUE(r);
  from_full.polygons = {r.region->exact};
  const auto why = verify_certificate(from_full, p, nullptr);
  ASSERT_TRUE(why.has_value());
  EXPECT_EQ(why->field, "polygons[0]");
}

TEST(CertificateAcceptance, EveryRuleNamesItsField) {
  std::mt19937_64 rng(5);
  const core::Grid grid(grid_params());
  const Vec2 robot = grid.centre(grid.index(20, 16));
  const auto discs = blob(4, rng);
  CertificateAcceptor a(params());
  ASSERT_TRUE(a.offer(claim_of(grid_params(), discs, 10, robot), 1.0));
  const auto in_force = a.current();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  struct Case {
    const char* name;
    const char* field;
    std::function<void(CertificateClaim&)> breaks;
  };
  const std::vector<Case> cases = {
      {"foreign mission", "header.mission_id", [](CertificateClaim& c) { c.mission_id = "x"; }},
      {"other grid", "grid", [](CertificateClaim& c) { c.grid.resolution *= 2; }},
      {"other h", "h", [](CertificateClaim& c) { c.h = 999.0; }},
      {"other L", "lipschitz", [](CertificateClaim& c) { c.lipschitz = 1.0; }},
      {"other beta", "beta", [](CertificateClaim& c) { c.beta = 3.0; }},
      {"replayed seq", "header.seq", [](CertificateClaim& c) { c.seq = 10; }},
      {"time backwards", "header.sim_time_ns", [](CertificateClaim& c) { c.sim_time_ns = 1; }},
      {"short mask", "safe_runs", [](CertificateClaim& c) { c.safe.pop_back(); }},
      {"short disc mask", "disc_runs", [](CertificateClaim& c) { c.disc_cells.pop_back(); }},
      {"disc off centre", "radii", [](CertificateClaim& c) { c.discs[0].centre.x += 1e-9; }},
      {"NaN radius", "radii", [&](CertificateClaim& c) { c.discs[0].radius = nan; }},
      {"negative radius", "radii", [](CertificateClaim& c) { c.discs[0].radius = -0.1; }},
      {"infinite radius with L > 0", "radii",
       [](CertificateClaim& c) { c.discs[0].radius = std::numeric_limits<double>::infinity(); }},
      {"missing disc", "radii", [](CertificateClaim& c) { c.discs.pop_back(); }},
      {"disc outside S_t", "disc_runs",
       [&](CertificateClaim& c) {
         const auto k = grid.index(0, 0);
         c.disc_cells[k] = 1;
         c.discs.insert(c.discs.begin(), {grid.centre(k), 0.01});
       }},
      {"a radius shrinks", "radii",
       [&](CertificateClaim& c) {
         const auto& prev = in_force->claim.discs;
         c.discs[3].radius = prev[3].radius - 1e-6;
       }},
      {"S_t shrinks", "safe_runs",
       [&](CertificateClaim& c) {
         const auto k = *grid.cell_of(c.discs.back().centre);
         c.safe[k] = c.disc_cells[k] = 0;
         c.discs.pop_back();
       }},
      {"bow-tie ring", "polygons[0]",
       [](CertificateClaim& c) { std::swap(c.polygons[0].outer[0], c.polygons[0].outer[1]); }},
      {"clockwise ring", "polygons[0]",
       [](CertificateClaim& c) {
         std::reverse(c.polygons[0].outer.begin(), c.polygons[0].outer.end());
       }},
      // A whole-grid polygon over the genuine discs (with 1 mm discs, the attack seen on the
      // wire, the shrinking radii are refused first: see below for a first certificate).
      {"whole grid polygon", "polygons[0]",
       [&](CertificateClaim& c) {
         c.polygons = {{{{grid.line_x(0), grid.line_y(0)},
                         {grid.line_x(grid.nx()), grid.line_y(0)},
                         {grid.line_x(grid.nx()), grid.line_y(grid.ny())},
                         {grid.line_x(0), grid.line_y(grid.ny())}},
                        {}}};
       }},
      {"polygon one cell too wide", "polygons[0]",
       [&](CertificateClaim& c) {
         double xmax = -1e9;
         for (const auto& q : c.polygons[0].outer) xmax = std::max(xmax, q.x);
         // The extreme vertices move one cell to the right: one more column of cells, none of
         // them certified (they would be 4-adjacent to the component otherwise).
         for (auto& q : c.polygons[0].outer) {
           if (q.x == xmax) q.x = xmax + grid.resolution();
         }
       }},
  };
  for (const auto& k : cases) {
    SCOPED_TRACE(k.name);
    CertificateClaim c = claim_of(grid_params(), discs, 11, robot);
    k.breaks(c);
    const Verdict v = a.offer(c, 2.0);
    ASSERT_FALSE(v);
    EXPECT_EQ(v.rejection->field, k.field) << v.rejection->text();
    EXPECT_EQ(v.rejection->text().find('\n'), std::string::npos);
    EXPECT_EQ(a.current(), in_force) << "a refusal must leave the certificate in force";
  }
  EXPECT_EQ(a.rejected(), cases.size());
  EXPECT_EQ(a.accepted(), 1u);
  EXPECT_DOUBLE_EQ(*a.age(3.0), 2.0);  // still the one accepted at t = 1
  // The attack seen on the wire, as a first certificate (no previous one to compare radii
  // with): a whole-grid polygon while every disc has radius 1 mm.
  {
    CertificateClaim c = claim_of(grid_params(), discs, 11, robot);
    for (auto& d : c.discs) d.radius = 1e-3;
    c.polygons = {{{{grid.line_x(0), grid.line_y(0)},
                    {grid.line_x(grid.nx()), grid.line_y(0)},
                    {grid.line_x(grid.nx()), grid.line_y(grid.ny())},
                    {grid.line_x(0), grid.line_y(grid.ny())}},
                   {}}};
    const auto why = verify_certificate(c, params(), nullptr);
    ASSERT_TRUE(why.has_value());
    EXPECT_EQ(why->field, "polygons[0]");
    EXPECT_NE(why->reason.find("reaches outside the union of the certified discs"),
              std::string::npos);
  }
  // The unbroken claim is still accepted afterwards.
  EXPECT_TRUE(a.offer(claim_of(grid_params(), discs, 11, robot), 4.0));
}

// Whatever the receiver accepts is inside the discs, checked by dense sampling independently of
// the exact method: random genuine and perturbed claims.
TEST(CertificateAcceptance, AcceptedPolygonsLieInTheDiscsBySampling) {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const core::Grid grid(grid_params());
  const Vec2 robot = grid.centre(grid.index(20, 16));
  int accepted = 0, refused = 0;
  for (int trial = 0; trial < 40; ++trial) {
    CertificateClaim c = claim_of(grid_params(), blob(2 + trial % 6, rng), 5, robot);
    ASSERT_EQ(c.polygons.size(), 1u);
    if (trial % 2) {  // push a random vertex outwards a little
      auto& v = c.polygons[0].outer[rng() % c.polygons[0].outer.size()];
      v = v + Vec2{(u01(rng) - 0.5) * 0.05, (u01(rng) - 0.5) * 0.05};
    }
    const auto why = verify_certificate(c, params(), nullptr);
    if (why) {
      ++refused;
      continue;
    }
    ++accepted;
    const safety::Certificate discs(grid, c.discs);
    const auto& p = c.polygons[0];
    double x0 = 1e9, x1 = -1e9, y0 = 1e9, y1 = -1e9;
    for (const auto& q : p.outer) {
      x0 = std::min(x0, q.x), x1 = std::max(x1, q.x), y0 = std::min(y0, q.y),
      y1 = std::max(y1, q.y);
    }
    for (int s = 0; s < 4000; ++s) {
      const Vec2 q{x0 + (x1 - x0) * u01(rng), y0 + (y1 - y0) * u01(rng)};
      if (p.strictly_contains(q)) {
        ASSERT_TRUE(discs.contains(q)) << q.x << " " << q.y;
      }
    }
  }
  EXPECT_GT(accepted, 20);
  EXPECT_GT(refused, 3);
}

}  // namespace
}  // namespace saegt::mission
