// The `saegt` executable as a process: `replay` and `mission` exit 0 with their outputs; every
// failing run exits 2 with one line on stderr naming what is wrong and writes nothing.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "saegt_test/process.hpp"
#include "saegt_test/temp_dir.hpp"

namespace saegt::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

json load(const fs::path& p) {
  std::ifstream f(p);
  return json::parse(f);
}

fs::path examples_dir() {
  return fs::path(SAEGT_SOURCE_DIR) / "config" / "examples";
}

// --- the executable --------------------------------------------------------------------------

test::CommandResult run_cli(const std::string& args) {
  return test::run_command(test::bin("saegt"), test::split_args(args));
}

TEST(ReplayCli, SuccessWritesTheOutput) {
  const test::TempDir dir("replay_ok");
  const fs::path out = dir / "out.json";
  const test::CommandResult r =
      run_cli("replay " + (examples_dir() / "c5_hand_8x6.json").string() + " -o " + out.string());
  EXPECT_EQ(r.status, 0) << r.err;
  ASSERT_TRUE(fs::exists(out));
  EXPECT_EQ(load(out)["t_final"], 8);
}

TEST(ReplayCli, BadInputExitsTwoWithOneLineAndWritesNothing) {
  const test::TempDir tmp("replay_bad");
  const fs::path dir = tmp.path();
  json c = load(examples_dir() / "c5_hand_8x6.json");
  c["kernel"]["lengthscale"] = -1.0;
  const fs::path bad = dir / "bad.json";
  std::ofstream(bad) << c.dump();
  std::ofstream(dir / "broken.json") << "{\"grid\": ";
  const fs::path out = dir / "out.json";
  const std::string good = (examples_dir() / "c5_hand_8x6.json").string();
  // Every failing run: exit 2, exactly one line on stderr naming what is wrong, no output file
  // created, an existing one left untouched, no temporary left behind.
  auto expect_rejected = [&](const std::string& args, const std::string& names, const char* what) {
    SCOPED_TRACE(what);
    for (const bool existing : {false, true}) {
      fs::remove(out);
      if (existing) std::ofstream(out) << "previous";
      const test::CommandResult r = run_cli(args);
      EXPECT_EQ(r.status, 2) << r.err;
      EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
      EXPECT_EQ(r.err.back(), '\n');
      EXPECT_NE(r.err.find(names), std::string::npos) << r.err;
      if (existing) {
        std::ifstream f(out);
        const std::string kept((std::istreambuf_iterator<char>(f)),
                               std::istreambuf_iterator<char>());
        EXPECT_EQ(kept, "previous");
      } else {
        EXPECT_FALSE(fs::exists(out));
      }
      for (const auto& entry : fs::directory_iterator(dir)) {
        EXPECT_EQ(entry.path().string().find(".tmp."), std::string::npos)
            << "temporary left behind";
      }
    }
  };
  expect_rejected("replay " + bad.string() + " -o " + out.string(),
                  "bad.json: kernel.lengthscale: got -1, expected a finite number > 0 (metres)",
                  "bad value");
  expect_rejected("replay " + (dir / "broken.json").string() + " -o " + out.string(),
                  "malformed JSON", "malformed JSON");
  expect_rejected("replay " + (dir / "missing.json").string() + " -o " + out.string(),
                  "missing.json", "missing file");
  expect_rejected("replay " + good + " -o /nonexistent-dir/out.json", "-o", "unwritable output");
  expect_rejected("replay " + good, "-o", "no output option");
  expect_rejected("frobnicate", "frobnicate", "unknown command");
}

// --- one command, two executables (services/cli/replay_command.hpp) -------------------------

std::string file_text(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

TEST(SaegtFront, ReplaysAsTheToolSetDoesAndHandsItEverythingElse) {
  const test::TempDir dir("front");
  const std::string c = test::source("tests/data/bench/r01_walk_100x100_500.json");
  const auto front = [&](const std::string& args) {
    return test::run_command(test::bin("saegt"), test::split_args(args));
  };
  const auto tools = [&](const std::string& args) {
    return test::run_command(SAEGT_TOOLS, test::split_args(args));
  };
  const test::CommandResult a =
      front("--log-level warn replay " + c + " -o " + (dir / "a.json").string() + " --summary");
  const test::CommandResult b =
      tools("replay " + c + " -o " + (dir / "b.json").string() + " --summary --log-level warn");
  ASSERT_EQ(a.status, 0) << a.err;
  ASSERT_EQ(b.status, 0) << b.err;
  EXPECT_EQ(a.out, b.out);
  EXPECT_EQ(file_text(dir / "a.json"), file_text(dir / "b.json"));
  // The same answers, whichever executable gives them.
  for (const char* args : {"--help", "replay --help", "mission --help", "--version", "frobnicate",
                           "replay", "--log-level loud replay x -o y", "security check"}) {
    SCOPED_TRACE(args);
    const test::CommandResult f = front(args), t = tools(args);
    EXPECT_EQ(f.status, t.status);
    EXPECT_EQ(f.out, t.out);
    EXPECT_EQ(f.err, t.err);
  }
  EXPECT_EQ(front("frobnicate").status, 2);
  EXPECT_NE(front("--help").out.find("launch"), std::string::npos);
}

TEST(SaegtFront, LoadsNoneOfTheHeavyLibraries) {
  const auto needed = [](const std::string& exe) {
    const test::CommandResult r = test::run_command("/usr/bin/readelf", {"-d", exe});
    EXPECT_EQ(r.status, 0) << r.err;
    return r.out;
  };
  const std::string front = needed(test::bin("saegt")), tools = needed(SAEGT_TOOLS);
  for (const char* lib :
       {"libfastrtps", "libompl", "libcairo", "libcrypto", "libgmp", "libyaml-cpp", "libpng"}) {
    SCOPED_TRACE(lib);
    EXPECT_EQ(front.find(lib), std::string::npos);
    EXPECT_NE(tools.find(lib), std::string::npos);  // the control: the check sees them
  }
}

TEST(SaegtFront, WithoutTheToolSetSaysSoAndExitsThree) {
  const test::TempDir dir("front_alone");
  fs::create_directories(dir / "bin");
  fs::copy_file(test::bin("saegt"), dir / "bin" / "saegt");
  const std::string alone = (dir / "bin" / "saegt").string();
  const test::CommandResult r = test::run_command(alone, {"mission", "--help"});
  EXPECT_EQ(r.status, 3);
  EXPECT_NE(r.err.find("saegt: internal error: cannot run the saegt tools"), std::string::npos)
      << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  // Replay needs nothing else.
  const test::CommandResult ok =
      test::run_command(alone, {"replay", (examples_dir() / "c5_hand_8x6.json").string(), "-o",
                                (dir / "out.json").string()});
  EXPECT_EQ(ok.status, 0) << ok.err;
}

// --- saegt mission ------------------------------------------------------------------------

int run(const std::string& args, std::string& err) {
  const test::CommandResult r = test::run_command(test::bin("saegt"), test::split_args(args));
  err = r.err;
  return r.status;
}

std::string scenario_path(const std::string& name) {
  return test::source("config/scenarios/" + name + ".yaml");
}

// A fleet's summary names every member with its outcome and safety counts.
TEST(MissionCli, FleetSummaryNamesEveryAgent) {
  const test::TempDir tmp("mission_cli_fleet");
  const auto r = run_cli("mission --quiet --scenario " + scenario_path("fleet_survey") + " --out " +
                         (tmp / "out").string());
  EXPECT_EQ(r.status, 0) << r.err;
  for (const char* id : {"scout scout_north: reached_goal", "scout scout_centre: reached_goal",
                         "scout scout_south: reached_goal", "rover rover_north: reached its goal",
                         "rover rover_south: reached its goal"}) {
    EXPECT_NE(r.out.find(id), std::string::npos) << id << " in\n" << r.out;
  }
  EXPECT_NE(r.out.find("0 unsafe, 0 uncertified steps"), std::string::npos) << r.out;
}

TEST(MissionCli, ExitCodesAndBadScenarios) {
  std::string err;
  const test::TempDir tmp("mission_cli");
  const fs::path ok_dir = tmp / "ok";
  EXPECT_EQ(
      run("mission --quiet --scenario " + scenario_path("default") + " --out " + ok_dir.string(),
          err),
      0)
      << err;
  EXPECT_TRUE(fs::exists(ok_dir / "metrics.json"));

  const fs::path dir = tmp / "bad";
  fs::create_directories(dir);
  std::ifstream in(scenario_path("default"));
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto write_variant = [&](const std::string& from, const std::string& to) {
    std::string t = text;
    const auto pos = t.find(from);
    EXPECT_NE(pos, std::string::npos) << from;
    t.replace(pos, from.size(), to);
    const fs::path p = dir / "variant.yaml";
    std::ofstream(p) << t;
    return p.string();
  };
  const fs::path out = dir / "out";
  struct Case {
    std::string from, to, key;
  };
  const Case cases[] = {
      {"beta: 9", "beta: -1", "saegt.beta"},
      {"beta: 9", "beta: many", "saegt.beta"},
      {"n_frontier: 10", "n_frontiers: 10", "saegt.n_frontiers"},
      {"speed: 0.5", "speed: 0", "scout.speed"},
      {"goal: [13.5, 6.0]", "goal: [99.0, 6.0]", "goal"},
      {"resolution: 0.25", "resolution: -1", "grid.resolution"},
      {"mode: subgoal", "mode: sometimes", "sensor.mode"},
      {"type: features", "type: fractal", "terrain.type"},
      {"width: 1.1", "width: 0", "terrain.ridges[0].width"},
      {"width: 1.2}", "width: -1}", "terrain.bumps[0].width"},
      {"max_iterations: 400", "max_iterations: 2.5", "mission.max_iterations"},
      // Values that used to run (and fail) instead of being refused, and duplicate keys that
      // used to be ignored silently (yaml-cpp keeps the first).
      {"n_frontier: 10", "n_frontier: 0", "saegt.n_frontier"},
      {"beta: 9", "beta: 9\n  beta: 4", "saegt.beta"},
      {"name: default", "name: default\nseed: 3\nseed: 4", "seed"},
  };
  for (const Case& c : cases) {
    const std::string path = write_variant(c.from, c.to);
    EXPECT_EQ(run("mission --quiet --scenario " + path + " --out " + out.string(), err), 2)
        << c.key;
    EXPECT_NE(err.find(c.key + ": got "), std::string::npos) << err;
    EXPECT_NE(err.find("expected"), std::string::npos) << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
    EXPECT_FALSE(fs::exists(out)) << "nothing is written for bad input";
  }
  EXPECT_EQ(run("mission --scenario /nonexistent.yaml --out " + out.string(), err), 2);
  EXPECT_EQ(run("mission --scenario " + scenario_path("default"), err), 2);  // --out missing
  // A run that fails its pass criteria exits 1.
  const std::string failing = write_variant("max_iterations: 400", "max_iterations: 3");
  EXPECT_EQ(run("mission --quiet --scenario " + failing + " --out " + out.string(), err), 1) << err;
  EXPECT_EQ(run("bench safety --trials 0", err), 2);

  // The rover section: each bad key is named, for `saegt mission` and `saegt launch` alike.
  std::ifstream rin(scenario_path("rover_escort"));
  const std::string rtext((std::istreambuf_iterator<char>(rin)), std::istreambuf_iterator<char>());
  const Case rover_cases[] = {
      {"planner: exact", "planner: dubins", "rover.planner"},
      {"  radius: 0.2", "  radius: 0.2\n  agent_margin: -1", "rover.agent_margin"},
      {"body_radius: 0.2}", "body_radius: 0.2, agent_margin: 9}", "scout.agent_margin"},
      {"body_radius: 0.2}", "body_radius: -1}", "scout.body_radius"},
      {"mission: {", "mission: {diffeo_smoothing: -1, ", "mission.diffeo_smoothing"},
      {"mission: {", "mission: {diffeo_window: nan, ", "mission.diffeo_window"},
      {"mission: {", "mission: {diffeo: {collar: 0}, ", "mission.diffeo.collar"},
      {"mission: {", "mission: {diffeo: {colar: 1}, ", "mission.diffeo.colar"},
      {"mission: {", "mission: {straight_legs: 3, ", "mission.straight_legs"},
      {"  radius: 0.2", "  radius: 0.2\n  lookahead: 0", "rover.lookahead"},
      {"  radius: 0.2", "  radius: -0.2", "rover.radius"},
      {"  radius: 0.2", "  radius: 0.2\n  plan_time: 90", "rover.plan_time"},
      {"  radius: 0.2", "  radius: 0.2\n  plan_iterations: -3", "rover.plan_iterations"},
      {"speed: 0.4", "speed: fast", "rover.speed"},
      {"goal: [13.5, 6.0]\n  radius", "goal: [99.0, 6.0]\n  radius", "rover.goal"},
      {"stale_after: 10", "stale_afterwards: 10", "rover.stale_afterwards"},
  };
  const fs::path rover_out = dir / "rover_out";
  for (const Case& c : rover_cases) {
    std::string t = rtext;
    const auto pos = t.find(c.from);
    ASSERT_NE(pos, std::string::npos) << c.from;
    t.replace(pos, c.from.size(), c.to);
    const fs::path p = dir / "rover_variant.yaml";
    std::ofstream(p) << t;
    for (const char* cmd : {"mission", "launch"}) {
      EXPECT_EQ(run(std::string(cmd) + " --quiet --scenario " + p.string() + " --out " +
                        rover_out.string(),
                    err),
                2)
          << c.key << " " << cmd;
      EXPECT_NE(err.find(c.key + ": got "), std::string::npos) << err;
      EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
      EXPECT_FALSE(fs::exists(rover_out)) << "nothing is written or started for bad input";
    }
  }
}

}  // namespace
}  // namespace saegt::cli
