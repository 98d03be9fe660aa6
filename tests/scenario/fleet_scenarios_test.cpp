// Fleets end to end, in process (docs/fleets.md): the shipped fleet scenario passes on several
// seeds with every agent safe and certified; every scout holds the same certificate at every
// tick; the scouts keep their subgoals apart; and the negative controls show that these checks
// fail when the measurements and claims are not shared.
#include <gtest/gtest.h>

#include <filesystem>
#include <iostream>
#include <memory>

#include "bench_safety.hpp"
#include "harness.hpp"
#include "in_process.hpp"
#include "mission_run.hpp"
#include "scenario.hpp"

namespace saegt {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string scenario_path(const std::string& name) {
  return std::string(SAEGT_SOURCE_DIR) + "/config/scenarios/" + name + ".yaml";
}

bool same_discs(const safety::Certificate& a, const safety::Certificate& b) {
  if (a.discs().size() != b.discs().size()) return false;
  for (std::size_t i = 0; i < a.discs().size(); ++i) {
    const safety::Disc &x = a.discs()[i], &y = b.discs()[i];
    if (!(x.centre == y.centre) || x.radius != y.radius) return false;
  }
  return true;
}

// What a fleet run showed, tick by tick.
struct FleetRun {
  record::MissionResult result;
  long ticks = 0;
  long ticks_with_different_certificates = 0;  // two active scouts with different ones
  long ticks_with_different_seqs = 0;
  long clash_ticks = 0;      // ticks on which two active scouts' subgoals were within the spacing,
                             // for the second tick in a row (a same-period choice is resolved next)
  long last_clash_tick = 0;  // the last such tick (0: none)
};

FleetRun run_fleet(const scenario::Scenario& s, harness::HarnessOptions ho = {}) {
  FleetRun out;
  harness::MissionHarness h(s, ho);
  const harness::InProcessFleet fleet(s);
  const auto& scouts = fleet.scouts();
  const double spacing = s.scout.subgoal_spacing_cells * s.grid.resolution;
  std::vector<std::vector<bool>> clashed(s.scout_count(), std::vector<bool>(s.scout_count()));
  h.on_tick = [&](const harness::MissionHarness&) {
    ++out.ticks;
    const mission::ScoutMission* first = nullptr;
    std::uint64_t first_seq = 0;
    for (std::size_t i = 0; i < scouts.size(); ++i) {
      const auto& a = scouts[i]->agent();
      if (a.mission().done()) continue;
      if (first == nullptr) {
        first = &a.mission();
        first_seq = a.certificate_seq();
        continue;
      }
      out.ticks_with_different_seqs += a.certificate_seq() != first_seq;
      out.ticks_with_different_certificates +=
          !same_discs(a.mission().certificate(), first->certificate());
    }
    for (std::size_t i = 0; i < scouts.size(); ++i) {
      for (std::size_t k = i + 1; k < scouts.size(); ++k) {
        const auto& mi = scouts[i]->agent().mission();
        const auto& mk = scouts[k]->agent().mission();
        const bool clash = !mi.done() && !mk.done() && mi.claim() && mk.claim() &&
                           (*mi.claim() - *mk.claim()).norm() <= spacing;
        out.clash_ticks += clash && clashed[i][k];
        if (clash && clashed[i][k]) out.last_clash_tick = out.ticks;
        clashed[i][k] = clash;
      }
    }
  };
  out.result = h.run(fleet.scout_endpoints(), fleet.rover_endpoints());
  return out;
}

// The run passed its criteria with every scout and rover safe and certified, no contact and no
// false-safe cell.
void expect_every_agent_safe(const FleetRun& r, const scenario::Scenario& s) {
  const json& m = r.result.metrics;
  EXPECT_TRUE(r.result.passed) << r.result.failed_because;
  EXPECT_EQ(m["contacts"], 0);
  EXPECT_EQ(m["false_safe_cells"], 0);
  ASSERT_EQ(m["scouts"].size(), s.scout_count());
  ASSERT_EQ(m["rovers"].size(), s.rover_count());
  for (const char* group : {"scouts", "rovers"}) {
    for (const json& a : m[group]) {
      EXPECT_EQ(a["unsafe_steps"], 0) << a["id"];
      EXPECT_EQ(a["uncertified_steps"], 0) << a["id"];
    }
  }
}

TEST(FleetScenarios, FleetSurveyIsSafeCertifiedAndSharesOneCertificate) {
  for (std::uint64_t seed : {11, 1, 2, 3}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const scenario::Scenario s = scenario::load_scenario(scenario_path("fleet_survey"), seed);
    ASSERT_GE(s.scout_count(), 3u);
    ASSERT_GE(s.rover_count(), 2u);
    const FleetRun r = run_fleet(s);
    const json& m = r.result.metrics;
    expect_every_agent_safe(r, s);
    for (const char* group : {"scouts", "rovers"}) {
      for (const json& a : m[group]) EXPECT_TRUE(a["reached_goal"].get<bool>()) << a["id"];
    }
    EXPECT_GT(r.ticks, 100);
    EXPECT_EQ(r.ticks_with_different_seqs, 0);
    EXPECT_EQ(r.ticks_with_different_certificates, 0);
    EXPECT_EQ(r.clash_ticks, 0);
  }
}

// The lockstep rate bench's fleet (bench_dds LockstepFleet: 8 scouts, 4 rovers, 1500 ticks) in
// process: every agent safe and certified, no contact, one certificate, and subgoal clashes only
// while the first choices settle.
TEST(FleetScenarios, TheEightByFourBenchFleetIsSafeAndSharesOneCertificate) {
  const scenario::Scenario s = scenario::load_scenario(std::string(SAEGT_SOURCE_DIR) +
                                                       "/tests/data/bench/fleet_8x4_lockstep.yaml");
  ASSERT_EQ(s.scout_count(), 8u);
  ASSERT_EQ(s.rover_count(), 4u);
  const FleetRun r = run_fleet(s);
  expect_every_agent_safe(r, s);
  EXPECT_EQ(r.ticks, 1500);
  EXPECT_EQ(r.ticks_with_different_seqs, 0);
  EXPECT_EQ(r.ticks_with_different_certificates, 0);
  // Eight scouts leave one landing site and choose their first subgoals in the same periods: a
  // clash is given up by the later scout the next tick, and its new choice may clash with a
  // third scout's choice of that tick, so the first choices settle through the fleet order, at
  // most a tick per scout (seen: four clash ticks, the last at tick 3). None after that.
  std::cout << "8 x 4 fleet: " << r.clash_ticks << " clash ticks, the last at tick "
            << r.last_clash_tick << "\n";
  EXPECT_LE(r.last_clash_tick, static_cast<long>(s.scout_count()));
}

// Negative control: each scout with its own readings only and blind to the others' claims. The
// same checks now fail: the certificates drift apart and subgoals are chased together.
TEST(FleetScenarios, UnsharedFleetNegativeControlIsCaught) {
  const scenario::Scenario s = scenario::load_scenario(scenario_path("fleet_survey"));
  harness::HarnessOptions ho;
  ho.fleet_unshared = true;
  const FleetRun r = run_fleet(s, ho);
  std::cout << "unshared: " << r.ticks_with_different_certificates << " of " << r.ticks
            << " ticks with different certificates, " << r.clash_ticks << " clash ticks\n";
  EXPECT_GT(r.ticks_with_different_certificates, 0);
  EXPECT_GT(r.clash_ticks, 0);
}

// A one-scout scenario run through the fleet harness is the one-scout mission.
TEST(FleetScenarios, OneScoutIsTheSingleMission) {
  const scenario::Scenario s = scenario::load_scenario(scenario_path("rover_escort"));
  cli::MissionOptions o;
  const cli::MissionResult single = cli::run_mission(s, o);
  const FleetRun fleet = run_fleet(s);
  for (const char* k : {"iterations", "path_length_m", "rover_path_length_m", "rover_time_s",
                        "control_periods", "certified_area_m2"}) {
    EXPECT_EQ(single.metrics[k], fleet.result.metrics[k]) << k;
  }
}

// The safety bench with fleets of three scouts sharing their measurements: as safe as one scout
// on the same random terrains; with a wrong Lipschitz constant the bench catches it, fleet or not.
TEST(SafetyBench, FleetsAreNoLessSafeAndAWrongModelIsCaught) {
  cli::SafetyBenchOptions o;
  o.trials = 6;
  o.seed = 100;
  o.scouts = 3;
  const json ok = cli::run_safety_bench(o);
  EXPECT_EQ(ok["scouts_total"], 18);
  EXPECT_EQ(ok["runs_with_unsafe"], 0);
  EXPECT_EQ(ok["unsafe_steps_total"], 0);
  EXPECT_EQ(ok["false_safe_cells_total"], 0);
  EXPECT_EQ(ok["uncertified_steps_total"], 0);
  EXPECT_EQ(ok["contacts_total"], 0);
  EXPECT_GT(ok["scout_goals_reached"].get<long>(), 0);
  o.lipschitz_scale = 0.25;
  const json bad = cli::run_safety_bench(o);
  EXPECT_GE(bad["runs_with_unsafe"].get<long>(), 2) << bad.dump();
  EXPECT_GT(bad["false_safe_cells_total"].get<long>(), 0);
}

}  // namespace
}  // namespace saegt
