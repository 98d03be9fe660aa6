// bench_replay: `saegt replay` of the 100x100 / 500-measurement case
// (tests/data/bench/r01_walk_100x100_500.json, made by tests/oracle/make_bench_case.py), in
// process, split into its parts. tests/bench/numpy_replay.py times the numpy baselines on the same
// case; docs/performance.md compares them.
//
//   ReplayBenchCase/parse     the case JSON text -> ReplayCase
//   ReplayBenchCase/run       Algorithm 1 over the 500 measurements (compute_replay)
//   ReplayBenchCase/whole     parse + run + the output text (dump_replay): all but the process
//                             start and the file write
#include <benchmark/benchmark.h>

#include <string>

#include "json_input.hpp"
#include "replay.hpp"

namespace {

using saegt::cli::compute_replay;
using saegt::cli::parse_json_text;
using saegt::cli::parse_replay_case;
using saegt::cli::read_file;

const std::string& case_text() {
  static const std::string text =
      read_file(std::string(SAEGT_SOURCE_DIR) + "/tests/data/bench/r01_walk_100x100_500.json");
  return text;
}

void ReplayBenchCaseParse(benchmark::State& state) {
  for (auto _ : state) {
    benchmark::DoNotOptimize(parse_replay_case(parse_json_text(case_text(), "case")));
  }
}

void ReplayBenchCaseRun(benchmark::State& state) {
  const auto c = parse_replay_case(parse_json_text(case_text(), "case"));
  std::size_t safe = 0;
  for (auto _ : state) {
    const auto out = compute_replay(c);
    safe = out.head["safe_indices"].size();
  }
  state.counters["safe_cells"] = static_cast<double>(safe);
}

void ReplayBenchCaseWhole(benchmark::State& state) {
  std::size_t bytes = 0;
  for (auto _ : state) {
    const auto out = compute_replay(parse_replay_case(parse_json_text(case_text(), "case")));
    bytes = saegt::cli::dump_replay(out).size();
  }
  state.counters["output_bytes"] = static_cast<double>(bytes);
}

}  // namespace

BENCHMARK(ReplayBenchCaseParse)->Name("ReplayBenchCase/parse")->Unit(benchmark::kMillisecond);
BENCHMARK(ReplayBenchCaseRun)->Name("ReplayBenchCase/run")->Unit(benchmark::kMillisecond);
BENCHMARK(ReplayBenchCaseWhole)->Name("ReplayBenchCase/whole")->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
