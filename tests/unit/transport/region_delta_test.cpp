// Certificates as deltas against keyframes (region_delta.hpp): every update of growing
// certificates rebuilds bit for bit, late joiners need two samples, and whatever is corrupt or
// forged is refused (by the assembler, or by the exact verification after it).
#include "region_delta.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <random>

#include "codec.hpp"
#include "saegt/geometry/certified_region.hpp"
#include "saegt/mission/certificate_acceptance.hpp"

namespace saegt::transport {
namespace {

using core::Vec2;

// A certificate that grows like a scout's: discs appear along a random walk and the radii of
// those near the walker rise; S_t is the disc cells and a ring of cells around them; the
// polygon is the exact outline of the strictly certified component at the start (as
// mission::published_polygons), several components' polygons when `fleet`.
class GrowingCertificate {
 public:
  GrowingCertificate(std::uint64_t seed, bool fleet) : rng_(seed), fleet_(fleet) {
    gp_.nx = 48;
    gp_.ny = 40;
    gp_.resolution = 0.5;
    gp_.origin = {-4.0, 1.0};
    grid_.emplace(gp_);
    radius_.assign(static_cast<std::size_t>(grid_->size()), -1.0);
    walker_ = {20, 20};
    starts_ = {grid_->centre(grid_->index(20, 20))};
    if (fleet_) {
      // A second component far away.
      for (int iy = 4; iy < 9; ++iy) {
        for (int ix = 38; ix < 45; ++ix) radius_[grid_->index(ix, iy)] = 0.6;
      }
      starts_.push_back(grid_->centre(grid_->index(41, 6)));
    }
    grow();
  }

  void grow() {
    std::uniform_int_distribution<int> step(-2, 2);
    walker_[0] = std::clamp(walker_[0] + step(rng_), 3, gp_.nx - 4);
    walker_[1] = std::clamp(walker_[1] + step(rng_), 3, gp_.ny - 4);
    std::uniform_real_distribution<double> rise(0.0, 0.2);
    for (int dy = -3; dy <= 3; ++dy) {
      for (int dx = -3; dx <= 3; ++dx) {
        if (dx * dx + dy * dy > 9) continue;
        double& r = radius_[grid_->index(walker_[0] + dx, walker_[1] + dy)];
        r = std::max(r, 0.4) + rise(rng_);  // radii only rise
      }
    }
    ++epoch_;
  }

  msg::SafeRegion region(std::uint64_t seq) const {
    std::vector<safety::Disc> discs;
    std::vector<std::uint8_t> safe(radius_.size(), 0);
    for (core::CellIndex k = 0; k < grid_->size(); ++k) {
      if (radius_[k] < 0) continue;
      discs.push_back({grid_->centre(k), radius_[k]});
      const int ix = grid_->ix(k), iy = grid_->iy(k);
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          if (grid_->in_bounds(ix + dx, iy + dy)) safe[grid_->index(ix + dx, iy + dy)] = 1;
        }
      }
    }
    const safety::Certificate cert(*grid_, discs);
    const safety::Certificate quantised = safety::quantise_down(cert);
    CertificateContent c;
    c.grid = gp_;
    c.safe = safe;
    c.certificate = &cert;
    for (const Vec2& s : starts_) {
      if (auto e = geometry::exact_component(*grid_, quantised, s))
        c.polygons.push_back(e->polygon);
    }
    c.beta = 9.0;
    c.lipschitz = 2.0;
    c.h = 0.3;
    c.epoch = epoch_;
    c.iteration = epoch_;
    c.measurement_count = 3 * epoch_;
    msg::SafeRegion m = encode_safe_region(c);
    m.agent_id("scout");
    m.header().mission_id("test/seed=3");
    m.header().frame_id("map");
    m.header().seq(seq);
    m.header().sim_time_ns(seq * 1000);
    m.header().stamp_ns(seq * 7);  // not in the CRC
    seal(m);
    return m;
  }

  const core::GridParams& grid() const { return gp_; }

 private:
  std::mt19937_64 rng_;
  bool fleet_;
  core::GridParams gp_;
  std::optional<core::Grid> grid_;
  std::vector<double> radius_;
  std::array<int, 2> walker_{};
  std::vector<Vec2> starts_;
  std::uint32_t epoch_ = 0;
};

// Field-by-field equality of two SafeRegions (the generated operator== compares all fields).
void expect_same(const msg::SafeRegion& got, const msg::SafeRegion& want) {
  EXPECT_EQ(got.header().seq(), want.header().seq());
  EXPECT_EQ(got.safe_runs(), want.safe_runs());
  EXPECT_EQ(got.disc_runs(), want.disc_runs());
  EXPECT_EQ(got.radii(), want.radii());
  EXPECT_EQ(got.polygons(), want.polygons());
  EXPECT_EQ(got.crc32(), want.crc32());
  EXPECT_EQ(safe_region_crc(got), want.crc32());
  EXPECT_TRUE(got == want);
}

// What the assembler hands on, all of it accepted (the tests verify it themselves).
AcceptRegion keep(std::vector<msg::SafeRegion>& out) {
  return [&out](const msg::SafeRegion& m) {
    out.push_back(m);
    return true;
  };
}

mission::AcceptanceParams acceptance(const core::GridParams& grid) {
  mission::AcceptanceParams p;
  p.mission_id = "test/seed=3";
  p.grid = grid;
  p.h = 0.3;
  p.lipschitz = 2.0;
  p.beta = 9.0;
  return p;
}

struct Stream {
  std::vector<msg::SafeRegion> regions;                     // what the scout certified, whole
  std::vector<std::optional<msg::SafeRegionDelta>> deltas;  // what it wrote instead (or not)
};

Stream write(std::uint64_t seed, bool fleet, int steps, DeltaParams params = {}) {
  GrowingCertificate g(seed, fleet);
  RegionDeltaEncoder encoder(params);
  Stream s;
  for (int i = 0; i < steps; ++i) {
    if (i > 0) g.grow();
    s.regions.push_back(g.region(static_cast<std::uint64_t>(i + 1)));
    s.deltas.push_back(encoder.encode(s.regions.back()));
  }
  return s;
}

TEST(RegionDelta, EveryUpdateOfGrowingCertificatesRebuildsBitForBitAndIsAccepted) {
  int deltas = 0, keyframes = 0;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const bool fleet = seed % 2 == 0;
    const Stream s = write(seed, fleet, 40);
    const core::GridParams grid = GrowingCertificate(seed, fleet).grid();
    RegionAssembler assembler(&grid);
    mission::CertificateAcceptor acceptor(acceptance(grid));
    for (std::size_t i = 0; i < s.regions.size(); ++i) {
      std::vector<msg::SafeRegion> out;
      std::vector<std::string> rejected;
      if (s.deltas[i]) {
        ++deltas;
        EXPECT_LT(cdr_size(*s.deltas[i]), cdr_size(s.regions[i]));
        assembler.add(*s.deltas[i], keep(out), rejected);
      } else {
        ++keyframes;
        assembler.add(s.regions[i], keep(out), rejected);
      }
      ASSERT_TRUE(rejected.empty()) << rejected.front();
      ASSERT_EQ(out.size(), 1u) << "seed " << seed << " update " << i;
      expect_same(out[0], s.regions[i]);
      std::string why;
      auto claim = decode_safe_region(out[0], &grid, why);
      ASSERT_TRUE(claim) << why;
      const mission::Verdict v = acceptor.offer(std::move(*claim), 0.0);
      ASSERT_TRUE(v) << v.rejection->text();
    }
  }
  EXPECT_GT(deltas, 150);  // most updates travel as deltas
  EXPECT_GE(keyframes, 6);
}

TEST(RegionDelta, ALateJoinerNeedsTheKeyframeAndTheLastDeltaInEitherOrder) {
  const Stream s = write(3, true, 25);
  std::size_t last_keyframe = 0;
  for (std::size_t i = 0; i < s.deltas.size(); ++i) {
    if (!s.deltas[i]) last_keyframe = i;
  }
  const std::size_t last = s.regions.size() - 1;
  ASSERT_TRUE(s.deltas[last].has_value());
  ASSERT_LT(last_keyframe, last);
  const core::GridParams grid = GrowingCertificate(3, true).grid();
  for (bool delta_first : {false, true}) {
    RegionAssembler a(&grid);
    std::vector<msg::SafeRegion> out;
    std::vector<std::string> rejected;
    if (delta_first) {
      a.add(*s.deltas[last], keep(out), rejected);
      EXPECT_TRUE(out.empty());  // it waits for its keyframe
    }
    a.add(s.regions[last_keyframe], keep(out), rejected);
    if (!delta_first) a.add(*s.deltas[last], keep(out), rejected);
    EXPECT_TRUE(rejected.empty());
    ASSERT_EQ(out.size(), 2u);
    expect_same(out[0], s.regions[last_keyframe]);
    expect_same(out[1], s.regions[last]);
  }
}

TEST(RegionDelta, ADeltaAgainstAnOlderKeyframeIsStaleNotRefused) {
  const Stream s = write(5, false, 60, {true, 700});
  std::vector<std::size_t> keyframes;
  for (std::size_t i = 0; i < s.deltas.size(); ++i) {
    if (!s.deltas[i]) keyframes.push_back(i);
  }
  ASSERT_GE(keyframes.size(), 3u);
  const std::size_t old_delta = keyframes[1] - 1;  // against keyframes[0]
  ASSERT_TRUE(s.deltas[old_delta]);
  const core::GridParams grid = GrowingCertificate(5, false).grid();
  RegionAssembler a(&grid);
  std::vector<msg::SafeRegion> out;
  std::vector<std::string> rejected;
  a.add(s.regions[keyframes[1]], keep(out), rejected);
  a.add(*s.deltas[old_delta], keep(out), rejected);
  EXPECT_EQ(out.size(), 1u);
  EXPECT_TRUE(rejected.empty());
  EXPECT_EQ(a.stale(), 1u);
}

// A fleet receiver that holds seq n from one scout skips the other scouts' deltas up to n
// (RegionAssembler::hold), and the next delta after them is rebuilt bit for bit and accepted
// by that feed's own acceptor, which last saw a certificate several updates older.
TEST(RegionDelta, DeltasUpToTheHeldSeqAreSkippedAndTheNextIsRebuiltAndAccepted) {
  const Stream s = write(4, true, 30);
  ASSERT_FALSE(s.deltas[0].has_value());  // the first update is a keyframe
  const core::GridParams grid = GrowingCertificate(4, true).grid();
  RegionAssembler a(&grid);
  mission::CertificateAcceptor acceptor(acceptance(grid));
  std::vector<msg::SafeRegion> out;
  std::vector<std::string> rejected;
  auto offer = [&](const msg::SafeRegion& m) {
    out.push_back(m);
    std::string why;
    auto claim = decode_safe_region(m, &grid, why);
    EXPECT_TRUE(claim) << why;
    return claim && static_cast<bool>(acceptor.offer(std::move(*claim), 0.0));
  };
  a.add(s.regions[0], offer, rejected);
  ASSERT_EQ(out.size(), 1u);
  // Updates 2..6 arrived from another scout first: held, so this feed's deltas are skipped.
  a.hold(s.regions[5].header().seq());
  a.hold(2);  // lowering is ignored
  std::size_t next = 1, skipped = 0;
  for (; next <= 5; ++next) {
    if (!s.deltas[next]) continue;  // a keyframe would still be handed on
    a.add(*s.deltas[next], offer, rejected);
    ++skipped;
  }
  EXPECT_EQ(out.size(), 1u);
  EXPECT_GT(skipped, 0u);
  EXPECT_EQ(a.superseded(), skipped);
  ASSERT_TRUE(s.deltas[6].has_value());
  a.add(*s.deltas[6], offer, rejected);
  EXPECT_TRUE(rejected.empty());
  ASSERT_EQ(out.size(), 2u);
  expect_same(out[1], s.regions[6]);
  EXPECT_EQ(acceptor.accepted(), 2u);  // seq 1, then seq 7 against it
  // The control: without the hold the same deltas are rebuilt and handed on.
  RegionAssembler b(&grid);
  std::vector<msg::SafeRegion> all;
  b.add(s.regions[0], keep(all), rejected);
  for (std::size_t i = 1; i <= 6; ++i) {
    if (s.deltas[i]) b.add(*s.deltas[i], keep(all), rejected);
  }
  EXPECT_EQ(all.size(), 1 + skipped + 1);
  EXPECT_EQ(b.superseded(), 0u);
}

TEST(RegionDelta, TheSizeBoundMakesKeyframes) {
  const Stream s = write(2, false, 30, {true, 700});
  int keyframes = 0;
  for (std::size_t i = 0; i < s.deltas.size(); ++i) {
    if (s.deltas[i]) {
      EXPECT_LE(cdr_size(*s.deltas[i]), 700u);
    } else {
      ++keyframes;
    }
  }
  EXPECT_GT(keyframes, 2);
  const Stream off = write(2, false, 10, {false, 65536});
  for (const auto& d : off.deltas) EXPECT_FALSE(d.has_value());
}

TEST(RegionDelta, PolygonsThatAreNotOutlinesOfCellsTravelAsKeyframes) {
  const Stream s = write(4, false, 3);
  RegionDeltaEncoder encoder;
  for (msg::SafeRegion m : s.regions) {
    // A triangle whose rebuilt outline (a staircase) would differ from it.
    msg::PolygonWithHoles tri;
    for (const Vec2& p : {Vec2{2.0, 9.1}, Vec2{5.0, 9.1}, Vec2{2.0, 12.3}}) {
      msg::Point2 q;
      q.x(p.x);
      q.y(p.y);
      tri.outer().points().push_back(q);
    }
    m.polygons() = {tri};
    seal(m);
    EXPECT_FALSE(encoder.encode(m).has_value());
  }
}

// Corruption and forgery: the assembler refuses what does not rebuild to what the scout sealed;
// a forger who recomputes every CRC gets a rebuilt certificate, which the exact verification then
// refuses (the negative control: without that verification it would have been used).
TEST(RegionDelta, CorruptAndForgedDeltasAreRefused) {
  const Stream s = write(6, false, 8);
  ASSERT_FALSE(s.deltas[0].has_value());
  std::size_t i = 1;
  while (i < s.deltas.size() && !(s.deltas[i] && !s.deltas[i]->radii().empty())) ++i;
  ASSERT_LT(i, s.deltas.size());
  const core::GridParams grid = GrowingCertificate(6, false).grid();
  auto offer = [&](const msg::SafeRegionDelta& d, std::vector<msg::SafeRegion>& out) {
    RegionAssembler a(&grid);
    std::vector<std::string> rejected;
    std::vector<msg::SafeRegion> key;
    a.add(s.regions[0], keep(key), rejected);
    a.add(d, keep(out), rejected);
    return rejected.empty() ? std::string() : rejected.front();
  };
  std::vector<msg::SafeRegion> out;
  // Genuine: rebuilt.
  EXPECT_EQ(offer(*s.deltas[i], out), "");
  ASSERT_EQ(out.size(), 1u);
  // A flipped bit without resealing: the delta's CRC.
  msg::SafeRegionDelta d = *s.deltas[i];
  d.radii()[0] ^= 1;
  out.clear();
  EXPECT_NE(offer(d, out).find("crc32"), std::string::npos);
  EXPECT_TRUE(out.empty());
  // Resealed: the rebuilt certificate's CRC is not the scout's.
  seal(d);
  EXPECT_NE(offer(d, out).find("region_crc32"), std::string::npos);
  EXPECT_TRUE(out.empty());
  // Another keyframe's CRC as its base.
  d = *s.deltas[i];
  d.base_crc32(d.base_crc32() ^ 0x10);
  seal(d);
  EXPECT_NE(offer(d, out).find("base_crc32"), std::string::npos);
  // Sizes: a label above polygon_count, flags with other bits, a radius missing.
  d = *s.deltas[i];
  d.labels()[0] = static_cast<std::uint8_t>(d.polygon_count() + 1);
  seal(d);
  EXPECT_NE(offer(d, out).find("labels[0]"), std::string::npos);
  d = *s.deltas[i];
  d.flags()[0] = 7;
  seal(d);
  EXPECT_NE(offer(d, out).find("flags[0]"), std::string::npos);
  d = *s.deltas[i];
  d.radii().pop_back();
  seal(d);
  EXPECT_NE(offer(d, out).find("radii"), std::string::npos);
  d = *s.deltas[i];
  d.changed_runs().back() += 1;
  seal(d);
  EXPECT_NE(offer(d, out).find("changed_runs"), std::string::npos);
  EXPECT_TRUE(out.empty());

  // A forger who shrinks a disc and recomputes both CRCs: the rebuild succeeds...
  msg::SafeRegion target = s.regions[i];
  {
    std::vector<msg::SafeRegion> tmp;
    d = *s.deltas[i];
    d.radii()[0] = 0;  // a disc the keyframe had larger, or a new one of radius 0
    seal(d);
    RegionAssembler a(&grid);
    std::vector<std::string> rejected;
    a.add(s.regions[0], keep(tmp), rejected);
    tmp.clear();
    a.add(d, keep(tmp), rejected);
    ASSERT_EQ(rejected.size(), 1u);  // region_crc32 still the scout's
    const std::string why = rejected[0];
    EXPECT_NE(why.find("region_crc32: the rebuilt certificate's CRC is "), std::string::npos);
    const std::size_t at = why.find("CRC is ") + 7;
    d.region_crc32(static_cast<std::uint32_t>(std::stoul(why.substr(at))));
    seal(d);
    tmp.clear();
    rejected.clear();
    a.add(d, keep(tmp), rejected);
    ASSERT_TRUE(rejected.empty()) << rejected.front();
    ASSERT_EQ(tmp.size(), 1u);
    target = tmp[0];
  }
  // ... and the exact verification refuses it: a radius below the previous certificate's, or a
  // polygon no longer inside the discs.
  mission::CertificateAcceptor acceptor(acceptance(grid));
  std::string why;
  auto k0 = decode_safe_region(s.regions[0], &grid, why);
  ASSERT_TRUE(k0);
  ASSERT_TRUE(acceptor.offer(std::move(*k0), 0.0));
  auto forged = decode_safe_region(target, &grid, why);
  ASSERT_TRUE(forged) << why;
  const mission::Verdict v = acceptor.offer(std::move(*forged), 0.0);
  EXPECT_FALSE(v);
  // Negative control: the genuine update passes the same acceptor.
  auto genuine = decode_safe_region(s.regions[i], &grid, why);
  ASSERT_TRUE(genuine);
  EXPECT_TRUE(acceptor.offer(std::move(*genuine), 0.0));
}

// A keyframe the receiver refuses never becomes the base: a forged one numbered above the
// genuine keyframe cannot make the genuine deltas look outdated. Negative control: an assembler
// that adopts what it is handed (accept always true) drops the genuine delta as stale.
TEST(RegionDelta, AForgedKeyframeDoesNotDisplaceTheGenuineBase) {
  const Stream s = write(7, false, 6);
  ASSERT_FALSE(s.deltas[0].has_value());
  ASSERT_TRUE(s.deltas[1].has_value());
  const core::GridParams grid = GrowingCertificate(7, false).grid();
  msg::SafeRegion forged = s.regions[0];  // radii shrunk to 0: refused as not monotone
  forged.header().seq(s.regions[0].header().seq() + 1);
  for (auto& r : forged.radii()) r = 0;
  seal(forged);
  for (bool verify : {true, false}) {
    mission::CertificateAcceptor acceptor(acceptance(grid));
    int accepted = 0;
    const AcceptRegion accept = [&](const msg::SafeRegion& m) {
      std::string why;
      auto claim = decode_safe_region(m, &grid, why);
      const bool ok = claim && acceptor.offer(std::move(*claim), 0.0);
      accepted += ok;
      return ok || !verify;
    };
    RegionAssembler a(&grid);
    std::vector<std::string> rejected;
    a.add(s.regions[0], accept, rejected);
    a.add(forged, accept, rejected);
    a.add(*s.deltas[1], accept, rejected);
    EXPECT_TRUE(rejected.empty());
    if (verify) {
      EXPECT_EQ(accepted, 2);  // the genuine keyframe and the genuine delta's certificate
      EXPECT_EQ(a.base_seq(), s.regions[0].header().seq());
      EXPECT_EQ(acceptor.current()->claim.seq, s.regions[1].header().seq());
    } else {
      EXPECT_EQ(accepted, 1);
      EXPECT_EQ(a.stale(), 1u);
    }
  }
}

// A restarted scout sends its current certificate again as a keyframe: acceptance refuses it as
// not newer, but it is bit for bit the certificate in force, so it becomes the base and the new
// process's deltas against it are rebuilt and accepted.
TEST(RegionDelta, TheCertificateInForceSentAgainAsAKeyframeBecomesTheBase) {
  GrowingCertificate g(8, false);
  std::vector<msg::SafeRegion> regions;
  for (int i = 0; i < 6; ++i) {
    if (i > 0) g.grow();
    regions.push_back(g.region(static_cast<std::uint64_t>(i + 1)));
  }
  const core::GridParams grid = g.grid();
  mission::CertificateAcceptor acceptor(acceptance(grid));
  std::vector<std::uint64_t> accepted;
  const AcceptRegion accept = [&](const msg::SafeRegion& m) {
    std::string why;
    auto claim = decode_safe_region(m, &grid, why);
    const bool ok = claim && acceptor.offer(std::move(*claim), 0.0);
    if (ok) accepted.push_back(m.header().seq());
    return ok;
  };
  RegionAssembler a(&grid);
  std::vector<std::string> rejected;
  RegionDeltaEncoder first;
  for (int i = 0; i < 4; ++i) {  // the first process: a keyframe, then deltas
    if (auto d = first.encode(regions[i])) {
      a.add(*d, accept, rejected);
    } else {
      a.add(regions[i], accept, rejected);
    }
  }
  ASSERT_EQ(first.keyframes(), 1u);
  RegionDeltaEncoder restarted;  // killed and restarted: certificate 4 again, then 5 and 6
  ASSERT_FALSE(restarted.encode(regions[3]).has_value());
  a.add(regions[3], accept, rejected);
  EXPECT_EQ(a.base_seq(), regions[3].header().seq());
  for (int i = 4; i < 6; ++i) {
    const auto d = restarted.encode(regions[i]);
    ASSERT_TRUE(d.has_value());
    EXPECT_EQ(d->base_seq(), regions[3].header().seq());
    a.add(*d, accept, rejected);
  }
  EXPECT_TRUE(rejected.empty());
  EXPECT_EQ(accepted, (std::vector<std::uint64_t>{1, 2, 3, 4, 5, 6}));
}

TEST(RegionDelta, PolygonLabelsAreTheCellsOfAnExactOutline) {
  core::GridParams gp;
  gp.nx = 30;
  gp.ny = 22;
  gp.resolution = 0.3;
  gp.origin = {1.5, -2.0};
  const core::Grid grid(gp);
  std::mt19937 rng(9);
  for (int trial = 0; trial < 30; ++trial) {
    // A blob with holes: cells within a radius, minus a few random cells inside.
    geometry::CellMask mask(static_cast<std::size_t>(grid.size()), 0);
    const int cx = 8 + static_cast<int>(rng() % 14), cy = 6 + static_cast<int>(rng() % 10);
    const int r = 3 + static_cast<int>(rng() % 5);
    for (core::CellIndex k = 0; k < grid.size(); ++k) {
      const int ix = grid.ix(k), iy = grid.iy(k);
      if ((ix - cx) * (ix - cx) + (iy - cy) * (iy - cy) <= r * r) mask[k] = 1;
    }
    for (int h = 0; h < 3; ++h) {
      mask[grid.index(cx + static_cast<int>(rng() % 3) - 1, cy + static_cast<int>(rng() % 3) - 1)] =
          0;
    }
    geometry::remove_diagonal_pinches(grid, mask);
    const auto labels = geometry::label_components(grid, mask);
    const geometry::CellMask comp =
        geometry::component_mask(labels, labels[grid.index(cx + r, cy)]);
    const auto outline = geometry::trace_outline(grid, comp);
    ASSERT_EQ(outline.size(), 1u);
    const auto got = polygon_labels(grid, {to_msg(outline[0])});
    ASSERT_TRUE(got);
    EXPECT_EQ(*got, comp) << "trial " << trial;
  }
  // Two polygons holding one centre cannot be labelled.
  msg::PolygonWithHoles sq;
  for (const Vec2& p : {Vec2{2.0, -1.0}, Vec2{4.0, -1.0}, Vec2{4.0, 1.0}, Vec2{2.0, 1.0}}) {
    msg::Point2 q;
    q.x(p.x);
    q.y(p.y);
    sq.outer().points().push_back(q);
  }
  EXPECT_FALSE(polygon_labels(grid, {sq, sq}).has_value());
  EXPECT_TRUE(polygon_labels(grid, {sq}).has_value());
}

TEST(RegionDelta, CrcIsOverTheCanonicalBytes) {
  const Stream s = write(1, false, 3);
  ASSERT_TRUE(s.deltas[2]);
  msg::SafeRegionDelta d = *s.deltas[2];
  EXPECT_EQ(safe_region_delta_crc(d), d.crc32());
  d.header().stamp_ns(d.header().stamp_ns() + 99);  // stamps are outside it
  EXPECT_EQ(safe_region_delta_crc(d), d.crc32());
  d.polygon_count(d.polygon_count() + 1);
  EXPECT_NE(safe_region_delta_crc(d), d.crc32());
}

}  // namespace
}  // namespace saegt::transport
