// The `saegt replay` contract: outputs against reference outputs, and every bad-input class of
// the spec (exit 2, one line naming the JSON path, the value and the expectation, nothing written).
#include "replay.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>

#include "expected_compare.hpp"
#include "json_input.hpp"
#include "saegt/core/error.hpp"
#include "test_util.hpp"

namespace saegt::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

json load(const fs::path& p) {
  return parse_json_text(read_file(p.string()), p.string());
}

fs::path examples_dir() {
  return fs::path(SAEGT_SOURCE_DIR) / "config" / "examples";
}
fs::path data_dir() {
  return fs::path(test::data_dir());
}

// --- outputs against reference outputs -------------------------------------------------------

void expect_matches_reference(const fs::path& case_path, const fs::path& expected_path) {
  SCOPED_TRACE(case_path.string());
  const json c = load(case_path);
  const json expected = load(expected_path);
  const json out = run_replay(parse_replay_case(c));
  const auto bad = test::compare_with_expected(c, expected, out);
  EXPECT_TRUE(bad.empty()) << bad.size() << " mismatches, first: " << bad.front();
  EXPECT_EQ(out["n_measurements"], expected["n_measurements"]);
  EXPECT_EQ(out["t_final"], expected["t_final"]);
  ASSERT_EQ(out["history"].size(), expected["history"].size());
  for (std::size_t t = 0; t < out["history"].size(); ++t) {
    EXPECT_EQ(out["history"][t]["n_safe"], expected["history"][t]["n_safe"]) << t;
    EXPECT_EQ(out["history"][t]["n_frontier"], expected["history"][t]["n_frontier"]) << t;
    EXPECT_EQ(out["history"][t]["n_empty_intersections"],
              expected["history"][t]["n_empty_intersections"]);
  }
  if (expected.contains("steps")) {
    ASSERT_TRUE(out.contains("steps"));
    for (std::size_t t = 0; t < out["steps"].size(); ++t) {
      EXPECT_EQ(out["steps"][t]["safe_indices"], expected["steps"][t]["safe_indices"]) << t;
      EXPECT_EQ(out["steps"][t]["frontier_indices"], expected["steps"][t]["frontier_indices"]);
    }
  }
}

TEST(Replay, SharedExamplesMatchTheirExpectedOutputs) {
  for (const char* name : {"c1_goal_20x20", "c5_hand_8x6"}) {
    expect_matches_reference(examples_dir() / (std::string(name) + ".json"),
                             data_dir() / (std::string(name) + ".expected.json"));
  }
}

// The speed benchmark's case (100x100 cells, 500 measurements; bench_replay, numpy_replay.py):
// fast and exact at once.
TEST(Replay, BenchCaseMatchesTheOracle) {
  expect_matches_reference(data_dir() / "bench" / "r01_walk_100x100_500.json",
                           data_dir() / "bench" / "r01_walk_100x100_500.expected.json");
}

// `saegt replay` writes the document with dump_replay (the per-cell arrays straight from the
// vectors): parsed back it is the document to_json builds, non-finite values included.
TEST(Replay, DumpedTextIsTheDocument) {
  int nonfinite = 0, count = 0;
  const auto check = [&](const json& c) {
    const ReplayResult r = compute_replay(parse_replay_case(c));
    const json doc = to_json(r);
    EXPECT_EQ(json::parse(dump_replay(r)), doc);
    for (const char* key : {"lower", "upper"}) {
      for (const auto& v : doc[key]) nonfinite += v.is_string();
    }
    ++count;
  };
  for (const auto& entry : fs::directory_iterator(data_dir() / "oracle")) {
    const std::string name = entry.path().filename().string();
    if (name.find(".expected.json") != std::string::npos) continue;
    SCOPED_TRACE(name);
    json c = load(entry.path());
    check(c);
    c["measurements"] = json::array();  // no measurement: l = -inf, u = inf outside S_0
    check(c);
  }
  EXPECT_GE(count, 40);
  EXPECT_GT(nonfinite, 0);  // "inf" and "-inf" are written too
}

TEST(Replay, OracleCasesMatch) {
  const fs::path dir = data_dir() / "oracle";
  int count = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (name.size() < 14 || name.find(".expected.json") != std::string::npos) continue;
    const fs::path expected = dir / (entry.path().stem().string() + ".expected.json");
    ASSERT_TRUE(fs::exists(expected)) << expected;
    expect_matches_reference(entry.path(), expected);
    ++count;
  }
  EXPECT_GE(count, 20);
}

TEST(Replay, OutputHasTheSpecifiedShape) {
  const json out = run_replay(parse_replay_case(load(examples_dir() / "c5_hand_8x6.json")));
  for (const char* key :
       {"nx", "ny", "n_cells", "n_measurements", "t_final", "mu", "sigma", "lower", "upper", "safe",
        "frontier", "g", "safe_indices", "frontier_indices", "subgoal", "history", "steps"}) {
    EXPECT_TRUE(out.contains(key)) << key;
  }
  EXPECT_EQ(out["n_cells"], 48);
  EXPECT_EQ(out["t_final"], 8);
  for (const char* key : {"index", "ix", "iy", "x", "y", "width", "dist_to_goal"}) {
    EXPECT_TRUE(out["subgoal"].contains(key)) << key;
  }
  // Before any measurement the upper bounds are infinite and written as "inf".
  json c = load(examples_dir() / "c5_hand_8x6.json");
  c["measurements"] = json::array();
  const json empty = run_replay(parse_replay_case(c));
  EXPECT_EQ(empty["upper"][0], "inf");
  EXPECT_EQ(empty["lower"][47], "-inf");
  EXPECT_EQ(empty["t_final"], 1);
}

TEST(Replay, GoalFreeAndOptions) {
  json c = load(examples_dir() / "c1_goal_20x20.json");
  c["goal"] = nullptr;
  c["options"] = {{"safe_update", "closure"}, {"beta_convention", "linear"}};
  const json out = run_replay(parse_replay_case(c));
  EXPECT_TRUE(out["subgoal"]["dist_to_goal"].is_null());
  c.erase("goal");  // a missing goal is goal-free too
  EXPECT_EQ(run_replay(parse_replay_case(c))["subgoal"], out["subgoal"]);
}

// --- bad input -----------------------------------------------------------------------------

// Applies `mutate` to the c5 example and expects a ConfigError whose message starts with `key`.
void expect_error(const std::function<void(json&)>& mutate, const std::string& key,
                  const std::string& fragment = "") {
  json c = load(examples_dir() / "c5_hand_8x6.json");
  mutate(c);
  try {
    const ReplayCase rc = parse_replay_case(c);
    run_replay(rc);
    ADD_FAILURE() << "no error for " << key;
  } catch (const core::ConfigError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind(key + ": ", 0), 0u) << what;
    EXPECT_NE(what.find("expected"), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    EXPECT_TRUE(fragment.empty() || what.find(fragment) != std::string::npos) << what;
  }
}

TEST(ReplayBadInput, MissingRequiredKeys) {
  for (const char* key : {"grid", "kernel", "beta", "L", "h", "n_frontier", "initial_safe"}) {
    expect_error([&](json& c) { c.erase(key); }, key, "missing");
  }
  expect_error([](json& c) { c["grid"].erase("nx"); }, "grid.nx", "missing");
  expect_error([](json& c) { c["grid"].erase("resolution"); }, "grid.resolution", "missing");
  expect_error([](json& c) { c["kernel"].erase("sigma_f"); }, "kernel.sigma_f", "missing");
  expect_error([](json& c) { c["kernel"].erase("lengthscale"); }, "kernel.lengthscale");
  expect_error([](json& c) { c["kernel"].erase("sigma_noise"); }, "kernel.sigma_noise");
}

TEST(ReplayBadInput, WrongTypes) {
  expect_error([](json& c) { c["grid"]["nx"] = "8"; }, "grid.nx", "\"8\"");
  expect_error([](json& c) { c["grid"]["nx"] = 8.5; }, "grid.nx", "an integer");
  expect_error([](json& c) { c["grid"] = 3; }, "grid", "an object");
  expect_error([](json& c) { c["beta"] = "four"; }, "beta", "a finite number");
  expect_error([](json& c) { c["grid"]["origin"] = {1.0}; }, "grid.origin", "2 elements");
  expect_error([](json& c) { c["goal"] = {1.0, 2.0, 3.0}; }, "goal", "null or [x, y]");
  expect_error([](json& c) { c["measurements"] = 5; }, "measurements", "an array");
  expect_error([](json& c) { c["measurements"][1] = {0.1, 2.5}; }, "measurements[1]", "3 elements");
  expect_error([](json& c) { c["measurements"][2][1] = "x"; }, "measurements[2][1]");
  expect_error([](json& c) { c["initial_safe"][0] = "a"; }, "initial_safe[0]");
  expect_error([](json& c) { c["options"]["record_steps"] = "yes"; }, "options.record_steps");
  expect_error([](json& c) { c["options"]["safe_update"] = "two_hop"; }, "options.safe_update",
               "\"one_hop\", \"closure\"");
  expect_error([](json& c) { c["options"]["beta_convention"] = 3; }, "options.beta_convention");
  expect_error([](json& c) { c["options"]["safe_updte"] = "closure"; }, "options.safe_updte",
               "no such key");
  expect_error([](json& c) { c["kernel"]["lenghtscale"] = 1.0; }, "kernel.lenghtscale");
}

TEST(ReplayBadInput, OutOfRangeValues) {
  expect_error([](json& c) { c["grid"]["resolution"] = 0.0; }, "grid.resolution", "got 0");
  expect_error([](json& c) { c["grid"]["resolution"] = -0.5; }, "grid.resolution", "> 0");
  expect_error([](json& c) { c["grid"]["nx"] = 0; }, "grid.nx", ">= 1");
  expect_error([](json& c) { c["kernel"]["lengthscale"] = 0.0; }, "kernel.lengthscale", "> 0");
  expect_error([](json& c) { c["kernel"]["lengthscale"] = -2.0; }, "kernel.lengthscale");
  expect_error([](json& c) { c["kernel"]["sigma_noise"] = -0.1; }, "kernel.sigma_noise",
               "got -0.1");
  expect_error([](json& c) { c["kernel"]["jitter"] = -1e-9; }, "kernel.jitter");
  expect_error([](json& c) { c["kernel"]["sigma_f"] = 0.0; }, "kernel.sigma_f");
  expect_error([](json& c) { c["beta"] = -1.0; }, "beta");
  expect_error([](json& c) { c["L"] = -0.1; }, "L");
  expect_error([](json& c) { c["n_frontier"] = -2; }, "n_frontier");
}

TEST(ReplayBadInput, MeasurementsAndInitialSafeSet) {
  expect_error(
      [](json& c) {
        c["measurements"][0] = {9.0, 3.0, 1.0};
      },
      "measurements[0]", "inside the grid");
  expect_error(
      [](json& c) {
        c["measurements"][2][1] = {-0.6, 1.99, 1.0};
      },
      "measurements[2][1]", "inside the grid");
  expect_error([](json& c) { c["measurements"][3][2] = "inf"; }, "measurements[3][2]", "finite");
  expect_error([](json& c) { c["initial_safe"] = json::array(); }, "initial_safe", "non-empty");
  expect_error([](json& c) { c["initial_safe"][2] = 48; }, "initial_safe[2]", "[0, 47]");
  expect_error(
      [](json& c) {
        c["initial_safe"][0] = {5.0, 2.25};
      },
      "initial_safe[0]", "inside the grid");
  expect_error(
      [](json& c) {
        c["kernel"]["sigma_noise"] = 0.0;
        c["measurements"][1] = {-0.7, 2.3, 1.0};  // repeats measurements[0] exactly
      },
      "measurements[1]", "repeated position");
}

TEST(ReplayBadInput, MalformedJsonAndNonFiniteTokens) {
  try {
    parse_json_text("{\"grid\": {\"nx\": 3,,}", "case.json");
    ADD_FAILURE();
  } catch (const core::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("case.json: malformed JSON at byte"), std::string::npos)
        << e.what();
  }
  // Python's json writes NaN / Infinity; they must be reported with their path, not as syntax.
  json c = load(examples_dir() / "c5_hand_8x6.json");
  std::string text = c.dump();
  const std::string needle = "1.05";
  text.replace(text.find(needle), needle.size(), "NaN");
  try {
    parse_replay_case(parse_json_text(text, "case.json"));
    ADD_FAILURE();
  } catch (const core::ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), "measurements[0][2]: got NaN, expected a finite number");
  }
  text = c.dump();
  text.replace(text.find("\"h\":0.2"), 7, "\"h\":-Infinity");
  EXPECT_THROW(parse_replay_case(parse_json_text(text, "case.json")), core::ConfigError);
}

}  // namespace
}  // namespace saegt::cli
