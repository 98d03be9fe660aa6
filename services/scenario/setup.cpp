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
  std::vector<sim::AgentSpec> agents;
  for (std::size_t i = 0; i < s.scout_count(); ++i) {
    sim::AgentSpec scout;
    scout.name = s.scout_name(i);
    scout.kind = sim::AgentKind::kPoint;
    scout.start = s.start_of_scout(i);
    scout.max_speed = s.scout_params(i).speed;
    scout.body_radius = i == 0 ? s.scout_body_radius : s.scout_params(i).body_radius;
    agents.push_back(scout);
  }
  for (std::size_t j = 0; j < s.rover_count(); ++j) {
    const mission::RoverParams& rp = s.rover_params(j);
    sim::AgentSpec r;
    r.name = s.rover_name(j);
    r.kind = sim::AgentKind::kUnicycle;
    r.start = rp.start;
    r.heading = rp.start_heading;
    r.max_speed = rp.tracker.speed;
    r.max_turn_rate = rp.tracker.turn_rate;
    r.radius = rp.radius;  // the whole footprint is judged, not its centre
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
    // Reading i in the disc of landing site i mod n (a fleet's landing sites share them).
    const core::Vec2 c =
        s.landing_sites.empty()
            ? s.scout_start
            : s.landing_sites[static_cast<std::size_t>(i) % s.landing_sites.size()];
    const double r = s.initial_safe_radius * std::sqrt(u01(rng)), a = 2 * M_PI * u01(rng);
    core::Vec2 p = c + core::Vec2{r * std::cos(a), r * std::sin(a)};
    if (!grid.cell_of(p)) p = c;
    boot.push_back({p, sensor.measure(p)});
  }
  return boot;
}

}  // namespace saegt::scenario
