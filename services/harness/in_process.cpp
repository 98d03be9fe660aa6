#include "in_process.hpp"

namespace saegt::harness {

InProcessScout::InProcessScout(const scenario::Scenario& s, InProcessRover* rover)
    : grid_(s.grid),
      agent_(grid_, s.scout, s.initial_safe, s.scout_start, s.control_dt),
      rover_(rover) {}

InProcessScout::InProcessScout(const scenario::Scenario& s, std::size_t index,
                               InProcessOffer* offer)
    : grid_(s.grid),
      agent_(grid_, s.scout_params(index), s.initial_safe, s.start_of_scout(index), s.control_dt),
      offer_(offer) {}

ScoutReply InProcessScout::step(const mission::ScoutTick& tick) {
  ScoutReply r;
  r.answer = agent_.step(tick);
  const auto& m = agent_.mission();
  if (m.explorer().t() != certificate_t_) {
    // The certificate valid for this period (the one the answer was computed with).
    certificate_ = std::make_shared<const safety::Certificate>(m.certificate());
    certificate_t_ = m.explorer().t();
  }
  r.certificate = certificate_;
  if (r.answer.time_step && rover_) {
    rover_->offer(mission::published_polygons(m, grid_, tick.position), r.answer.certificate_seq,
                  tick.now_s);
  }
  if (r.answer.time_step && offer_ && r.answer.certificate_seq > offer_->offered &&
      !offer_->rovers.empty()) {
    offer_->offered = r.answer.certificate_seq;
    std::vector<core::Vec2> at{tick.position};
    for (const core::AgentDisc& o : tick.others) at.push_back(o.position);
    const auto polygons = mission::published_polygons(m, grid_, at);
    for (InProcessRover* rover : offer_->rovers) {
      rover->offer(polygons, r.answer.certificate_seq, tick.now_s);
    }
  }
  return r;
}

ScoutEndpoint::Progress InProcessScout::progress() const {
  const auto& m = agent_.mission();
  const auto& sm = m.explorer().safety();
  Progress p;
  p.iteration = m.iterations();
  p.step_ms = agent_.last_step_ms();
  p.certified_area_m2 =
      static_cast<double>(sm.safe_cells().size()) * grid_.resolution() * grid_.resolution();
  p.frontier_cells = static_cast<long>(sm.frontier_cells().size());
  return p;
}

record::ScoutSummary InProcessScout::summary() {
  const auto& m = agent_.mission();
  record::ScoutSummary sc;
  sc.outcome = mission::to_string(m.outcome());
  sc.iterations = m.iterations();
  sc.time_steps = m.explorer().t();
  sc.measurements = static_cast<long>(m.explorer().measurements());
  sc.safe.assign(static_cast<std::size_t>(grid_.size()), 0);
  for (core::CellIndex k : m.explorer().safety().safe_cells()) sc.safe[k] = 1;
  sc.shield_activations = m.shield_activations();
  sc.controller_fallbacks = m.controller_fallbacks();
  sc.fallback_reasons = m.fallback_reasons();
  sc.agent_waits = agent_.yields() + m.agent_waits();
  sc.give_ways = m.give_ways();
  sc.reference_path_m = m.reference_path_m();
  sc.straight_legs = m.straight_legs();
  sc.excursions = m.excursions();
  sc.retargets = m.retargets();
  sc.step_ms_median = agent_.step_ms(0.5);
  sc.step_ms_p95 = agent_.step_ms(0.95);
  sc.step_ms_max = agent_.step_ms(1.0);
  return sc;
}

void InProcessScout::draw(render::MapPicture& pic, core::Vec2) const {
  const auto& m = agent_.mission();
  const auto& sm = m.explorer().safety();
  pic.safe.resize(static_cast<std::size_t>(grid_.size()));
  pic.frontier.resize(static_cast<std::size_t>(grid_.size()));
  for (core::CellIndex k = 0; k < grid_.size(); ++k) {
    pic.safe[k] = sm.is_safe(k);
    pic.frontier[k] = sm.is_frontier(k);
  }
  if (m.explorer().subgoal()) pic.subgoal = m.explorer().subgoal()->position;
  pic.planned_path = m.path();
  if (const auto& reg = m.region()) {
    pic.obstacles = reg->pockets;
    pic.obstacles.insert(pic.obstacles.end(), reg->interior.begin(), reg->interior.end());
  }
  pic.local_free_space = m.local_free_space();
  // The diffeomorphic controller's LF is a model-space cell (drawn in map coordinates, as the
  // paper's figures do); the fallback's is the physical local free space.
  pic.local_free_space_label =
      m.diffeomorphic_leg() ? "free space (model cell)" : "free space (physical)";
}

std::vector<geometry::PolygonWithHoles> InProcessScout::final_polygons(core::Vec2 position) const {
  return mission::published_polygons(agent_.mission(), grid_, position);
}

InProcessRover::InProcessRover(const scenario::Scenario& s, std::size_t index)
    : agent_(s.rover_params(index), s.control_dt) {}

void InProcessRover::offer(const std::vector<geometry::PolygonWithHoles>& polygons,
                           std::uint64_t seq, double now_s) {
  if (agent_.mission().done()) return;
  agent_.offer(mission::rover_certificate(agent_.mission().params(), polygons, seq, now_s));
}

RoverReply InProcessRover::step(const mission::RoverTick& tick) {
  RoverReply r;
  r.command = agent_.step(tick);
  r.done = agent_.mission().done();
  return r;
}

InProcessFleet::InProcessFleet(const scenario::Scenario& s) {
  for (std::size_t j = 0; j < s.rover_count(); ++j) {
    rovers_.push_back(std::make_unique<InProcessRover>(s, j));
    offer_.rovers.push_back(rovers_.back().get());
  }
  if (s.scout_count() == 1) {
    scouts_.push_back(
        std::make_unique<InProcessScout>(s, rovers_.empty() ? nullptr : rovers_.front().get()));
    return;
  }
  for (std::size_t i = 0; i < s.scout_count(); ++i) {
    scouts_.push_back(std::make_unique<InProcessScout>(s, i, &offer_));
  }
}

std::vector<ScoutEndpoint*> InProcessFleet::scout_endpoints() const {
  std::vector<ScoutEndpoint*> out;
  for (const auto& sc : scouts_) out.push_back(sc.get());
  return out;
}

std::vector<RoverEndpoint*> InProcessFleet::rover_endpoints() const {
  std::vector<RoverEndpoint*> out;
  for (const auto& r : rovers_) out.push_back(r.get());
  return out;
}

RoverReport rover_report(const mission::RoverMission& rover) {
  RoverReport rep;
  rep.reached_goal = rover.done();
  rep.state = mission::to_string(rover.state());
  rep.reason = rover.reason();
  rep.plans = rover.plans();
  rep.replans = rover.replans();
  rep.holds = rover.holds();
  rep.shielded_periods = rover.shielded_periods();
  rep.agent_waits = rover.agent_waits();
  rep.give_ways = rover.give_ways();
  rep.last_plan_status = rover.plans() == 0 ? "NONE" : planning::to_string(rover.last_status());
  return rep;
}

RoverReport InProcessRover::report() {
  return rover_report(agent_.mission());
}

}  // namespace saegt::harness
