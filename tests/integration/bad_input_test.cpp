// The bad-input corpus: malformed scenarios, replay cases and DDS profiles. Every one is refused
// with exit status 2 and one line that names the file and the key (where there is one), and
// nothing is created at --out. The time of each refusal is printed (the slowest at the end);
// timing targets belong in benchmarks, so it is not asserted.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "saegt_test/process.hpp"
#include "saegt_test/temp_dir.hpp"

namespace saegt::test {
namespace {

namespace fs = std::filesystem;

std::string read(const std::string& path) {
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// `text` with its first `from` replaced by `to` (`from` must occur).
std::string edit(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

std::string repeat(const std::string& s, int n) {
  std::string out;
  for (int i = 0; i < n; ++i) out += s;
  return out;
}

struct Mutation {
  std::string from, to;  ///< the first occurrence of `from` in default.yaml becomes `to`
  std::string key;       ///< what the error line must name ("" : the file alone)
};

// 64 mutations of the default scenario.
const std::vector<Mutation>& mutations() {
  static const std::vector<Mutation> m = {
      // Types.
      {"seed: 7", "seed: seven", "seed"},
      {"seed: 7", "seed: [7]", "seed"},
      {"seed: 7", "seed: 7.5", "seed"},
      {"seed: 7", "seed: -1", "seed"},
      {"name: default", "name: [a, b]", "name"},
      {"nx: 60", "nx: sixty", "grid.nx"},
      {"nx: 60", "nx: 60.5", "grid.nx"},
      {"resolution: 0.25", "resolution: {a: 1}", "grid.resolution"},
      {"origin: [0.0, 0.0]", "origin: [0.0]", "grid.origin"},
      {"origin: [0.0, 0.0]", "origin: 0", "grid.origin"},
      {"base: 1500", "base: high", "terrain.base"},
      {"start: [1.5, 5.0]", "start: [1.5, five]", "scout.start"},
      {"speed: 0.5", "speed: [0.5]", "scout.speed"},
      {"goal: [13.5, 6.0]", "goal: here", "goal"},
      {"beta: 9", "beta: nine", "saegt.beta"},
      {"L: auto", "L: manual", "saegt.L"},
      {"safe_update: one_hop", "safe_update: two_hops", "saegt.safe_update"},
      {"reached_goal: true", "reached_goal: maybe", "pass.reached_goal"},
      {"mode: subgoal", "mode: [subgoal]", "sensor.mode"},
      {"type: features", "type: 3", "terrain.type"},
      // Ranges.
      {"nx: 60", "nx: 0", "grid.nx"},
      {"nx: 60", "nx: -60", "grid.nx"},
      {"ny: 40", "ny: 3000000000", "grid.ny"},
      {"nx: 60, ny: 40", "nx: 100000, ny: 100000", "grid"},
      {"resolution: 0.25", "resolution: 0", "grid.resolution"},
      {"speed: 0.5", "speed: -0.5", "scout.speed"},
      {"radius: 0.4", "radius: -0.4", "initial_safe.radius"},
      {"beta: 9", "beta: 0", "saegt.beta"},
      {"lipschitz_margin: 1.1", "lipschitz_margin: 0.5", "saegt.lipschitz_margin"},
      {"n_frontier: 10", "n_frontier: 0", "saegt.n_frontier"},
      {"n_frontier: 10", "n_frontier: -3", "saegt.n_frontier"},
      {"sigma_f: 400", "sigma_f: 0", "saegt.kernel.sigma_f"},
      {"lengthscale: 1.0", "lengthscale: -1", "saegt.kernel.lengthscale"},
      {"noise: 15", "noise: -1", "sensor.noise"},
      {"max_iterations: 400", "max_iterations: 0", "mission.max_iterations"},
      {"control_dt: 0.1", "control_dt: 0", "mission.control_dt"},
      {"goal_tolerance: 0.05", "goal_tolerance: -1", "mission.goal_tolerance"},
      {"goal: [13.5, 6.0]", "goal: [13.5, 60.0]", "goal"},
      {"start: [1.5, 5.0]", "start: [-1.5, 5.0]", "scout.start"},
      {"width: 1.1", "width: 0", "terrain.ridges[0].width"},
      // NaN and infinities.
      {"beta: 9", "beta: .nan", "saegt.beta"},
      {"h: 1000", "h: .inf", "saegt.h"},
      {"base: 1500", "base: -.inf", "terrain.base"},
      {"resolution: 0.25", "resolution: .nan", "grid.resolution"},
      {"amplitude: -700", "amplitude: .nan", "terrain.bumps[0].amplitude"},
      // Unknown keys.
      {"seed: 7", "seed: 7\nseeds: 8", "seeds"},
      {"beta: 9", "beta: 9\n  betta: 9", "saegt.betta"},
      {"noise: 15", "noise: 15, colour: red", "sensor.colour"},
      {"max_iterations: 400", "max_iterations: 400, max_time: 3", "mission.max_time"},
      {"reached_goal: true", "reached_goal: true, happy: true", "pass.happy"},
      {"type: features", "type: features\n  roughness: 3", "terrain.roughness"},
      // Duplicate keys.
      {"seed: 7", "seed: 7\nseed: 8", "seed"},
      {"beta: 9", "beta: 9\n  beta: 4", "saegt.beta"},
      {"pass: {", "pass: {reached_goal: false}\npass: {", "pass"},
      {"nx: 60, ny: 40", "nx: 60, nx: 61, ny: 40", "grid.nx"},
      // Missing keys.
      {"seed: 7\n", "", "seed"},
      {"name: default\n", "", "name"},
      {"nx: 60, ", "", "grid.nx"},
      {"  h: 1000\n", "", "saegt.h"},
      {"  beta: 9\n", "", "saegt.beta"},
      // Structure.
      {"grid: {nx: 60, ny: 40, resolution: 0.25, origin: [0.0, 0.0]}", "grid: [60, 40]", "grid"},
      {"saegt:\n", "saegt: 3\nunused:\n", "saegt"},
      {"terrain:\n", "terrain: [[[[[[[[[[[[[[[[1]]]]]]]]]]]]]]]]\nunused:\n", "terrain"},
      {"name: default", "name: {a: {b: {c: {d: {e: {f: {g: {h: 1}}}}}}}}", "name"},
  };
  return m;
}

class Corpus : public ::testing::Test {
 protected:
  Corpus() : dir_(::testing::UnitTest::GetInstance()->current_test_info()->name()) {}
  // Runs `saegt args...` against `file`; checks exit 2, one line naming file and key, no --out.
  void expect_refused(const std::vector<std::string>& args, const std::string& file,
                      const std::string& key, const std::string& out) {
    const auto t0 = std::chrono::steady_clock::now();
    const CommandResult r = run_command(bin("saegt"), args);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    slowest_ = std::max(slowest_, ms);
    ++cases_;
    EXPECT_EQ(r.status, 2) << file << " (" << key << "): " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find(fs::path(file).filename().string()), std::string::npos)
        << "the line names the file: " << r.err;
    if (!key.empty()) {
      EXPECT_NE(r.err.find(key), std::string::npos) << key << ": " << r.err;
    }
    EXPECT_FALSE(fs::exists(out)) << "nothing is created at --out for " << file;
    fs::remove_all(out);  // one failure must not hide the next case
  }
  ~Corpus() override { std::cout << cases_ << " refusals, the slowest in " << slowest_ << " ms\n"; }
  TempDir dir_;
  int cases_ = 0;
  double slowest_ = 0.0;
};

TEST_F(Corpus, MalformedScenariosAreRefusedWithOneLine) {
  const std::string text = read(source("config/scenarios/default.yaml"));
  const std::string out = (dir_ / "out").string();
  int n = 0;
  for (const Mutation& m : mutations()) {
    std::string t = text;
    const auto pos = t.find(m.from);
    ASSERT_NE(pos, std::string::npos) << m.from;
    t.replace(pos, m.from.size(), m.to);
    const std::string file = (dir_ / ("bad_" + std::to_string(++n) + ".yaml")).string();
    std::ofstream(file) << t;
    expect_refused({"mission", "--quiet", "--scenario", file, "--out", out}, file, m.key, out);
  }
  // Files that are not scenarios at all.
  const std::vector<std::pair<std::string, std::string>> files = {
      {"empty.yaml", ""},
      {"comment.yaml", "# nothing here\n"},
      {"scalar.yaml", "42\n"},
      {"list.yaml", "- a\n- b\n"},
      {"garbage.yaml", std::string("\x89PNG\r\n\x1a\n\0\0\0\rIHDR\xff\xfe", 18)},
      {"tabs.yaml", "name:\tdefault\n\tseed: 7\n"},
      {"unclosed.yaml", "grid: {nx: 60, ny: 40\n"},
      {"anchors.yaml", "a: &x [*x]\n"},
  };
  for (const auto& [name, body] : files) {
    const std::string file = (dir_ / name).string();
    std::ofstream(file, std::ios::binary) << body;
    expect_refused({"mission", "--quiet", "--scenario", file, "--out", out}, file, "", out);
  }
  const std::string unreadable = (dir_ / "unreadable.yaml").string();
  std::ofstream(unreadable) << text;
  fs::permissions(unreadable, fs::perms::none);
  if (::geteuid() != 0) {  // root reads anything
    expect_refused({"mission", "--quiet", "--scenario", unreadable, "--out", out}, unreadable, "",
                   out);
  }
  const std::string directory = (dir_ / "a_directory.yaml").string();
  fs::create_directories(directory);
  expect_refused({"mission", "--quiet", "--scenario", directory, "--out", out}, directory, "", out);
  EXPECT_GE(cases_, 60);
}

// Malformed replay cases (`saegt replay`), mutations of a small valid case: exit 2, one line
// naming the case file and the JSON path, no output file.
// Fleet scenarios (docs/fleets.md): mutations of fleet_survey.yaml, each refused with the key.
TEST_F(Corpus, MalformedFleetScenariosAreRefusedWithOneLine) {
  const std::string text = read(source("config/scenarios/fleet_survey.yaml"));
  const std::string out = (dir_ / "out").string();
  const std::vector<Mutation> cases = {
      {"id: scout_centre", "id: scout_north", "scouts[1].id"},
      {"id: scout_centre", "id: \"has space\"", "scouts[1].id"},
      {"id: rover_south", "id: scout_south", "rovers[1].id"},
      {"- {id: scout_centre, ", "- {", "scouts[1].id"},
      {"start: [2.0, 6.0]", "start: [200.0, 6.0]", "scouts[1].start"},
      {"goal: [16.0, 6.0]", "goal: [16.0]", "scouts[1].goal"},
      {"waypoints: [[17.0, 9.5]]", "waypoints: [[170.0, 9.5]]", "scouts[0].waypoints[0]"},
      {"waypoints: [[17.0, 9.5]]", "waypoints: 3", "scouts[0].waypoints"},
      {"body_radius: 0.2, goal", "body_radius: -0.2, goal", "scouts[1].body_radius"},
      {"speed: 0.5, body_radius: 0.2, goal", "speed: 0, body_radius: 0.2, goal", "scouts[1].speed"},
      {"heading: 0.0, goal: [17.0, 2.5]", "heading: 0.0, goal: [170.0, 2.5]", "rovers[1].goal"},
      {"speed: 0.4, turn_rate: 1.0, stale_after: 10}\n  - {id: rover_south",
       "speed: -0.4, turn_rate: 1.0, stale_after: 10}\n  - {id: rover_south", "rovers[0].speed"},
      {"scouts:", "scout: {start: [2.0, 5.0], speed: 0.5}\nscouts:", "scout"},
      {"rovers:", "rover: {start: [1.0, 1.0]}\nrovers:", "rover"},
      {"fleet: {subgoal_spacing: 2}", "fleet: {subgoal_spacing: -2}", "fleet.subgoal_spacing"},
      {"fleet: {subgoal_spacing: 2}", "fleet: {spacing: 2}", "fleet.spacing"},
      {"margin: 0.05, speed: 0.4, turn_rate: 1.0, stale_after: 10}\n  - {id: rover_south",
       "margin: 0.05, speed: 0.4, turn_rate: 1.0, stale_after: 10, colour: red}\n"
       "  - {id: rover_south",
       "rovers[0].colour"},
  };
  for (const Mutation& m : cases) {
    std::string t = text;
    const auto pos = t.find(m.from);
    ASSERT_NE(pos, std::string::npos) << m.from;
    t.replace(pos, m.from.size(), m.to);
    const std::string file = (dir_ / "fleet_mutated.yaml").string();
    std::ofstream(file) << t;
    SCOPED_TRACE(m.to);
    expect_refused({"mission", "--quiet", "--scenario", file, "--out", out}, file, m.key, out);
  }
}

TEST_F(Corpus, MalformedReplayCasesAreRefusedWithOneLine) {
  const std::string text = read(source("tests/fuzz/corpus/replay/small_goal.json"));
  const std::string out = (dir_ / "out.json").string();
  const std::vector<Mutation> cases = {
      {"\"nx\": 6", "\"nx\": 0", "grid.nx"},
      {"\"nx\": 6", "\"nx\": -6", "grid.nx"},
      {"\"nx\": 6", "\"nx\": 6.5", "grid.nx"},
      {"\"nx\": 6", "\"nx\": \"6\"", "grid.nx"},
      {"\"ny\": 5", "\"ny\": 2000000000", "grid"},
      {"\"resolution\": 0.5", "\"resolution\": 0", "grid.resolution"},
      {"\"resolution\": 0.5", "\"resolution\": \"nan\"", "grid.resolution"},
      {"\"origin\": [0.0, 0.0]", "\"origin\": [0.0]", "grid.origin"},
      {"\"nx\": 6,", "\"nx\": 6, \"nz\": 2,", "grid.nz"},
      {"\"sigma_f\": 1.0", "\"sigma_f\": -1.0", "kernel.sigma_f"},
      {"\"lengthscale\": 1.0", "\"lengthscale\": \"inf\"", "kernel.lengthscale"},
      {"\"sigma_noise\": 0.1", "\"sigma_noise\": -0.1", "kernel.sigma_noise"},
      {"\"sigma_f\": 1.0,", "", "kernel.sigma_f"},
      {"\"prior_mean\": 0.4", "\"prior_mean\": 0.4, \"nu\": 2.5", "kernel.nu"},
      {"\"beta\": 2.0", "\"beta\": -2.0", "beta"},
      {"\"beta\": 2.0", "\"beta\": [2.0]", "beta"},
      {"\"L\": 0.5", "\"L\": \"inf\"", "L"},
      {"\"L\": 0.5", "\"L\": -0.5", "L"},
      {"\"h\": 0.3", "\"h\": \"nan\"", "h"},
      {"\"n_frontier\": 2", "\"n_frontier\": -1", "n_frontier"},
      {"\"goal\": [2.6, 2.1]", "\"goal\": [2.6]", "goal"},
      {"\"goal\": [2.6, 2.1]", "\"goal\": \"here\"", "goal"},
      {"\"initial_safe\": [[0.25, 0.25], 1, 6]", "\"initial_safe\": []", "initial_safe"},
      {"\"initial_safe\": [[0.25, 0.25], 1, 6]", "\"initial_safe\": [1000]", "initial_safe"},
      {"\"initial_safe\": [[0.25, 0.25], 1, 6]", "\"initial_safe\": [[9.0, 9.0]]", "initial_safe"},
      {"[0.3, 0.2, 0.9]", "[0.3, 0.2]", "measurements"},
      {"[0.3, 0.2, 0.9]", "[0.3, 0.2, \"high\"]", "measurements"},
      {"[0.3, 0.2, 0.9]", "[30.0, 0.2, 0.9]", "measurements"},
      {"\"record_steps\": true", "\"record_steps\": 1", "options.record_steps"},
      {"\"record_steps\": true", "\"record_steps\": true, \"fast\": true", "options.fast"},
  };
  int n = 0;
  for (const Mutation& m : cases) {
    std::string t = text;
    const auto pos = t.find(m.from);
    ASSERT_NE(pos, std::string::npos) << m.from;
    t.replace(pos, m.from.size(), m.to);
    const std::string file = (dir_ / ("case_" + std::to_string(++n) + ".json")).string();
    std::ofstream(file) << t;
    expect_refused({"replay", file, "-o", out}, file, m.key, out);
  }
  const std::vector<std::pair<std::string, std::string>> files = {
      {"empty.json", ""},
      {"array.json", "[1, 2]\n"},
      {"cut.json", "{\"grid\": {\"nx\": 6"},
      {"garbage.json", std::string("\x00\xff\xfe{", 4)},
      {"number.json", "42\n"},
      // Found by fuzz_replay: a number too large for a double was an internal error (exit 1).
      {"overflow.json", "{\"grid\": 111e111111110}"},
  };
  for (const auto& [name, body] : files) {
    const std::string file = (dir_ / name).string();
    std::ofstream(file, std::ios::binary) << body;
    expect_refused({"replay", file, "-o", out}, file, "", out);
  }
  EXPECT_GE(cases_, 35);
}

// Malformed DDS profiles (SAEGT_DDS_PROFILE): exit 2 and one line naming the variable and the
// file, before any participant exists.
TEST_F(Corpus, MalformedDdsProfilesAreRefusedWithOneLine) {
  const std::string good = read(source("deploy/dds/loopback.xml"));
  const std::vector<std::pair<std::string, std::string>> profiles = {
      {"empty.xml", ""},
      {"text.xml", "not xml at all"},
      {"unclosed.xml", good.substr(0, good.size() / 2)},
      {"mismatched.xml", "<dds><profiles></dds>"},
      {"foreign.xml", "<?xml version=\"1.0\"?><html><body/></html>"},
      {"binary.xml", std::string("\0\x01\x02<dds>\xff", 9)},
      // Well-formed, but Fast DDS's parser refuses it (it used to print its own log on stdout
      // and exit 1).
      {"bad_number.xml",
       edit(good, "<leaseDuration><sec>20</sec>", "<leaseDuration><sec>soon</sec>")},
      {"bad_enum.xml", edit(good, "<kind>RELIABLE</kind>", "<kind>MOSTLY</kind>")},
      {"unknown_element.xml",
       edit(good, "<useBuiltinTransports>", "<frobnicate/><useBuiltinTransports>")},
      {"huge_number.xml", edit(good, "<leaseDuration><sec>20</sec>",
                               "<leaseDuration><sec>99999999999999999999</sec>")},
      {"negative_depth.xml", edit(good, "<depth>8</depth>", "<depth>-8</depth>")},
      {"empty_profiles.xml", "<dds><profiles/></dds>"},
      // Parsed, but a profile a participant needs is missing (a writer was refused only once
      // it was created, mid-mission).
      {"no_participant.xml",
       edit(good, "profile_name=\"saegt_participant\"", "profile_name=\"other\"")},
      {"no_writer.xml",
       edit(good, "profile_name=\"certificate_writer\"", "profile_name=\"other_writer\"")},
      {"no_reader.xml",
       edit(good, "profile_name=\"record_reader\"", "profile_name=\"other_reader\"")},
      {"deep.xml", "<dds><profiles>" + repeat("<a>", 100000) + "</profiles></dds>"},
  };
  std::vector<std::pair<std::string, std::string>> files = profiles;
  files.push_back({"missing.xml", ""});
  files.push_back({"directory.xml", ""});
  fs::create_directories(dir_ / "directory.xml");
  for (const auto& [name, body] : files) {
    const std::string file = (dir_ / name).string();
    if (name != "missing.xml" && name != "directory.xml") {
      std::ofstream(file, std::ios::binary) << body;
    }
    const auto t0 = std::chrono::steady_clock::now();
    const CommandResult r =
        run_command("/usr/bin/env", {"SAEGT_DDS_PROFILE=" + file, "SAEGT_DDS_DOMAIN=63",
                                     bin("saegt-gs"), "list", "--insecure", "--wait", "0.2"});
    slowest_ = std::max(
        slowest_,
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    ++cases_;
    EXPECT_EQ(r.status, 2) << name << ": " << r.out << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find("SAEGT_DDS_PROFILE"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(name), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << "nothing printed on stdout: " << r.out;
  }
  // `saegt launch` refuses them before it starts anything: nothing at --out.
  for (const char* name : {"bad_enum.xml", "no_writer.xml", "missing.xml"}) {
    const std::string file = (dir_ / name).string(), out = (dir_ / "launch_out").string();
    expect_refused({"launch", "--scenario", source("config/scenarios/default.yaml"), "--insecure",
                    "--profile", file, "--out", out},
                   file, "--profile", out);
  }
  EXPECT_GE(cases_, 20);
}

}  // namespace
}  // namespace saegt::test
