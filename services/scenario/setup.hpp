#pragma once
/// @file
/// What a scenario determines for every participant of its mission: the mission id on the wire,
/// the acceptance parameters receivers check certificates against, the simulated agents, and the
/// bootstrap readings. Every runner and service derives these here, so they agree.

#include <string>
#include <vector>

#include "saegt/gp/measurement.hpp"
#include "saegt/mission/certificate_acceptance.hpp"
#include "saegt/sim/world.hpp"
#include "scenario.hpp"

namespace saegt::scenario {

/// The mission id every message of a run carries: "<scenario name>/seed=<seed>".
std::string mission_id(const Scenario& scenario);

/// The parameters every receiver of this mission's certificates checks them against.
mission::AcceptanceParams acceptance_params(const Scenario& scenario);

/// The simulator's agents for a scenario: the scouts (points, indices 0 .. scout_count() - 1)
/// then the rovers (unicycles), named by their ids ("scout" and "rover" in a one-scout
/// scenario). Both runners build their World from it.
std::vector<sim::AgentSpec> agent_specs(const Scenario& scenario);

/// The bootstrap readings: `bootstrap_measurements` random points of the initial safe discs
/// (the paper's initialisation; reading i in the disc of landing site i mod n), drawn from a
/// generator seeded by the scenario's seed, measured by `sensor` in order. Both runners call it
/// first, so their sensors stay in step.
std::vector<gp::Measurement> bootstrap_readings(const Scenario& scenario,
                                                sim::ProprioceptiveSensor& sensor);

}  // namespace saegt::scenario
