#include "record.hpp"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <random>
#include <sstream>
#include <stdexcept>

#include "saegt/core/error.hpp"
#include "saegt/geometry/cell_region.hpp"
#include "saegt/geometry/certified_region.hpp"

namespace saegt::record {

using core::CellIndex;
using core::ConfigError;
using nlohmann::json;

std::vector<std::uint8_t> truth_safe_mask(const scenario::Scenario& s) {
  const core::Grid grid(s.grid);
  const double h = s.scout.explorer.safety.h;
  std::vector<std::uint8_t> truth(static_cast<std::size_t>(grid.size()));
  for (CellIndex k = 0; k < grid.size(); ++k) truth[k] = s.terrain->value(grid.centre(k)) >= h;
  return truth;
}

double reachable_safe_area(const core::Grid& grid, const std::vector<std::uint8_t>& truth_safe,
                           core::Vec2 start) {
  const auto s = grid.cell_of(start);
  if (!s || !truth_safe[*s]) return 0.0;
  const std::vector<int> labels = geometry::label_components(grid, truth_safe);
  const auto count = std::count(labels.begin(), labels.end(), labels[*s]);
  return static_cast<double>(count) * grid.resolution() * grid.resolution();
}

long heading_reversals(const std::vector<core::Vec2>& path) {
  long n = 0;
  for (std::size_t i = 2; i < path.size(); ++i) {
    const core::Vec2 a = path[i - 1] - path[i - 2], b = path[i] - path[i - 1];
    n += a.x * b.x + a.y * b.y < 0.0;
  }
  return n;
}

MissionResult evaluate(const scenario::Scenario& s, const ScoutSummary& scout,
                       const SimSummary& sim, const RoverSummary* rover) {
  const core::Grid grid(s.grid);
  const std::vector<std::uint8_t> truth_safe = truth_safe_mask(s);
  long false_safe = 0, safe_count = 0;
  for (std::size_t k = 0; k < scout.safe.size(); ++k) {
    if (!scout.safe[k]) continue;
    ++safe_count;
    false_safe += truth_safe[k] ? 0 : 1;
  }
  const double cell_area = grid.resolution() * grid.resolution();
  const double certified_area = static_cast<double>(safe_count) * cell_area;
  const double reachable = reachable_safe_area(grid, truth_safe, s.scout_start);
  const auto controller = s.scout.controller == mission::Controller::kGrid       ? "grid"
                          : s.scout.controller == mission::Controller::kFallback ? "fallback"
                                                                                 : "diffeomorphic";
  MissionResult r;
  r.metrics = {
      {"scenario", s.name},
      {"outcome", scout.outcome},
      {"reached_goal", scout.reached_goal},
      {"iterations", scout.iterations},
      {"time_steps", scout.time_steps},
      {"measurements", scout.measurements},
      {"unsafe_steps", sim.unsafe_steps},
      {"uncertified_steps", sim.uncertified_steps},
      {"ground_truth_undecided_steps", sim.undecided_steps},
      {"false_safe_cells", false_safe},
      {"certified_area_m2", certified_area},
      {"true_reachable_safe_area_m2", reachable},
      {"certified_fraction", reachable > 0 ? certified_area / reachable : 0.0},
      {"path_length_m", sim.path_length_m},
      {"heading_reversals", sim.heading_reversals},
      {"heading_reversals_per_m",
       sim.path_length_m > 0 ? static_cast<double>(sim.heading_reversals) / sim.path_length_m
                             : 0.0},
      {"control_periods", sim.control_periods},
      {"controller", controller},
      {"shield_activations", scout.shield_activations},
      {"controller_fallbacks", scout.controller_fallbacks},
      {"controller_fallback_reasons", scout.fallback_reasons},
      {"agent_waits", scout.agent_waits},
      {"reference_path_m", scout.reference_path_m},
      {"straight_legs", scout.straight_legs},
      {"excursions", scout.excursions},
      {"path_over_reference",
       scout.reference_path_m > 0 ? sim.path_length_m / scout.reference_path_m : 0.0},
      {"h", s.scout.explorer.safety.h},
      {"L", s.scout.explorer.safety.lipschitz},
      {"terrain_lipschitz_bound", s.terrain->lipschitz_bound()},
      {"beta", s.scout.explorer.safety.beta},
      {"seed", s.seed},
      {"sim_time_s", sim.sim_time_s},
      {"wall_time_s", sim.wall_time_s},
      {"iteration_compute_ms",
       {{"median", scout.step_ms_median}, {"p95", scout.step_ms_p95}, {"max", scout.step_ms_max}}}};
  auto fail = [&](const std::string& why) {
    if (r.failed_because.empty()) r.failed_because = why;
  };
  if (s.pass.reached_goal && !scout.reached_goal) {
    fail("the goal was not reached (" + scout.outcome + ")");
  }
  if (sim.unsafe_steps > s.pass.max_unsafe_steps) fail("unsafe steps");
  r.metrics["contacts"] = sim.contacts;
  if (std::isfinite(sim.closest_approach_m)) {
    r.metrics["closest_approach_m"] = sim.closest_approach_m;
  }
  if (sim.contacts > s.pass.max_contacts) {
    fail("agents in contact (" + std::to_string(sim.contacts) + " periods)");
  }
  if (sim.uncertified_steps > s.pass.max_uncertified_steps) {
    fail("the scout left its certificate (" + std::to_string(sim.uncertified_steps) +
         " uncertified steps)");
  }
  if (false_safe > s.pass.max_false_safe_cells) fail("false-safe cells");
  if (s.pass.max_iterations && scout.iterations > *s.pass.max_iterations) {
    fail("too many iterations");
  }
  if (reachable > 0 && certified_area / reachable < s.pass.min_certified_fraction) {
    fail("certified fraction below " + std::to_string(s.pass.min_certified_fraction));
  }
  if (rover != nullptr) {
    r.metrics["rover_reached_goal"] = rover->reached_goal;
    r.metrics["rover_state"] = rover->state;
    r.metrics["rover_reason"] = rover->reason;
    r.metrics["rover_path_length_m"] = rover->path_length_m;
    r.metrics["rover_unsafe_steps"] = rover->unsafe_steps;
    r.metrics["rover_uncertified_steps"] = rover->uncertified_steps;
    r.metrics["rover_time_s"] = rover->time_s;
    r.metrics["rover_drive_time_s"] = rover->drive_time_s;
    r.metrics["rover_time_ratio"] = rover->path_length_m > 0 && rover->speed > 0
                                        ? rover->drive_time_s * rover->speed / rover->path_length_m
                                        : 0.0;
    r.metrics["plans"] = rover->plans;
    r.metrics["replans"] = rover->replans;
    r.metrics["holds"] = rover->holds;
    r.metrics["rover_shielded_periods"] = rover->shielded_periods;
    r.metrics["rover_agent_waits"] = rover->agent_waits;
    r.metrics["rover_give_ways"] = rover->give_ways;
    r.metrics["rover_last_plan_status"] = rover->last_plan_status;
    if (s.pass.rover_reached_goal && !rover->reached_goal) {
      fail("the rover did not reach its goal (" + rover->state +
           (rover->reason.empty() ? "" : ": " + rover->reason) + ")");
    }
    if (rover->unsafe_steps > s.pass.max_rover_unsafe_steps) fail("rover unsafe steps");
    if (rover->uncertified_steps > s.pass.max_uncertified_steps) {
      fail("the rover left the certificate (" + std::to_string(rover->uncertified_steps) +
           " uncertified steps)");
    }
  }
  r.passed = r.failed_because.empty();
  r.metrics["passed"] = r.passed;
  r.metrics["failed_because"] = r.failed_because;
  return r;
}

MissionResult evaluate(const scenario::Scenario& s, const std::vector<ScoutMember>& scouts,
                       const SimSummary& fleet_sim, const std::vector<RoverMember>& rovers) {
  SAEGT_DEMAND(!scouts.empty());
  ScoutSummary sc = scouts.front().summary;
  SimSummary sim = fleet_sim;
  sim.path_length_m = scouts.front().path_length_m;
  sim.heading_reversals = scouts.front().heading_reversals;
  bool any_goal = false, all_reached = true;
  for (const ScoutMember& m : scouts) {
    sim.unsafe_steps += m.unsafe_steps;
    sim.uncertified_steps += m.uncertified_steps;
    if (m.has_goal) {
      any_goal = true;
      all_reached = all_reached && m.summary.reached_goal;
    }
    // The fleet's certified set: the newest certificate's (every scout's certificate is the
    // fleet's at some time step; they only grow).
    if (m.summary.time_steps > sc.time_steps) {
      sc.safe = m.summary.safe;
      sc.time_steps = m.summary.time_steps;
      sc.measurements = m.summary.measurements;
    }
  }
  sc.reached_goal = any_goal && all_reached;
  std::optional<RoverSummary> rs;
  if (!rovers.empty()) {
    rs = rovers.front().summary;
    rs->unsafe_steps = rs->uncertified_steps = 0;
    for (const RoverMember& r : rovers) {
      rs->unsafe_steps += r.summary.unsafe_steps;
      rs->uncertified_steps += r.summary.uncertified_steps;
      rs->reached_goal = rs->reached_goal && r.summary.reached_goal;
    }
  }
  MissionResult r = evaluate(s, sc, sim, rs ? &*rs : nullptr);
  json list = json::array();
  for (const ScoutMember& m : scouts) {
    const ScoutSummary& ms = m.summary;
    list.push_back({{"id", m.id},
                    {"outcome", ms.outcome},
                    {"has_goal", m.has_goal},
                    {"reached_goal", ms.reached_goal},
                    {"iterations", ms.iterations},
                    {"time_steps", ms.time_steps},
                    {"certified_cells", std::count(ms.safe.begin(), ms.safe.end(), 1)},
                    {"path_length_m", m.path_length_m},
                    {"unsafe_steps", m.unsafe_steps},
                    {"uncertified_steps", m.uncertified_steps},
                    {"agent_waits", ms.agent_waits},
                    {"retargets", ms.retargets},
                    {"give_ways", ms.give_ways},
                    {"shield_activations", ms.shield_activations},
                    {"controller_fallbacks", ms.controller_fallbacks},
                    {"heading_reversals", m.heading_reversals}});
  }
  r.metrics["scouts"] = std::move(list);
  json rl = json::array();
  for (const RoverMember& m : rovers) {
    const RoverSummary& v = m.summary;
    rl.push_back({{"id", m.id},
                  {"reached_goal", v.reached_goal},
                  {"state", v.state},
                  {"reason", v.reason},
                  {"path_length_m", v.path_length_m},
                  {"unsafe_steps", v.unsafe_steps},
                  {"uncertified_steps", v.uncertified_steps},
                  {"time_s", v.time_s},
                  {"holds", v.holds},
                  {"replans", v.replans},
                  {"agent_waits", v.agent_waits},
                  {"give_ways", v.give_ways}});
  }
  r.metrics["rovers"] = std::move(rl);
  // The members by name, when the fleet has more than one of a kind (the totals above already
  // fail the mission; this says who).
  if (scouts.size() > 1 || rovers.size() > 1) {
    std::string who;
    for (const ScoutMember& m : scouts) {
      if (s.pass.reached_goal && m.has_goal && !m.summary.reached_goal) {
        who = "scout " + m.id + " did not reach its goal (" + m.summary.outcome + ")";
      } else if (m.unsafe_steps > s.pass.max_unsafe_steps) {
        who = "scout " + m.id + ": " + std::to_string(m.unsafe_steps) + " unsafe steps";
      } else if (m.uncertified_steps > s.pass.max_uncertified_steps) {
        who = "scout " + m.id + " left its certificate (" + std::to_string(m.uncertified_steps) +
              " uncertified steps)";
      }
      if (!who.empty()) break;
    }
    for (const RoverMember& m : rovers) {
      if (!who.empty()) break;
      const RoverSummary& v = m.summary;
      if (s.pass.rover_reached_goal && !v.reached_goal) {
        who = "rover " + m.id + " did not reach its goal (" + v.state +
              (v.reason.empty() ? "" : ": " + v.reason) + ")";
      } else if (v.unsafe_steps > s.pass.max_rover_unsafe_steps) {
        who = "rover " + m.id + ": " + std::to_string(v.unsafe_steps) + " unsafe steps";
      } else if (v.uncertified_steps > s.pass.max_uncertified_steps) {
        who = "rover " + m.id + " left the certificate (" + std::to_string(v.uncertified_steps) +
              " uncertified steps)";
      }
    }
    if (!who.empty() && r.passed) {
      r.passed = false;
      r.failed_because = who;
    } else if (!who.empty()) {
      r.failed_because += "; " + who;  // the first member at fault
    }
    r.metrics["passed"] = r.passed;
    r.metrics["failed_because"] = r.failed_because;
  }
  return r;
}

std::string fleet_summary(const json& m) {
  const json none = json::array();
  const json& scouts = m.contains("scouts") ? m["scouts"] : none;
  const json& rovers = m.contains("rovers") ? m["rovers"] : none;
  if (scouts.size() <= 1 && rovers.size() <= 1) return {};
  std::ostringstream out;
  for (const json& a : scouts) {
    out << "  scout " << a.value("id", std::string()) << ": " << a.value("outcome", std::string())
        << ", " << a.value("iterations", 0) << " iterations, path " << a.value("path_length_m", 0.0)
        << " m, " << a.value("unsafe_steps", 0L) << " unsafe, " << a.value("uncertified_steps", 0L)
        << " uncertified steps\n";
  }
  for (const json& a : rovers) {
    out << "  rover " << a.value("id", std::string()) << ": "
        << (a.value("reached_goal", false)
                ? "reached its goal"
                : "did not reach its goal (" + a.value("state", std::string()) + ")")
        << ", path " << a.value("path_length_m", 0.0) << " m, " << a.value("unsafe_steps", 0L)
        << " unsafe, " << a.value("uncertified_steps", 0L) << " uncertified steps\n";
  }
  return out.str();
}

TraceWriter::TraceWriter(const std::string& path) {
  if (path.empty()) return;
  out_.open(path);
  if (!out_) throw std::runtime_error(path + ": cannot write");
  out_ << "t,agent,x,y,f_true\n";
  out_.precision(10);
}

void TraceWriter::row(double t, const std::string& agent, core::Vec2 p, double f_true) {
  if (!out_.is_open()) return;
  out_ << t << ',' << agent << ',' << p.x << ',' << p.y << ',' << f_true << '\n';
}

SeriesWriter::SeriesWriter(const std::string& path) {
  if (path.empty()) return;
  out_.open(path, std::ios::trunc);
  if (!out_) throw std::runtime_error("cannot write " + path);
  out_ << "iteration,sim_time_s,certified_area_m2,frontier_cells,distance_to_goal_m,"
          "step_compute_ms,rover_state\n";
}

void SeriesWriter::row(const SeriesRow& r) {
  rows_.push_back(r);
  if (!out_.is_open()) return;
  out_ << r.iteration << ',' << r.sim_time_s << ',' << r.certified_area_m2 << ','
       << r.frontier_cells << ',';
  if (r.distance_to_goal_m >= 0) out_ << r.distance_to_goal_m;
  out_ << ',' << r.step_compute_ms << ',' << r.rover_state << '\n';
  out_.flush();
}

}  // namespace saegt::record
