#pragma once
/// @file
/// `saegt bench safety`: statistical safety of whole missions on random terrains whose model
/// assumptions hold (the scout's L is the terrain's proven Lipschitz bound times a scale).

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "scenario.hpp"

namespace saegt::cli {

struct SafetyBenchOptions {
  int trials = 100;              ///< random terrains, >= 1
  std::uint64_t seed = 1;        ///< trial i uses seed + i
  double lipschitz_scale = 1.0;  ///< the scout is told L = scale x the true bound (< 1: wrong)
  int scouts = 1;        ///< scouts per mission, in [1, 8] (> 1: a fleet sharing its measurements)
  std::string keep_dir;  ///< each trial's mission output in DIR/seed_N (empty: none)
};

/// The random scenario of one trial: a 10 m x 10 m grid of 0.25 m cells, h = 1000, a base of
/// 1500 with 5 soft patches (-1100..-500, width 0.8-1.6 m) and 3 firm ones (0..300), a start
/// with f >= h + 300 around it, a goal in the start's truly safe component at least 5 m away
/// (goal-free when there is none), beta = 9, 8 bootstrap readings, at most 300 iterations.
///
/// With `scouts` > 1 (docs/fleets.md), the further scouts start at random cells of the same
/// kind within 3 m of the first (at least 0.75 m from every other start), each with its own goal
/// drawn like the first's; S_0 is the union of their discs and the bootstrap readings are
/// shared among them. The terrain, the first start and the first goal are the same as with one
/// scout for the same seed, so one-scout and fleet runs compare trial by trial.
scenario::Scenario random_safety_scenario(std::uint64_t seed, double lipschitz_scale,
                                          int scouts = 1);

/// Runs the trials and returns {trials, scouts, reached, runs_with_unsafe, unsafe_steps_total,
/// false_safe_cells_total, uncertified_steps_total, contacts_total, iterations: {median, max},
/// lipschitz_scale, seed, wall_time_s, runs: [...]}.
nlohmann::json run_safety_bench(const SafetyBenchOptions& options);

}  // namespace saegt::cli
