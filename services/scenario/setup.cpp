#include "setup.hpp"

#include <cmath>
#include <random>

namespace saegt::scenario {

std::string mission_id(const Scenario& s) {
  return s.name + "/seed=" + std::to_string(s.seed);
}

mission::AcceptanceParams acceptance_params(const Scenario& s) {
  const auto& safety = s.scout.explorer.safety;
  return mission::AcceptanceParams{mission_id(s), s.grid, safety.h, safety.lipschitz, safety.beta};
}

std::vector<sim::AgentSpec> agent_specs(const Scenario& s) {
  sim::AgentSpec scout;
  scout.name = "scout";
  scout.kind = sim::AgentKind::kPoint;
  scout.start = s.scout_start;
  scout.max_speed = s.scout.speed;
  scout.body_radius = s.scout_body_radius;
  std::vector<sim::AgentSpec> agents{scout};
  if (s.rover) {
    sim::AgentSpec r;
    r.name = "rover";
    r.kind = sim::AgentKind::kUnicycle;
    r.start = s.rover->start;
    r.heading = s.rover->start_heading;
    r.max_speed = s.rover->tracker.speed;
    r.max_turn_rate = s.rover->tracker.turn_rate;
    r.radius = s.rover->radius;  // the whole footprint is judged, not its centre
    agents.push_back(r);
  }
  return agents;
}

std::vector<gp::Measurement> bootstrap_readings(const Scenario& s,
                                                sim::ProprioceptiveSensor& sensor) {
  const core::Grid grid(s.grid);
  std::mt19937_64 rng(s.seed ^ 0x9e3779b97f4a7c15ULL);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::vector<gp::Measurement> boot;
  for (int i = 0; i < s.bootstrap_measurements; ++i) {
    const double r = s.initial_safe_radius * std::sqrt(u01(rng)), a = 2 * M_PI * u01(rng);
    core::Vec2 p = s.scout_start + core::Vec2{r * std::cos(a), r * std::sin(a)};
    if (!grid.cell_of(p)) p = s.scout_start;
    boot.push_back({p, sensor.measure(p)});
  }
  return boot;
}

}  // namespace saegt::scenario
