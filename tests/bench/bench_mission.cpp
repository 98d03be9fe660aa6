// bench_mission: whole-mission wall time of the shipped scenarios in process (no outputs
// written), with the per-iteration compute time (median, p95) and the iteration count.
//
//   Mission/<scenario>
#include <benchmark/benchmark.h>

#include <string>

#include "mission_run.hpp"
#include "scenario.hpp"

namespace {

void Mission(benchmark::State& state, const std::string& name) {
  const auto s = saegt::scenario::load_scenario(std::string(SAEGT_SOURCE_DIR) +
                                                "/config/scenarios/" + name + ".yaml");
  nlohmann::json m;
  for (auto _ : state) {
    const auto r = saegt::cli::run_mission(s, {});
    m = r.metrics;
  }
  state.counters["iterations"] = m["iterations"].get<double>();
  state.counters["iteration_median_ms"] = m["iteration_compute_ms"]["median"].get<double>();
  state.counters["iteration_p95_ms"] = m["iteration_compute_ms"]["p95"].get<double>();
  state.counters["unsafe_steps"] = m["unsafe_steps"].get<double>();
  state.counters["reached_goal"] = m["reached_goal"].get<bool>() ? 1 : 0;
}

}  // namespace

BENCHMARK_CAPTURE(Mission, default, std::string("default"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(Mission, paper_navigation_a, std::string("paper_navigation_a"))
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(Mission, paper_navigation_b, std::string("paper_navigation_b"))
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(Mission, paper_exploration, std::string("paper_exploration"))
    ->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
