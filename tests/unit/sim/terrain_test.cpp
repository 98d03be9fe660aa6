#include "saegt/sim/terrain.hpp"

#include <gtest/gtest.h>
#include <png.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>

#include "saegt/core/error.hpp"
#include "saegt/sim/world.hpp"

namespace saegt::sim {
namespace {

namespace fs = std::filesystem;
using core::Vec2;

FeatureField sample_field() {
  return FeatureField(1500.0, {{{3, 4}, -800, 1.2}, {{7, 2}, 300, 2.0}},
                      {{{1, 8}, {9, 8}, -900, 0.8}}, Rect{{0, 0}, {10, 10}});
}

TEST(FeatureField, ValuesAndGradient) {
  const FeatureField f = sample_field();
  EXPECT_NEAR(f.value({3, 4}),
              1500 - 800 + 300 * std::exp(-(16 + 4) / 8.0) + -900 * std::exp(-16 / (2 * 0.64)),
              1e-9);
  // Analytic gradient against central differences.
  for (Vec2 p : {Vec2{2.5, 3.1}, Vec2{5, 8.3}, Vec2{9.5, 1}, Vec2{0.2, 8.0}}) {
    const double e = 1e-6;
    const Vec2 g = f.gradient(p);
    EXPECT_NEAR(g.x, (f.value({p.x + e, p.y}) - f.value({p.x - e, p.y})) / (2 * e), 1e-3);
    EXPECT_NEAR(g.y, (f.value({p.x, p.y + e}) - f.value({p.x, p.y - e})) / (2 * e), 1e-3);
  }
}

TEST(FeatureField, LipschitzBoundHoldsAndIsTight) {
  const FeatureField f = sample_field();
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 10.0);
  double worst = 0.0;
  for (int i = 0; i < 200000; ++i) {
    const Vec2 p{u(rng), u(rng)}, q{p.x + 1e-3 * (u(rng) - 5), p.y + 1e-3 * (u(rng) - 5)};
    const double d = (p - q).norm();
    if (d > 0) worst = std::max(worst, std::abs(f.value(p) - f.value(q)) / d);
  }
  EXPECT_LE(worst, f.lipschitz_bound());
  EXPECT_GE(worst, 0.9 * f.lipschitz_bound()) << "the bound should be tight";
  EXPECT_LE(f.max_sampled_gradient(), f.lipschitz_bound());
}

TEST(FeatureField, RejectsBadWidths) {
  EXPECT_THROW(FeatureField(1.0, {{{0, 0}, 1.0, 0.0}}, {}, Rect{{0, 0}, {1, 1}}),
               core::ConfigError);
}

TEST(RasterField, BilinearInterpolationAndExactLipschitz) {
  // 3 x 2 pixels of 0.5 m; row 0 at the lowest y.
  const RasterField r({0, 10, 20, 30, 40, 50}, 3, 2, 0.5, {0, 0}, "test");
  EXPECT_DOUBLE_EQ(r.value({0.25, 0.25}), 0.0);   // centre of pixel (0, 0)
  EXPECT_DOUBLE_EQ(r.value({0.75, 0.75}), 40.0);  // centre of pixel (1, 1)
  EXPECT_DOUBLE_EQ(r.value({0.5, 0.5}), 20.0);    // middle of four centres
  EXPECT_DOUBLE_EQ(r.value({-5, -5}), 0.0);       // clamped outside
  // Gradient: 10 / 0.5 = 20 along x, 30 / 0.5 = 60 along y everywhere.
  EXPECT_NEAR(r.lipschitz_bound(), std::hypot(20.0, 60.0), 1e-12);
}

TEST(RasterField, LoadsPgmAndPngAndCsvWithMetadata) {
  const fs::path dir = fs::temp_directory_path() / "saegt_raster_test";
  fs::create_directories(dir);
  {
    std::ofstream pgm(dir / "map.pgm", std::ios::binary);
    pgm << "P5\n# comment\n2 2\n255\n";
    const unsigned char px[4] = {0, 255, 51, 102};  // top row first
    pgm.write(reinterpret_cast<const char*>(px), 4);
    std::ofstream(dir / "map.yaml")
        << "image: map.pgm\nresolution: 1.0\norigin: [10.0, 20.0, 0.0]\n"
           "value_min: 0\nvalue_max: 1000\nnegate: 0\n";
  }
  const auto img = load_terrain_image((dir / "map.yaml").string());
  EXPECT_DOUBLE_EQ(img->value({10.5, 21.5}), 0.0);  // top-left pixel (image row 0) is high y
  EXPECT_DOUBLE_EQ(img->value({11.5, 21.5}), 1000.0);
  EXPECT_DOUBLE_EQ(img->value({10.5, 20.5}), 200.0);
  EXPECT_DOUBLE_EQ(img->value({11.5, 20.5}), 400.0);
  {
    std::ofstream csv(dir / "map.csv");
    csv << "1,2,3\n4,5,6\n";
  }
  const auto c = load_terrain_csv((dir / "map.csv").string(), 2.0, {0, 0});
  EXPECT_DOUBLE_EQ(c->value({1, 1}), 4.0);  // the last line is the lowest row
  EXPECT_DOUBLE_EQ(c->value({5, 3}), 3.0);
  std::ofstream(dir / "bad.csv") << "1,2\n3,x\n";
  try {
    load_terrain_csv((dir / "bad.csv").string(), 1.0, {0, 0});
    FAIL();
  } catch (const core::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.csv:2"), std::string::npos) << e.what();
  }
  std::ofstream(dir / "bad.yaml") << "image: map.pgm\nresolution: 1.0\nvalue_min: 0\nvalu_max: 1\n";
  EXPECT_THROW(load_terrain_image((dir / "bad.yaml").string()), core::ConfigError);
}

TEST(RasterField, LoadsAnEightBitPngThroughLibpng) {
  const fs::path dir = fs::temp_directory_path() / "saegt_png_test";
  fs::create_directories(dir);
  // 3 x 2 grayscale image, top row first: 0 128 255 / 255 0 64.
  const png_byte px[6] = {0, 128, 255, 255, 0, 64};
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  image.width = 3;
  image.height = 2;
  image.format = PNG_FORMAT_GRAY;
  ASSERT_TRUE(png_image_write_to_file(&image, (dir / "map.png").c_str(), 0, px, 0, nullptr));
  std::ofstream(dir / "map.yaml") << "image: map.png\nresolution: 0.5\norigin: [0, 0, 0]\n"
                                     "value_min: 500\nvalue_max: 1520\nnegate: 1\n";
  const auto r = load_terrain_image((dir / "map.yaml").string());
  EXPECT_DOUBLE_EQ(r->domain().max.x, 1.5);
  EXPECT_DOUBLE_EQ(r->value({0.25, 0.75}), 1520.0);             // pixel 0, negated: high
  EXPECT_DOUBLE_EQ(r->value({1.25, 0.75}), 500.0);              // pixel 255, negated: low
  EXPECT_DOUBLE_EQ(r->value({1.25, 0.25}), 1520.0 - 64 * 4.0);  // bottom row, pixel 64
  EXPECT_GT(r->lipschitz_bound(), 0.0);
}

// Writes a width x height 16-bit grayscale PNG (top row first) with libpng.
void write_png16(const fs::path& file, int width, int height, const std::vector<png_uint_16>& px) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  image.width = static_cast<png_uint_32>(width);
  image.height = static_cast<png_uint_32>(height);
  image.format = PNG_FORMAT_LINEAR_Y;
  ASSERT_TRUE(png_image_write_to_file(&image, file.c_str(), 0, px.data(), 0, nullptr));
}

// A 16-bit grayscale PNG keeps all 65536 levels, linear (an 8-bit conversion would merge 0 and 1
// and bend the rest through sRGB).
TEST(RasterField, SixteenBitPngRoundTripsExactly) {
  const fs::path dir = fs::temp_directory_path() / "saegt_png16_test";
  fs::create_directories(dir);
  const std::vector<png_uint_16> px{0, 1, 2, 257, 1000, 32767, 32768, 65534, 65535};
  write_png16(dir / "dem.png", 3, 3, px);
  std::ofstream(dir / "dem.yaml") << "image: dem.png\nresolution: 1.0\n"
                                     "value_min: 0\nvalue_max: 65535\n";
  const auto r = load_terrain_image((dir / "dem.yaml").string());
  for (int row = 0; row < 3; ++row) {
    for (int col = 0; col < 3; ++col) {
      // Image row 0 is the top (highest y).
      const double v = r->value({col + 0.5, 2 - row + 0.5});
      EXPECT_DOUBLE_EQ(v, px[static_cast<std::size_t>(row) * 3 + col]) << row << "," << col;
    }
  }
}

// map_server's `mode`: raw takes the samples themselves; occupancy keys are refused by name.
TEST(RasterField, MapServerModesAndOccupancyKeys) {
  const fs::path dir = fs::temp_directory_path() / "saegt_png_mode_test";
  fs::create_directories(dir);
  const std::vector<png_uint_16> px{7, 40000};
  write_png16(dir / "m.png", 2, 1, px);
  std::ofstream(dir / "raw.yaml") << "image: m.png\nresolution: 1.0\nmode: raw\n";
  const auto r = load_terrain_image((dir / "raw.yaml").string());
  EXPECT_DOUBLE_EQ(r->value({0.5, 0.5}), 7.0);
  EXPECT_DOUBLE_EQ(r->value({1.5, 0.5}), 40000.0);
  const auto refusal = [&](const std::string& yaml) {
    std::ofstream(dir / "bad.yaml") << yaml;
    try {
      load_terrain_image((dir / "bad.yaml").string());
    } catch (const core::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string base = "image: m.png\nresolution: 1.0\n";
  EXPECT_NE(refusal(base + "value_min: 0\nvalue_max: 1\noccupied_thresh: 0.65\n")
                .find("bad.yaml: occupied_thresh"),
            std::string::npos);
  EXPECT_NE(
      refusal(base + "value_min: 0\nvalue_max: 1\nfree_thresh: 0.2\n").find("occupancy threshold"),
      std::string::npos);
  EXPECT_NE(refusal(base + "value_min: 0\nvalue_max: 1\nmode: trinary\n").find("'trinary'"),
            std::string::npos);
  EXPECT_NE(refusal(base + "mode: raw\nvalue_min: 0\n").find("bad.yaml: value_min"),
            std::string::npos);
}

TEST(Sensor, SeededNoiseIsReproducibleAndHasTheConfiguredSpread) {
  auto field =
      std::make_shared<FeatureField>(1000.0, std::vector<FeatureField::Bump>{},
                                     std::vector<FeatureField::Ridge>{}, Rect{{0, 0}, {1, 1}});
  ProprioceptiveSensor a(field, 20.0, 5), b(field, 20.0, 5);
  double sum = 0, sum2 = 0;
  for (int i = 0; i < 20000; ++i) {
    const double y = a.measure({0.5, 0.5});
    EXPECT_EQ(y, b.measure({0.5, 0.5}));
    sum += y - 1000;
    sum2 += (y - 1000) * (y - 1000);
  }
  EXPECT_NEAR(sum / 20000, 0.0, 0.5);
  EXPECT_NEAR(std::sqrt(sum2 / 20000), 20.0, 0.5);
}

TEST(World, IntegratesCommandsAndTrapsOnUnsafeTerrain) {
  auto field =
      std::make_shared<FeatureField>(1500.0, std::vector<FeatureField::Bump>{{{5, 0}, -1000, 0.5}},
                                     std::vector<FeatureField::Ridge>{}, Rect{{0, -2}, {10, 2}});
  AgentSpec scout;
  scout.start = {0, 0};
  scout.max_speed = 1.0;
  AgentSpec rover;
  rover.name = "rover";
  rover.kind = AgentKind::kUnicycle;
  rover.start = {0, 1};
  rover.max_speed = 1.0;
  rover.max_turn_rate = 0.5;
  World w(field, 1000.0, {scout, rover});
  w.command_velocity(0, {3.0, 0.0});  // clamped to 1 m/s
  w.command_unicycle(1, 1.0, 0.5);
  w.step(1.0);
  EXPECT_NEAR(w.state(0).position.x, 1.0, 1e-12);
  EXPECT_NEAR(w.state(1).position.x, std::sin(0.5) / 0.5, 1e-12);
  EXPECT_NEAR(w.state(1).position.y, 1.0 + (1 - std::cos(0.5)) / 0.5, 1e-12);
  EXPECT_NEAR(w.state(1).heading, 0.5, 1e-12);
  EXPECT_EQ(w.now(), 1'000'000'000);
  for (int i = 0; i < 4; ++i) w.step(1.0);  // the scout walks into the soft patch at x = 5
  EXPECT_TRUE(w.state(0).trapped);
  EXPECT_GE(w.state(0).unsafe_steps, 1);
  const Vec2 stuck = w.state(0).position;
  w.step(1.0);
  EXPECT_EQ(w.state(0).position, stuck);  // trapped agents do not move
  EXPECT_EQ(w.state(1).unsafe_steps, 0);
}

// Whole steps: a point agent that steps over a thin soft band in one period, both end points on
// good ground, is unsafe (an end-point check would not see it).
// Contacts: two bodies that pass through each other mid-period are caught (their end points are
// far apart), bodies that keep apart are not, and the closest approach is reported.
TEST(World, CountsContactsBetweenBodiesAtEqualTimes) {
  auto field = std::make_shared<FeatureField>(1500.0, std::vector<FeatureField::Bump>{},
                                              std::vector<FeatureField::Ridge>{},
                                              Rect{{-10, -10}, {10, 10}});
  AgentSpec a;
  a.start = {-1, 0};
  a.max_speed = 5.0;
  a.body_radius = 0.2;
  AgentSpec b;
  b.name = "rover";
  b.start = {1, 0.1};
  b.max_speed = 5.0;
  b.radius = 0.25;  // body_radius unset: the terrain radius counts
  World w(field, 1000.0, {a, b});
  EXPECT_DOUBLE_EQ(w.spec(1).contact_radius(), 0.25);
  // Head-on, crossing within one period: at t = 0.5 they are 0.1 m apart (< 0.45).
  w.command_velocity(0, {2.0, 0.0});
  w.command_velocity(1, {-2.0, 0.0});
  w.step(1.0);
  EXPECT_EQ(w.contacts(), 1);
  EXPECT_LT(w.closest_approach(), -0.3);
  // Apart and parallel: no more contacts.
  World far(field, 1000.0, {a, b});
  far.command_velocity(0, {0.0, 1.0});
  far.command_velocity(1, {0.0, 1.0});
  for (int i = 0; i < 5; ++i) far.step(0.5);
  EXPECT_EQ(far.contacts(), 0);
  // Less the slack of the sampled test: (0.5 + 0.5) / 64 per period of these motions.
  EXPECT_NEAR(far.closest_approach(), std::hypot(2.0, 0.1) - 0.45 - 1.0 / 64, 1e-9);
}

TEST(World, AStepAcrossAThinSoftBandIsUnsafe) {
  auto field = std::make_shared<FeatureField>(
      1500.0, std::vector<FeatureField::Bump>{},
      std::vector<FeatureField::Ridge>{{{5, -2}, {5, 2}, -1000, 0.05}}, Rect{{0, -2}, {10, 2}});
  AgentSpec scout;
  scout.start = {4.5, 0};
  scout.max_speed = 2.0;
  World w(field, 1000.0, {scout});
  w.command_velocity(0, {1.0, 0.0});
  w.step(1.0);
  ASSERT_GE(field->value(w.state(0).position), 1000.0);
  ASSERT_GE(field->value({4.5, 0}), 1000.0);
  EXPECT_EQ(w.state(0).unsafe_steps, 1);
  EXPECT_EQ(w.state(0).undecided_steps, 0);
  EXPECT_TRUE(w.state(0).trapped);
}

// Whole bodies: a disc body whose centre passes beside a soft patch touches it; the same motion
// of a point does not.
TEST(World, ADiscBodyBesideASoftPatchIsUnsafe) {
  auto field = std::make_shared<FeatureField>(
      1500.0, std::vector<FeatureField::Bump>{{{5, 0.4}, -1000, 0.08}},
      std::vector<FeatureField::Ridge>{}, Rect{{0, -2}, {10, 2}});
  for (const double radius : {0.0, 0.5}) {
    SCOPED_TRACE(radius);
    AgentSpec rover;
    rover.name = "rover";
    rover.kind = AgentKind::kUnicycle;
    rover.start = {4.0, 0.0};
    rover.max_speed = 1.0;
    rover.radius = radius;
    World w(field, 1000.0, {rover});
    w.command_unicycle(0, 1.0, 0.0);
    for (int i = 0; i < 20; ++i) w.step(0.1);
    EXPECT_EQ(w.state(0).unsafe_steps > 0, radius > 0.0);
  }
}

// Arcs: a unicycle's half turn bulges over a soft patch far from its chord.
TEST(World, AnArcIsJudgedAlongTheArcNotItsChord) {
  auto field =
      std::make_shared<FeatureField>(1500.0, std::vector<FeatureField::Bump>{{{1, 1}, -1000, 0.1}},
                                     std::vector<FeatureField::Ridge>{}, Rect{{-2, -2}, {4, 4}});
  AgentSpec rover;
  rover.name = "rover";
  rover.kind = AgentKind::kUnicycle;
  rover.start = {0, 0};
  rover.max_speed = 10.0;
  rover.max_turn_rate = 10.0;
  World w(field, 1000.0, {rover});
  w.command_unicycle(0, M_PI, M_PI);  // radius 1, half a turn in 1 s: (0,0) -> (0,2) via (1,1)
  w.step(1.0);
  EXPECT_NEAR(w.state(0).position.x, 0.0, 1e-12);
  EXPECT_NEAR(w.state(0).position.y, 2.0, 1e-12);
  EXPECT_TRUE(w.state(0).motion.arc);
  EXPECT_EQ(w.state(0).unsafe_steps, 1);
}

// Sweep::distance against a dense sampling of the path, for random segments and arcs.
TEST(Sweep, DistanceMatchesSampling) {
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (int trial = 0; trial < 200; ++trial) {
    Sweep s;
    s.a = {u(rng), u(rng)};
    if (trial % 2) {
      s.arc = true;
      s.centre = {u(rng), u(rng)};
      s.r = (s.a - s.centre).norm();
      s.theta0 = std::atan2(s.a.y - s.centre.y, s.a.x - s.centre.x);
      s.dtheta = 2.0 * u(rng);
      s.b = s.at(1.0);
    } else {
      s.b = {u(rng), u(rng)};
    }
    for (int q = 0; q < 20; ++q) {
      const Vec2 p{u(rng), u(rng)};
      double best = 1e9;
      for (int i = 0; i <= 5000; ++i) best = std::min(best, (p - s.at(i / 5000.0)).norm());
      EXPECT_NEAR(s.distance(p), best, 2e-3 * std::max(1.0, s.length())) << trial;
      EXPECT_LE(s.distance(p), best + 1e-9);
    }
  }
}

// swept_below never calls a body safe where dense sampling finds f < h on it.
TEST(Sweep, BranchAndBoundIsSoundAgainstSampling) {
  std::mt19937_64 rng(6);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  int unsafe = 0, safe = 0, undecided_count = 0;
  for (int trial = 0; trial < 200; ++trial) {
    // A new field every 20 sweeps (its Lipschitz bound costs a lattice of evaluations).
    static std::unique_ptr<FeatureField> field_ptr;
    if (trial % 20 == 0) {
      std::vector<FeatureField::Bump> bumps;
      for (int b = 0; b < 6; ++b) {
        bumps.push_back(
            {{4 * u01(rng), 4 * u01(rng)}, -400 - 600 * u01(rng), 0.2 + 0.3 * u01(rng)});
      }
      field_ptr = std::make_unique<FeatureField>(1500.0, bumps, std::vector<FeatureField::Ridge>{},
                                                 Rect{{-1, -1}, {5, 5}});
    }
    const FeatureField& field = *field_ptr;
    Sweep s;
    s.a = {4 * u01(rng), 4 * u01(rng)};
    s.b = s.a + Vec2{u01(rng) - 0.5, u01(rng) - 0.5};
    const double radius = 0.3 * u01(rng);
    const double h = 1000.0;
    bool undecided = false;
    const bool below = swept_below(field, s, radius, h, &undecided);
    undecided_count += undecided;
    bool sampled_below = false;
    for (int i = 0; i <= 60 && !sampled_below; ++i) {
      const Vec2 c = s.at(i / 60.0);
      for (int j = 0; j < 200 && !sampled_below; ++j) {
        const double r = radius * std::sqrt(u01(rng)), t = 2 * M_PI * u01(rng);
        sampled_below = field.value(c + Vec2{r * std::cos(t), r * std::sin(t)}) < h;
      }
    }
    if (sampled_below) {
      EXPECT_TRUE(below) << trial;
    }
    (below ? unsafe : safe)++;
  }
  EXPECT_GT(unsafe, 20);
  EXPECT_GT(safe, 20);
  // Best first settles every case here within the budget (undecided would count as unsafe).
  EXPECT_EQ(undecided_count, 0);
}

}  // namespace
}  // namespace saegt::sim
