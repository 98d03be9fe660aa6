// The certificate codec: run-length masks, conservative radii, CRC, and every validation rule.
#include "codec.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <map>
#include <random>

namespace saegt::transport {
namespace {

using core::Vec2;

TEST(Runs, RoundTripAndRejection) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<std::uint8_t> mask(1 + rng() % 300);
    const auto p = rng() % 100;
    for (auto& v : mask) v = (rng() % 100) < p ? 1 : 0;
    const auto runs = encode_runs(mask);
    const auto back = decode_runs(runs, mask.size());
    ASSERT_TRUE(back.has_value());
    EXPECT_EQ(*back, mask);
    EXPECT_FALSE(decode_runs(runs, mask.size() + 1).has_value());
    if (mask.size() > 1) {
      EXPECT_FALSE(decode_runs(runs, mask.size() - 1).has_value());
    }
  }
  EXPECT_EQ(encode_runs({1, 1, 0}), (std::vector<std::uint32_t>{0, 2, 1}));
  EXPECT_FALSE(decode_runs({0, 0, 3}, 3).has_value());  // empty run inside
}

struct Fixture {
  core::GridParams gp;
  std::vector<std::uint8_t> safe;
  std::vector<safety::Disc> discs;
  Fixture() {
    gp.nx = 40;
    gp.ny = 30;
    gp.resolution = 0.25;
    gp.origin = {-3.0, 2.0};
    const core::Grid grid(gp);
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> r(0.0, 1.2);
    safe.assign(static_cast<std::size_t>(grid.size()), 0);
    for (int iy = 5; iy < 25; ++iy) {
      for (int ix = 8; ix < 30; ++ix) {
        const auto k = grid.index(ix, iy);
        safe[k] = 1;
        if ((ix + iy) % 3 != 0) discs.push_back({grid.centre(k), r(rng)});
      }
    }
  }
  msg::SafeRegion encode(const safety::Certificate& cert) const {
    CertificateContent c;
    c.grid = gp;
    c.safe = safe;
    c.certificate = &cert;
    const core::Grid grid(gp);
    c.polygons.push_back({{{-1.0, 3.5}, {4.0, 3.5}, {4.0, 8.0}, {-1.0, 8.0}},
                          {{{0.0, 4.0}, {0.0, 5.0}, {1.0, 5.0}, {1.0, 4.0}}}});
    c.beta = 9.0;
    c.lipschitz = 2.0;
    c.h = 0.4;
    c.epoch = 17;
    c.iteration = 12;
    c.measurement_count = 40;
    msg::SafeRegion m = encode_safe_region(c);
    m.agent_id("scout");
    m.header().mission_id("test/seed=1");
    m.header().frame_id("map");
    m.header().seq(5);
    seal(m);
    return m;
  }
};

TEST(SafeRegion, RoundTripIsConservative) {
  const Fixture f;
  const core::Grid grid(f.gp);
  const safety::Certificate cert(grid, f.discs);
  const msg::SafeRegion m = f.encode(cert);
  std::string why;
  const auto d = decode_safe_region(m, &f.gp, why);
  ASSERT_TRUE(d.has_value()) << why;
  EXPECT_EQ(d->safe, f.safe);
  EXPECT_EQ(d->seq, 5u);
  EXPECT_EQ(d->epoch, 17u);
  EXPECT_EQ(d->iteration, 12u);
  ASSERT_EQ(d->discs.size(), f.discs.size());
  ASSERT_EQ(d->polygons.size(), 1u);
  EXPECT_EQ(d->polygons[0].holes.size(), 1u);
  // Every decoded disc is the original one, at most one quantum smaller.
  // The quantum is the grid's diagonal / 65534.
  const double q = std::hypot(40 * 0.25, 30 * 0.25) / 65534.0;
  EXPECT_DOUBLE_EQ(m.radius_quantum_m(), q);
  std::map<std::pair<double, double>, double> original;
  for (const auto& disc : f.discs) original[{disc.centre.x, disc.centre.y}] = disc.radius;
  for (const auto& disc : d->discs) {
    const double r0 = original.at({disc.centre.x, disc.centre.y});
    EXPECT_LE(disc.radius, r0);
    EXPECT_GE(disc.radius, r0 - q - 1e-15);
  }
  // So the received union lies inside the scout's: sampled densely.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> ux(f.gp.origin.x, grid.x_max()),
      uy(f.gp.origin.y, grid.y_max());
  int inside = 0;
  const safety::Certificate received(grid, d->discs);
  for (int i = 0; i < 20000; ++i) {
    const Vec2 p{ux(rng), uy(rng)};
    if (received.contains(p)) {
      ++inside;
      ASSERT_TRUE(cert.contains(p)) << p.x << " " << p.y;
    }
  }
  EXPECT_GT(inside, 1000);
}

TEST(SafeRegion, InfiniteRadiiSurvive) {
  Fixture f;
  for (auto& d : f.discs) d.radius = std::numeric_limits<double>::infinity();
  const core::Grid grid(f.gp);
  const safety::Certificate cert(grid, f.discs);
  std::string why;
  const auto d = decode_safe_region(f.encode(cert), &f.gp, why);
  ASSERT_TRUE(d.has_value()) << why;
  for (const auto& disc : d->discs) EXPECT_TRUE(std::isinf(disc.radius));
}

// Each broken message is rejected with a line naming its field.
TEST(SafeRegion, ValidationNamesTheField) {
  const Fixture f;
  const core::Grid grid(f.gp);
  const safety::Certificate cert(grid, f.discs);
  const msg::SafeRegion good = f.encode(cert);
  struct Case {
    const char* field;
    std::function<void(msg::SafeRegion&)> breaks;
    bool reseal;
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<Case> cases = {
      {"grid.origin", [&](msg::SafeRegion& m) { m.grid().origin_x(nan); }, true},
      {"grid.resolution", [](msg::SafeRegion& m) { m.grid().resolution(0.0); }, true},
      {"grid.nx", [](msg::SafeRegion& m) { m.grid().nx(0); }, true},
      {"grid:", [](msg::SafeRegion& m) { m.grid().nx(41); }, true},
      {"beta", [&](msg::SafeRegion& m) { m.beta(-1.0); }, true},
      {"lipschitz", [&](msg::SafeRegion& m) { m.lipschitz(nan); }, true},
      {"h", [&](msg::SafeRegion& m) { m.h(std::numeric_limits<double>::infinity()); }, true},
      {"safe_runs", [](msg::SafeRegion& m) { m.safe_runs().back() += 1; }, true},
      {"disc_runs", [](msg::SafeRegion& m) { m.disc_runs().pop_back(); }, true},
      {"radii", [](msg::SafeRegion& m) { m.radii().pop_back(); }, true},
      {"radius_quantum_m", [](msg::SafeRegion& m) { m.radius_quantum_m(-1.0); }, true},
      {"polygons[0].outer.points[1]",
       [&](msg::SafeRegion& m) { m.polygons()[0].outer().points()[1].y(nan); }, true},
      {"polygons[0].holes[0].points[0]",
       [](msg::SafeRegion& m) { m.polygons()[0].holes()[0].points()[0].x(1e6); }, true},
      {"polygons[0].outer", [](msg::SafeRegion& m) { m.polygons()[0].outer().points().resize(2); },
       true},
      {"crc32", [](msg::SafeRegion& m) { m.radii()[3] ^= 1; }, false},
      {"crc32", [](msg::SafeRegion& m) { m.header().seq(6); }, false},
      {"crc32", [](msg::SafeRegion& m) { m.header().frame_id("odom"); }, false},
      {"crc32", [](msg::SafeRegion& m) { m.crc32(m.crc32() + 1); }, false},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.field);
    msg::SafeRegion m = good;
    c.breaks(m);
    if (c.reseal) seal(m);
    std::string why;
    EXPECT_FALSE(decode_safe_region(m, &f.gp, why).has_value());
    EXPECT_EQ(why.rfind(c.field, 0), 0u) << why;
    EXPECT_EQ(why.find('\n'), std::string::npos);
  }
  // The stamp is outside the CRC (it is set at write time).
  msg::SafeRegion m = good;
  m.header().stamp_ns(123);
  std::string why;
  EXPECT_TRUE(decode_safe_region(m, &f.gp, why).has_value()) << why;
}

// Regression (fuzz_certificate, tests/fuzz): nx * ny overflowed a signed 64-bit product, so a
// wrapped cell count could pass the cap. Without an expected grid, as `saegt-gs render` and the
// Foxglove views decode.
TEST(SafeRegion, CellCountThatOverflowsIsRefused) {
  const Fixture f;
  const core::Grid grid(f.gp);
  const safety::Certificate cert(grid, f.discs);
  for (const auto& [nx, ny] : {std::pair<std::uint32_t, std::uint32_t>{3285267628u, 3254779935u},
                               {4294967295u, 4294967295u},
                               {4294967295u, 2u}}) {
    msg::SafeRegion m = f.encode(cert);
    m.grid().nx(nx);
    m.grid().ny(ny);
    seal(m);
    std::string why;
    EXPECT_FALSE(decode_safe_region(m, nullptr, why, 4'000'000).has_value()) << nx << " x " << ny;
    EXPECT_EQ(why.rfind("grid.nx, grid.ny", 0), 0u) << why;
  }
}

// The decoded discs are exactly safety::quantise_down of the scout's: what the scout builds its
// polygons from is what every receiver verifies.
TEST(SafeRegion, DecodedDiscsAreTheQuantisedCertificate) {
  const Fixture f;
  const core::Grid grid(f.gp);
  const safety::Certificate cert(grid, f.discs);
  std::string why;
  const auto d = decode_safe_region(f.encode(cert), &f.gp, why);
  ASSERT_TRUE(d.has_value()) << why;
  const safety::Certificate q = safety::quantise_down(cert);
  std::map<std::pair<double, double>, double> quantised;
  for (const auto& disc : q.discs()) quantised[{disc.centre.x, disc.centre.y}] = disc.radius;
  ASSERT_EQ(quantised.size(), d->discs.size());
  for (const auto& disc : d->discs) {
    EXPECT_EQ(disc.radius, quantised.at({disc.centre.x, disc.centre.y}));
  }
}

// The CRC is defined on a canonical little-endian byte string (codec.hpp), rebuilt here
// independently, so that another language or architecture can check it from the IDL alone.
TEST(SafeRegion, CrcIsOverTheCanonicalLittleEndianBytes) {
  const Fixture f;
  const core::Grid grid(f.gp);
  const safety::Certificate cert(grid, f.discs);
  const msg::SafeRegion m = f.encode(cert);
  std::vector<unsigned char> b;
  auto le = [&](std::uint64_t v, int n) {
    for (int i = 0; i < n; ++i) b.push_back(static_cast<unsigned char>((v >> (8 * i)) & 0xff));
  };
  auto f64 = [&](double v) {
    std::uint64_t u = 0;
    std::memcpy(&u, &v, 8);
    le(u, 8);
  };
  auto text = [&](const std::string& s) {
    le(s.size(), 8);
    for (char c : s) b.push_back(static_cast<unsigned char>(c));
  };
  auto ring = [&](const msg::Ring& r) {
    le(r.points().size(), 8);
    for (const auto& p : r.points()) {
      f64(p.x());
      f64(p.y());
    }
  };
  text(m.agent_id());
  text(m.header().mission_id());
  text(m.header().frame_id());
  le(m.header().seq(), 8);
  le(m.header().sim_time_ns(), 8);
  le(m.epoch(), 4);
  le(m.iteration(), 4);
  f64(m.grid().origin_x());
  f64(m.grid().origin_y());
  f64(m.grid().resolution());
  le(m.grid().nx(), 4);
  le(m.grid().ny(), 4);
  f64(m.beta());
  f64(m.lipschitz());
  f64(m.h());
  le(m.measurement_count(), 4);
  le(m.safe_runs().size(), 8);
  for (auto v : m.safe_runs()) le(v, 4);
  le(m.disc_runs().size(), 8);
  for (auto v : m.disc_runs()) le(v, 4);
  f64(m.radius_quantum_m());
  le(m.radii().size(), 8);
  for (auto v : m.radii()) le(v, 2);
  le(m.polygons().size(), 8);
  for (const auto& p : m.polygons()) {
    ring(p.outer());
    le(p.holes().size(), 8);
    for (const auto& h : p.holes()) ring(h);
  }
  // Plain bitwise CRC-32 (polynomial 0xEDB88320), independent of zlib.
  std::uint32_t crc = 0xffffffffu;
  for (unsigned char c : b) {
    crc ^= c;
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xedb88320u & (0u - (crc & 1u)));
  }
  EXPECT_EQ(m.crc32(), crc ^ 0xffffffffu);
}

}  // namespace
}  // namespace saegt::transport
