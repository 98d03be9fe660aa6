#pragma once
/// @file
/// Mission scenarios (config/scenarios/*.yaml): terrain, grid, scout, S_0, goal, SAEGT parameters,
/// sensor, limits and pass criteria, loaded once and validated key by key.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "saegt/core/grid.hpp"
#include "saegt/mission/rover_mission.hpp"
#include "saegt/mission/scout_mission.hpp"
#include "saegt/sim/terrain.hpp"

namespace saegt::scenario {

/// What a run must achieve to pass (exit status 0 of `saegt mission`).
struct PassCriteria {
  bool reached_goal = true;   ///< the scout reaches the goal (goal scenarios)
  long max_unsafe_steps = 0;  ///< simulated steps whose swept body touched f < h
  /// For every agent: periods whose whole step (scout: the segment; rover: its footprint swept
  /// along the motion) left the certificate valid for the period.
  long max_uncertified_steps = 0;
  long max_false_safe_cells = 0;        ///< certified cells whose true value is below h
  std::optional<int> max_iterations;    ///< iterations used at most
  double min_certified_fraction = 0.0;  ///< certified / true reachable safe area, in [0, 1]
  bool rover_reached_goal = true;       ///< the rover reaches its goal (scenarios with a rover)
  long max_rover_unsafe_steps = 0;      ///< simulated rover steps whose footprint touched f < h
  long max_contacts = 0;  ///< periods in which two agents' bodies touched (sim::World::contacts)
  /// @throws core::ConfigError naming `pass.<key>`.
  void validate() const;
};

/// A fleet's scout after the first (`scouts:` entries 2, 3, ...): its own id, start, speed, body,
/// goal and waypoints; every other parameter is the first scout's.
struct FleetScout {
  std::string id;
  core::Vec2 start;  ///< snapped to the centre of its cell
  mission::ScoutParams params;
};

/// A fleet's rover after the first (`rovers:` entries 2, 3, ...).
struct FleetRover {
  std::string id;
  mission::RoverParams params;
};

/// A loaded, validated scenario.
///
/// Fleets (docs/fleets.md): `scout`, `scout_start` and `rover` are the first scout and the first
/// rover (a one-scout scenario has only these); `more_scouts` and `more_rovers` the others, in
/// the file's order, which is the fleet order (scout i is fleet index i; rover j is world agent
/// scout_count() + j).
struct Scenario {
  std::string name;
  std::string description;
  std::string source;      ///< the YAML file
  std::uint64_t seed = 1;  ///< sensor noise and bootstrap points
  core::GridParams grid;
  std::shared_ptr<const sim::TerrainField> terrain;
  core::Vec2 scout_start;  ///< snapped to the centre of its cell
  /// The scout's body radius for contacts with other agents, m (its terrain safety is judged at
  /// its point, the paper's model).
  double scout_body_radius = 0.2;
  double initial_safe_radius = 0.0;  ///< S_0: cells whose centres lie within it of a landing site
  /// The centres of S_0's discs: the scout's start; in a fleet (`scouts:` or `rovers:` lists)
  /// every scout's and every rover's start (the landing site every lander stands on).
  std::vector<core::Vec2> landing_sites;
  std::vector<core::CellIndex> initial_safe;
  mission::ScoutParams scout;  ///< behaviour and SAEGT parameters (incl. the goal)
  /// The rover (`rover:`), when the scenario has one. Its goal defaults to the mission goal, and
  /// the mission goal to the rover's.
  std::optional<mission::RoverParams> rover;
  double sensor_noise = 0.0;       ///< standard deviation of readings (units of f)
  int bootstrap_measurements = 0;  ///< random readings inside S_0 before iteration 1
  double control_dt = 0.1;         ///< control period, s
  double max_sim_time = 36000.0;   ///< simulated seconds before giving up
  double lipschitz_margin = 1.0;   ///< L = margin * the given L (or the terrain's bound), > 0
  PassCriteria pass;
  std::string scout_id = "scout";  ///< the first scout's id (`scouts[0].id`)
  std::string rover_id = "rover";  ///< the first rover's id (`rovers[0].id`)
  std::vector<FleetScout> more_scouts;
  std::vector<FleetRover> more_rovers;

  std::size_t scout_count() const { return 1 + more_scouts.size(); }
  std::size_t rover_count() const { return (rover ? 1 : 0) + more_rovers.size(); }
  /// Scout i of the fleet (0: the first).
  const std::string& scout_name(std::size_t i) const {
    return i == 0 ? scout_id : more_scouts.at(i - 1).id;
  }
  core::Vec2 start_of_scout(std::size_t i) const {
    return i == 0 ? scout_start : more_scouts.at(i - 1).start;
  }
  const mission::ScoutParams& scout_params(std::size_t i) const {
    return i == 0 ? scout : more_scouts.at(i - 1).params;
  }
  /// The fleet index of the scout that `agent` names: any name for a one-scout scenario (0).
  /// @throws core::ConfigError naming `option` when a fleet has no scout of that id.
  std::size_t scout_index(const std::string& agent, const std::string& option) const;
  /// The same for the rovers (any name for a scenario with one rover).
  /// @throws core::ConfigError naming `option` when there is no such rover.
  std::size_t rover_index(const std::string& agent, const std::string& option) const;
  /// Rover j (0: the first; there must be one).
  const std::string& rover_name(std::size_t j) const {
    return j == 0 ? rover_id : more_rovers.at(j - 1).id;
  }
  const mission::RoverParams& rover_params(std::size_t j) const {
    return j == 0 ? *rover : more_rovers.at(j - 1).params;
  }
  /// Every range of a scenario, by the key's path in the file (the parameter structs' own
  /// validate(), and the scenario's fields).
  /// @throws core::ConfigError.
  void validate() const;
};

/// Loads `path`. `seed` overrides the file's seed.
/// @throws core::ConfigError "<file>: <key>: got <value>, expected <what>" for any bad, missing
///         or unknown key.
Scenario load_scenario(const std::string& path, std::optional<std::uint64_t> seed = std::nullopt);

}  // namespace saegt::scenario
