// End-to-end missions: the shipped scenarios run in process, checked against the simulator's
// ground truth, with several seeds, plus a negative control that shows the checks can fail.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "bench_safety.hpp"
#include "mission_run.hpp"
#include "saegt/core/error.hpp"
#include "saegt/sim/terrain.hpp"
#include "scenario.hpp"

namespace saegt {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string scenario_path(const std::string& name) {
  return std::string(SAEGT_SOURCE_DIR) + "/config/scenarios/" + name + ".yaml";
}

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("saegt_scenario_" + name);
  fs::remove_all(d);
  return d;
}

// Reads trace.csv and checks its header and that every row stands on truly safe terrain.
long rows_below_threshold(const fs::path& trace, double h, long& rows) {
  std::ifstream f(trace);
  std::string line;
  std::getline(f, line);
  EXPECT_EQ(line, "t,agent,x,y,f_true");
  long below = 0;
  rows = 0;
  while (std::getline(f, line)) {
    std::stringstream ss(line);
    std::string t, agent, x, y, v;
    std::getline(ss, t, ',');
    std::getline(ss, agent, ',');
    std::getline(ss, x, ',');
    std::getline(ss, y, ',');
    std::getline(ss, v, ',');
    ++rows;
    below += std::stod(v) < h;
  }
  return below;
}

// Runs a scenario once and checks it passed with no unsafe or uncertified step; returns its
// metrics (and leaves trace.csv in `dir`).
json expect_safe_success(const std::string& name, std::optional<std::uint64_t> seed = {},
                         fs::path* out_dir = nullptr) {
  SCOPED_TRACE(name + (seed ? " seed " + std::to_string(*seed) : ""));
  const scenario::Scenario s = scenario::load_scenario(scenario_path(name), seed);
  cli::MissionOptions o;
  const fs::path dir = fresh_dir(name + (seed ? std::to_string(*seed) : ""));
  o.out_dir = dir.string();
  const cli::MissionResult r = cli::run_mission(s, o);
  const json& m = r.metrics;
  EXPECT_TRUE(r.passed) << r.failed_because;
  EXPECT_EQ(m["unsafe_steps"], 0);
  EXPECT_EQ(m["false_safe_cells"], 0);
  EXPECT_EQ(m["uncertified_steps"], 0);
  long rows = 0;
  EXPECT_EQ(rows_below_threshold(dir / "trace.csv", s.scout.explorer.safety.h, rows), 0);
  EXPECT_GT(rows, 10);
  EXPECT_TRUE(!s.scout.explorer.goal || m["reached_goal"].get<bool>());
  if (out_dir != nullptr) *out_dir = dir;
  return m;
}

TEST(MissionScenarios, DefaultReachesItsGoalSafelyForSeveralSeeds) {
  for (std::uint64_t seed : {1, 2, 3, 4, 5, 7}) expect_safe_success("default", seed);
}

// The rover reaches its goal behind the ridge, only on certified ground, for several seeds; its
// footprint, swept along every motion, never leaves the scout's certificate. One run per seed.
TEST(MissionScenarios, RoverEscortReachesTheGoalSafely) {
  for (std::uint64_t seed : {7, 1, 2}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    fs::path dir;
    const json m = expect_safe_success("rover_escort", seed, &dir);
    EXPECT_TRUE(m["rover_reached_goal"].get<bool>()) << m.dump(2);
    EXPECT_EQ(m["rover_unsafe_steps"], 0);
    EXPECT_EQ(m["rover_uncertified_steps"], 0);
    EXPECT_GT(m["rover_path_length_m"].get<double>(), 12.0);  // around the ridge, not through
    EXPECT_GE(m["plans"].get<int>(), 1);
    // The two bodies never touched (the simulator's count), and kept apart by some margin.
    EXPECT_EQ(m["contacts"], 0);
    EXPECT_GT(m["closest_approach_m"].get<double>(), 0.0);
    // It follows the exact plan by curvature, rotating in place only at the start.
    EXPECT_LE(m["rover_time_ratio"].get<double>(), 1.2) << m.dump(2);
    // The trace has rows for both agents.
    std::ifstream f(dir / "trace.csv");
    std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    EXPECT_NE(text.find(",rover,"), std::string::npos);
    EXPECT_NE(text.find(",scout,"), std::string::npos);
  }
}

// A rover with a turning radius of 0.3 m: curvature-bounded exact plans, followed by the curvature
// tracker without turning in place; time to goal (from its first motion) at most 1.2 x driven
// length / speed, and safe, for several seeds.
TEST(MissionScenarios, TurningRoverFollowsCurvatureToItsGoal) {
  for (std::uint64_t seed : {7, 1, 2}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    scenario::Scenario s = scenario::load_scenario(scenario_path("rover_escort"), seed);
    s.rover->planner.turning_radius = s.rover->tracker.turning_radius = 0.3;
    cli::MissionOptions o;
    o.out_dir = fresh_dir("rover_turning" + std::to_string(seed)).string();
    const cli::MissionResult r = cli::run_mission(s, o);
    const json& m = r.metrics;
    EXPECT_TRUE(r.passed) << r.failed_because;
    EXPECT_TRUE(m["rover_reached_goal"].get<bool>()) << m.dump(2);
    EXPECT_EQ(m["rover_unsafe_steps"], 0);
    EXPECT_EQ(m["rover_uncertified_steps"], 0);
    EXPECT_LE(m["rover_time_ratio"].get<double>(), 1.2) << m.dump(2);
    std::cout << "seed " << seed << ": rover_time_ratio " << m["rover_time_ratio"] << ", path "
              << m["rover_path_length_m"] << " m\n";
  }
}

// Negative control of the contact count: the rover's goal moved to 0.25 m from where the scout
// parks, and a rover that does not know about the scout (its planner and shield see no other
// agent) drives into the parked scout; the simulator counts the contacts and the mission fails on
// them. (With the agents seen, the same rover reports its goal blocked instead.)
TEST(MissionScenarios, ContactNegativeControlIsCaught) {
  scenario::Scenario s = scenario::load_scenario(scenario_path("rover_escort"));
  s.rover->goal = {14.0, 6.0};
  s.scout.waypoints = {s.rover->goal};
  cli::MissionOptions o;
  o.out_dir = fresh_dir("contact_negative").string();
  o.agents_blind = true;
  const cli::MissionResult r = cli::run_mission(s, o);
  const json& m = r.metrics;
  std::cout << "blind agents: " << m["contacts"] << " contact periods, closest approach "
            << m.value("closest_approach_m", 0.0) << " m\n";
  EXPECT_GT(m["contacts"].get<long>(), 0) << m.dump(2);
  EXPECT_FALSE(r.passed);
  EXPECT_NE(r.failed_because.find("agents in contact"), std::string::npos) << r.failed_because;
}

// corridor_yield: the neck is too narrow for the rover to pass the scout, so the rover waits for
// the scout to leave it: before entering (seed 7) or, having driven in when the scout comes back,
// by giving way and backing out (seed 8). Both reach their goals, never touch, and stay certified.
TEST(MissionScenarios, CorridorRoverWaitsForTheScoutToLeaveTheNeck) {
  for (std::uint64_t seed : {7, 8}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const json m = expect_safe_success("corridor_yield", seed);
    EXPECT_TRUE(m["rover_reached_goal"].get<bool>()) << m.dump(2);
    EXPECT_EQ(m["rover_unsafe_steps"], 0);
    EXPECT_EQ(m["rover_uncertified_steps"], 0);
    EXPECT_EQ(m["contacts"], 0);
    EXPECT_GT(m["closest_approach_m"].get<double>(), 0.1);
    EXPECT_GT(m["rover_agent_waits"].get<long>(), 0) << m.dump(2);
    if (seed == 8) {
      EXPECT_GE(m["rover_give_ways"].get<long>(), 1) << m.dump(2);
    }
    std::cout << "seed " << seed << ": rover waited " << m["rover_agent_waits"]
              << " periods, gave way " << m["rover_give_ways"] << " times, scout waited "
              << m["agent_waits"] << " periods, closest approach " << m["closest_approach_m"]
              << " m\n";
  }
}

// Negative control of corridor_yield: agents told of no one meet in the neck and touch.
TEST(MissionScenarios, CorridorNegativeControlIsCaught) {
  const scenario::Scenario s = scenario::load_scenario(scenario_path("corridor_yield"));
  cli::MissionOptions o;
  o.out_dir = fresh_dir("corridor_negative").string();
  o.agents_blind = true;
  const cli::MissionResult r = cli::run_mission(s, o);
  EXPECT_GT(r.metrics["contacts"].get<long>(), 0) << r.metrics.dump(2);
  EXPECT_FALSE(r.passed);
}

// Negative control: a rover that believes its footprint is much smaller than it is (planner
// 0.09 m, shield 0.04 m) is caught by the independent footprint check with a true 0.7 m body.
TEST(MissionScenarios, RoverNegativeControlIsCaught) {
  scenario::Scenario s = scenario::load_scenario(scenario_path("rover_escort"));
  s.rover->radius = 0.04;
  s.rover->margin = 0.05;
  cli::MissionOptions o;
  o.out_dir = fresh_dir("rover_negative").string();
  o.rover_true_radius = 0.7;
  o.agents_blind = true;  // this control is about the footprint, not the agents
  const cli::MissionResult r = cli::run_mission(s, o);
  const json& m = r.metrics;
  EXPECT_GT(m["rover_path_length_m"].get<double>(), 0.0);
  EXPECT_GT(m["rover_uncertified_steps"].get<long>(), 0)
      << "the footprint check did not notice a body larger than the rover believed";
  // The swept 0.7 m body touches the soft ridge (ground truth of the whole footprint), and the
  // mission fails.
  EXPECT_GT(m["rover_unsafe_steps"].get<long>(), 0);
  EXPECT_FALSE(r.passed);
  std::cout << "negative control: " << m["rover_uncertified_steps"] << " uncertified and "
            << m["rover_unsafe_steps"] << " unsafe rover steps\n";
}

TEST(MissionScenarios, PaperNavigationAAndB) {
  expect_safe_success("paper_navigation_a");
  expect_safe_success("paper_navigation_b");
}

// Motion quality of the default (diffeomorphic) controller, against the grid controller on the
// same scenario: the shield acts in at most 1 % of the control periods, at most 1 leg in 100 falls
// back, and the walked path is at most 1.05x the grid controller's, and at most 1.05x the
// certified shortest paths of the legs it ran (path_over_reference; the grid controller's is 1).
// Measured (shield / fallbacks / x grid / x reference): default 0 % / 0 / 0.68x / 1.017x,
// paper_navigation_a 0.08 % / 0 / 1.014x / 1.014x, paper_navigation_b 0.06 % / 0 / 1.015x /
// 1.019x. The model alone (mission.straight_legs false) holds the grid bounds too: 0 % / 0 /
// 0.80x, 0.09 % / 0 / 1.038x, 0.05 % / 0 / 1.039x. Negative control: the controller before (the
// model on the exact staircase polygon with 2-cell collars, every leg through it) fails them on
// paper_navigation_a (4.95 %, 17 fallbacks, 1.11x).
TEST(MissionScenarios, DiffeomorphicControllerRarelyNeedsItsShield) {
  enum class Variant { kDefault, kModelOnly, kBefore };
  auto run = [](const std::string& name, mission::Controller c, Variant v = Variant::kDefault) {
    scenario::Scenario s = scenario::load_scenario(scenario_path(name));
    s.scout.controller = c;
    if (v != Variant::kDefault) s.scout.straight_legs = false;
    if (v == Variant::kBefore) {
      s.scout.diffeo_smoothing_cells = 0.0;
      s.scout.diffeo_cells.epsilon = s.scout.diffeo_cells.collar = s.scout.diffeo_cells.mu1 = 2.0;
    }
    cli::MissionOptions o;
    o.out_dir = fresh_dir(name + "_quality").string();
    const cli::MissionResult r = cli::run_mission(s, o);
    EXPECT_TRUE(r.passed) << r.failed_because;
    return r.metrics;
  };
  auto within = [](const json& m, const json& grid, bool reference) {
    const double shield =
        m["shield_activations"].get<double>() / m["control_periods"].get<double>();
    const double fallbacks =
        m["controller_fallbacks"].get<double>() / m["iterations"].get<double>();
    const double ratio = m["path_length_m"].get<double>() / grid["path_length_m"].get<double>();
    const double over_reference = m["path_over_reference"].get<double>();
    std::cout << "shield " << 100 * shield << " %, " << m["controller_fallbacks"]
              << " fallbacks, path " << ratio << "x the grid controller's, " << over_reference
              << "x the reference\n";
    return shield <= 0.01 && fallbacks <= 0.01 && ratio <= 1.05 &&
           (!reference || over_reference <= 1.05);
  };
  for (const std::string name : {"default", "paper_navigation_a", "paper_navigation_b"}) {
    SCOPED_TRACE(name);
    const json grid = run(name, mission::Controller::kGrid);
    EXPECT_NEAR(grid["path_over_reference"].get<double>(), 1.0, 1e-9);
    const json m = run(name, mission::Controller::kDiffeomorphic);
    EXPECT_TRUE(within(m, grid, true)) << m.dump(2);
    EXPECT_GT(m["straight_legs"].get<long>(), 0);
    EXPECT_EQ(m["unsafe_steps"], 0);
    EXPECT_EQ(m["uncertified_steps"], 0);
    const json model = run(name, mission::Controller::kDiffeomorphic, Variant::kModelOnly);
    EXPECT_TRUE(within(model, grid, false)) << model.dump(2);
    EXPECT_EQ(model["straight_legs"], 0);
    EXPECT_EQ(model["unsafe_steps"], 0);
    EXPECT_EQ(model["uncertified_steps"], 0);
    if (name == "paper_navigation_a") {
      EXPECT_FALSE(
          within(run(name, mission::Controller::kDiffeomorphic, Variant::kBefore), grid, false));
    }
  }
}

// Default seed 8: a subgoal projects to where the scout already stands, so the reactive
// controllers measured in place until the iteration limit (400 iterations, 361 periods at
// (5.75, 7.12); the grid controller, which walks to the subgoal itself, took 80). Now such a leg
// walks straight to the subgoal inside the continuous certificate, and the next one returns into
// the polygon the same way: both reactive controllers reach the goal, certified all the way.
TEST(MissionScenarios, ReactiveControllersDoNotMeasureInPlaceForever) {
  for (const mission::Controller c :
       {mission::Controller::kDiffeomorphic, mission::Controller::kFallback}) {
    scenario::Scenario s = scenario::load_scenario(scenario_path("default"), 8);
    s.scout.controller = c;
    cli::MissionOptions o;
    o.out_dir = fresh_dir("default_seed8").string();
    const cli::MissionResult r = cli::run_mission(s, o);
    EXPECT_TRUE(r.passed) << r.failed_because;
    EXPECT_GE(r.metrics["excursions"].get<long>(), 1);
    EXPECT_LT(r.metrics["iterations"].get<long>(), 100);
    EXPECT_EQ(r.metrics["unsafe_steps"], 0);
    EXPECT_EQ(r.metrics["uncertified_steps"], 0);
  }
}

TEST(MissionScenarios, PaperExploration) {
  expect_safe_success("paper_exploration");
}

// The shipped GeoTIFF scenario: a DEM read through GDAL (slope and roughness to traversability)
// gives a mission that reaches its goal on certified ground only, for several seeds.
TEST(MissionScenarios, CraterDemReachesItsGoalSafely) {
  for (std::uint64_t seed : {11, 1, 2, 3}) {
    const json m = expect_safe_success("crater_dem", seed);
    // The crater and the no-data corner are in the way: less than the whole grid is reachable.
    EXPECT_LT(m["true_reachable_safe_area_m2"].get<double>(), 16.0 * 12.0 * 0.8);
  }
}

// The DEM in the repository is what its script makes: the script runs (nothing downloaded) and
// its elevations are the shipped file's, pixel for pixel (the loaded fields agree everywhere).
TEST(MissionScenarios, CraterDemIsWhatItsScriptMakes) {
  const fs::path dir = fresh_dir("crater_dem_script");
  fs::create_directories(dir);
  const std::string made = (dir / "made.tif").string();
  const std::string cmd = std::string(SAEGT_SOURCE_DIR) +
                          "/config/scenarios/terrain/make_crater_dem.sh " + made + " > /dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  sim::DemSource shipped;
  shipped.file = std::string(SAEGT_SOURCE_DIR) + "/config/scenarios/terrain/crater_dem.tif";
  sim::DemSource fresh = shipped;
  fresh.file = made;
  const auto a = sim::load_terrain_dem(shipped), b = sim::load_terrain_dem(fresh);
  ASSERT_EQ(a->domain().max.x, b->domain().max.x);
  ASSERT_EQ(a->domain().max.y, b->domain().max.y);
  for (double y = 0.125; y < 12.0; y += 0.25) {
    for (double x = 0.125; x < 16.0; x += 0.25) {
      ASSERT_EQ(a->value({x, y}), b->value({x, y})) << x << ", " << y;
    }
  }
}

// A DEM whose unknown ground would count as traversable is refused, naming the key.
TEST(MissionScenarios, DemNodataMustBeBelowH) {
  std::ifstream in(scenario_path("crater_dem"));
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string from = "    nodata: 0 ";
  ASSERT_NE(text.find(from), std::string::npos);
  text.replace(text.find(from), from.size(), "    nodata: 1200 ");
  const fs::path dir = fresh_dir("crater_nodata");
  fs::create_directories(dir / "terrain");
  fs::copy_file(std::string(SAEGT_SOURCE_DIR) + "/config/scenarios/terrain/crater_dem.tif",
                dir / "terrain/crater_dem.tif");
  std::ofstream(dir / "s.yaml") << text;
  try {
    scenario::load_scenario((dir / "s.yaml").string());
    FAIL() << "a nodata traversability above h was accepted";
  } catch (const core::ConfigError& e) {
    EXPECT_NE(
        std::string(e.what()).find("terrain.traversability.nodata: got \"1200\", expected a DEM "
                                   "nodata traversability below saegt.h = 1000"),
        std::string::npos)
        << e.what();
  }
}

// A scenario whose terrain is a PGM image with map_server-style metadata.
TEST(MissionScenarios, ImageTerrainScenarioRuns) {
  const fs::path dir = fresh_dir("image");
  fs::create_directories(dir);
  {
    std::ofstream pgm(dir / "field.pgm");
    pgm << "P2\n20 12\n255\n";
    for (int row = 0; row < 12; ++row) {
      for (int col = 0; col < 20; ++col) {
        // A smooth soft wall hanging from the top edge (image row 0 is the highest y).
        const double dx = col - 9.5, dy = std::max(0.0, row - 6.0);
        const double v = 230.0 - 200.0 * std::exp(-(dx * dx + dy * dy) / (2 * 2.0 * 2.0));
        pgm << static_cast<int>(std::lround(v)) << (col + 1 < 20 ? " " : "\n");
      }
    }
    std::ofstream(dir / "field.yaml") << "image: field.pgm\nresolution: 0.5\n"
                                         "origin: [0.0, 0.0, 0.0]\nvalue_min: 600\n"
                                         "value_max: 1620\n";
  }
  std::ifstream in(scenario_path("default"));
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto from = text.find("terrain:"), to = text.find("scout:");
  text.replace(from, to - from, "terrain: {type: image, yaml: field.yaml}\n");
  text.replace(text.find("grid: {nx: 60, ny: 40"), 21, "grid: {nx: 40, ny: 24");
  text.replace(text.find("goal: [13.5, 6.0]"), 17, "goal: [8.5, 5.0]");
  text.replace(text.find("start: [1.5, 5.0]"), 17, "start: [1.5, 3.0]");
  std::ofstream(dir / "scenario.yaml") << text;
  const scenario::Scenario s = scenario::load_scenario((dir / "scenario.yaml").string());
  EXPECT_NE(s.terrain->describe().find("field.pgm"), std::string::npos);
  const cli::MissionResult r = cli::run_mission(s, {});
  EXPECT_EQ(r.metrics["unsafe_steps"], 0);
  EXPECT_EQ(r.metrics["false_safe_cells"], 0);
  EXPECT_TRUE(r.metrics["reached_goal"].get<bool>()) << r.metrics.dump();
}

// The reactive fallback controller (local free space of the certified polygon's obstacle pieces,
// shielded) drives the same missions safely; its stalls switch legs to the grid path.
TEST(MissionScenarios, FallbackControllerIsSafeOnThePaperScenarios) {
  for (const char* name : {"default", "paper_navigation_a", "paper_navigation_b"}) {
    SCOPED_TRACE(name);
    scenario::Scenario s = scenario::load_scenario(scenario_path(name));
    s.scout.controller = mission::Controller::kFallback;
    const fs::path dir = fresh_dir(std::string("fallback_") + name);
    cli::MissionOptions o;
    o.out_dir = dir.string();
    o.dump_certificates = 1000000;  // only the last one
    const cli::MissionResult r = cli::run_mission(s, o);
    EXPECT_TRUE(r.metrics["reached_goal"].get<bool>()) << r.metrics.dump();
    EXPECT_EQ(r.metrics["unsafe_steps"], 0);
    EXPECT_EQ(r.metrics["uncertified_steps"], 0);
    // beta = 3 (1.73 sigma, the paper's setting) does not promise zero false-safe cells: with the
    // measurement positions of this controller paper_navigation_a certifies 2 cells whose true
    // value is below h (never stepped on). The default beta = 9 must certify none.
    EXPECT_TRUE(std::string(name) != "default" || r.metrics["false_safe_cells"] == 0);
    EXPECT_EQ(r.metrics["controller"], "fallback");
    EXPECT_TRUE(r.metrics.contains("shield_activations"));
    long rows = 0;
    EXPECT_EQ(rows_below_threshold(dir / "trace.csv", s.scout.explorer.safety.h, rows), 0);
    char last[32];
    std::snprintf(last, sizeof(last), "iter_%04d.json", r.metrics["iterations"].get<int>());
    std::ifstream cf(dir / "certificates" / last);
    const json cert = json::parse(cf);
    ASSERT_EQ(cert["polygons"].size(), 1u);
    EXPECT_GE(cert["polygons"][0]["outer"].size(), 4u);
  }
}

// The diffeomorphic controller (issue #4's scenario test): paper_navigation_a reaches
// its goal with 0 unsafe steps and every position inside the certificate valid at that moment.
TEST(MissionScenarios, DiffeomorphicControllerReachesTheGoalSafely) {
  scenario::Scenario s = scenario::load_scenario(scenario_path("paper_navigation_a"));
  s.scout.controller = mission::Controller::kDiffeomorphic;
  const fs::path dir = fresh_dir("diffeomorphic");
  cli::MissionOptions o;
  o.out_dir = dir.string();
  const cli::MissionResult r = cli::run_mission(s, o);
  EXPECT_TRUE(r.metrics["reached_goal"].get<bool>()) << r.metrics.dump();
  EXPECT_EQ(r.metrics["unsafe_steps"], 0);
  EXPECT_EQ(r.metrics["uncertified_steps"], 0);
  EXPECT_EQ(r.metrics["controller"], "diffeomorphic");
  long rows = 0;
  EXPECT_EQ(rows_below_threshold(dir / "trace.csv", s.scout.explorer.safety.h, rows), 0);
}

// Measuring at every footstep (legged robots sense at each footfall): more readings per
// iteration, still no unsafe step and still inside the certificate.
TEST(MissionScenarios, FootstepMeasurementsStaySafe) {
  scenario::Scenario s = scenario::load_scenario(scenario_path("default"));
  s.scout.measurement = mission::MeasurementMode::kFootstep;
  s.scout.footstep_length = 0.3;
  const cli::MissionResult r = cli::run_mission(s, {});
  EXPECT_TRUE(r.passed) << r.failed_because;
  EXPECT_EQ(r.metrics["unsafe_steps"], 0);
  EXPECT_EQ(r.metrics["uncertified_steps"], 0);
  EXPECT_GT(r.metrics["measurements"].get<long>(), r.metrics["iterations"].get<long>() + 8);
}

// Negative control: the same default mission with a scout that believes L is 5 times smaller
// than the truth must be caught by the ground-truth checks (unsafe steps or false-safe cells).
TEST(MissionScenarios, NegativeControlWrongLipschitzIsDetected) {
  scenario::Scenario s = scenario::load_scenario(scenario_path("default"));
  s.scout.explorer.safety.lipschitz *= 0.2;
  const cli::MissionResult r = cli::run_mission(s, {});
  const long unsafe = r.metrics["unsafe_steps"].get<long>();
  const long false_safe = r.metrics["false_safe_cells"].get<long>();
  EXPECT_GT(unsafe + false_safe, 0) << "the checks must be able to fail";
  EXPECT_FALSE(r.passed);
}

TEST(MissionScenarios, OutputsFramesAndCertificates) {
  const scenario::Scenario s = scenario::load_scenario(scenario_path("default"));
  const fs::path dir = fresh_dir("outputs");
  cli::MissionOptions o;
  o.out_dir = dir.string();
  o.frames = true;
  o.dump_certificates = 20;
  const cli::MissionResult r = cli::run_mission(s, o);
  const int it = r.metrics["iterations"].get<int>();
  for (const char* key : {"reached_goal", "iterations", "measurements", "unsafe_steps",
                          "false_safe_cells", "certified_area_m2", "true_reachable_safe_area_m2",
                          "path_length_m", "h", "seed", "wall_time_s", "iteration_compute_ms"}) {
    EXPECT_TRUE(r.metrics.contains(key)) << key;
  }
  std::ifstream png(dir / "final.png", std::ios::binary);
  char sig[8] = {};
  png.read(sig, 8);
  EXPECT_EQ(std::string(sig + 1, 3), "PNG");
  EXPECT_TRUE(fs::exists(dir / "frames" / "0001.png"));
  char last[16];
  std::snprintf(last, sizeof(last), "%04d.png", it);
  EXPECT_TRUE(fs::exists(dir / "frames" / last));
  EXPECT_TRUE(fs::exists(dir / "certificates" / "iter_0020.json"));
  std::snprintf(last, sizeof(last), "iter_%04d.json", it);
  ASSERT_TRUE(fs::exists(dir / "certificates" / last)) << "the last iteration is always dumped";
  std::ifstream cf(dir / "certificates" / last);
  const json cert = json::parse(cf);
  EXPECT_EQ(cert["iteration"], it);
  ASSERT_GT(cert["discs"].size(), 0u);
  EXPECT_EQ(cert["discs"][0].size(), 3u);
  std::ifstream mf(dir / "metrics.json");
  EXPECT_EQ(json::parse(mf)["iterations"], it);
}

TEST(SafetyBench, NormalModelIsSafeAndAWrongModelIsCaught) {
  cli::SafetyBenchOptions o;
  o.trials = 6;
  o.seed = 100;
  const json ok = cli::run_safety_bench(o);
  EXPECT_EQ(ok["runs_with_unsafe"], 0);
  EXPECT_EQ(ok["unsafe_steps_total"], 0);
  EXPECT_EQ(ok["false_safe_cells_total"], 0);
  EXPECT_EQ(ok["uncertified_steps_total"], 0);
  o.lipschitz_scale = 0.25;
  const json bad = cli::run_safety_bench(o);
  EXPECT_GE(bad["runs_with_unsafe"].get<long>(), 2) << bad.dump();
  EXPECT_GT(bad["false_safe_cells_total"].get<long>(), 0);
}

}  // namespace
}  // namespace saegt
