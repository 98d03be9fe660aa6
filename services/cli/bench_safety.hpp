#pragma once
/// @file
/// `saegt bench safety`: statistical safety of whole missions on random terrains whose model
/// assumptions hold (the scout's L is the terrain's proven Lipschitz bound times a scale).

#include <cstdint>
#include <nlohmann/json.hpp>

#include "scenario.hpp"

namespace saegt::cli {

struct SafetyBenchOptions {
  int trials = 100;              ///< random terrains, >= 1
  std::uint64_t seed = 1;        ///< trial i uses seed + i
  double lipschitz_scale = 1.0;  ///< the scout is told L = scale x the true bound (< 1: wrong)
};

/// The random scenario of one trial: a 10 m x 10 m grid of 0.25 m cells, h = 1000, a base of
/// 1500 with 5 soft patches (-1100..-500, width 0.8-1.6 m) and 3 firm ones (0..300), a start
/// with f >= h + 300 around it, a goal in the start's truly safe component at least 5 m away
/// (goal-free when there is none), beta = 9, 8 bootstrap readings, at most 300 iterations.
scenario::Scenario random_safety_scenario(std::uint64_t seed, double lipschitz_scale);

/// Runs the trials and returns {trials, reached, runs_with_unsafe, unsafe_steps_total,
/// false_safe_cells_total, uncertified_steps_total, iterations: {median, max}, lipschitz_scale,
/// seed, wall_time_s, runs: [...]}.
nlohmann::json run_safety_bench(const SafetyBenchOptions& options);

}  // namespace saegt::cli
