// The lockstep protocol's conversions (codec.hpp, second half).
#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include "codec.hpp"
#include "protocol.hpp"
#include "service.hpp"

namespace saegt::transport {

using core::Vec2;

std::uint64_t to_ns(double seconds) {
  return seconds <= 0.0 ? 0 : static_cast<std::uint64_t>(std::llround(seconds * 1e9));
}
double to_seconds(std::uint64_t ns) {
  return static_cast<double>(ns) * 1e-9;
}

namespace {

msg::Reading reading(const gp::Measurement& m) {
  msg::Reading r;
  r.x(m.position.x);
  r.y(m.position.y);
  r.value(m.value);
  return r;
}
gp::Measurement measurement(const msg::Reading& r) {
  return {{r.x(), r.y()}, r.value()};
}
msg::Point2 point(Vec2 p) {
  msg::Point2 q;
  q.x(p.x);
  q.y(p.y);
  return q;
}

// Quantises v into 0..65534 (65535: unbounded / not finite). `rounding` > 0 up, < 0 down.
std::uint16_t quantise(double v, double offset, double scale, int rounding) {
  if (!std::isfinite(v)) return 65535;
  double q = (v - offset) / scale;
  q = rounding > 0 ? std::ceil(q) : rounding < 0 ? std::floor(q) : std::round(q);
  return static_cast<std::uint16_t>(std::clamp(q, 0.0, 65534.0));
}

}  // namespace

namespace {

std::vector<msg::AgentDisc> disc_msgs(const std::vector<core::AgentDisc>& others) {
  std::vector<msg::AgentDisc> out;
  for (const auto& o : others) {
    msg::AgentDisc d;
    d.x(o.position.x);
    d.y(o.position.y);
    d.radius(o.radius);
    d.max_speed(o.max_speed);
    d.precedes(o.precedes);
    out.push_back(d);
  }
  return out;
}

std::vector<core::AgentDisc> discs_of(const std::vector<msg::AgentDisc>& ds) {
  std::vector<core::AgentDisc> out;
  for (const auto& d : ds) {
    out.push_back({{d.x(), d.y()}, d.radius(), d.max_speed(), d.precedes()});
  }
  return out;
}

std::vector<msg::SubgoalClaim> claim_msgs(const std::vector<mission::SubgoalClaim>& claims) {
  std::vector<msg::SubgoalClaim> out;
  for (const auto& c : claims) {
    msg::SubgoalClaim m;
    m.x(c.position.x);
    m.y(c.position.y);
    m.precedes(c.precedes);
    out.push_back(m);
  }
  return out;
}

std::vector<mission::SubgoalClaim> claims_of(const std::vector<msg::SubgoalClaim>& cs) {
  std::vector<mission::SubgoalClaim> out;
  for (const auto& c : cs) out.push_back({{c.x(), c.y()}, c.precedes()});
  return out;
}

void encode_others(const std::vector<core::AgentDisc>& others, msg::AgentState& st) {
  st.others(disc_msgs(others));
}

std::vector<core::AgentDisc> decode_others(const msg::AgentState& st) {
  return discs_of(st.others());
}

}  // namespace

ScoutTickMessages encode_scout_tick(const std::string& agent, const std::string& mission_id,
                                    const mission::ScoutTick& t) {
  ScoutTickMessages out;
  const msg::MsgHeader h = make_header(mission_id, t.tick, to_ns(t.now_s));
  out.state.agent_id(agent);
  out.state.header(h);
  out.state.x(t.position.x);
  out.state.y(t.position.y);
  out.state.pending_measurements(static_cast<std::uint32_t>(t.readings.size()));
  encode_others(t.others, out.state);
  out.state.fleet_time_step(t.fleet_time_step);
  out.state.claims(claim_msgs(t.claims));
  if (!t.readings.empty()) {
    msg::Measurement m;
    m.agent_id(agent);
    m.header(h);
    m.bootstrap(t.bootstrap);
    for (const auto& r : t.readings) m.readings().push_back(reading(r));
    out.readings = std::move(m);
  }
  return out;
}

mission::ScoutTick decode_scout_tick(const msg::AgentState& st, const msg::Measurement* m) {
  mission::ScoutTick t;
  t.tick = st.header().seq();
  t.position = {st.x(), st.y()};
  t.now_s = to_seconds(st.header().sim_time_ns());
  t.others = decode_others(st);
  t.fleet_time_step = st.fleet_time_step();
  t.claims = claims_of(st.claims());
  if (m != nullptr && st.pending_measurements() > 0) {
    t.bootstrap = m->bootstrap();
    for (const auto& r : m->readings()) t.readings.push_back(measurement(r));
  }
  return t;
}

msg::AgentState encode_rover_tick(const std::string& agent, const std::string& mission_id,
                                  const mission::RoverTick& t) {
  msg::AgentState st;
  st.agent_id(agent);
  st.header(make_header(mission_id, t.tick, to_ns(t.now_s)));
  st.x(t.pose.p.x);
  st.y(t.pose.p.y);
  st.heading(t.pose.theta);
  st.certificate_seq(t.certificate_seq);
  st.scout_alive(t.scout_alive);
  st.scout_current(t.scout_current);
  st.scout_finished(t.scout_finished);
  encode_others(t.others, st);
  return st;
}

mission::RoverTick decode_rover_tick(const msg::AgentState& st) {
  mission::RoverTick t;
  t.tick = st.header().seq();
  t.pose = {{st.x(), st.y()}, st.heading()};
  t.now_s = to_seconds(st.header().sim_time_ns());
  t.certificate_seq = st.certificate_seq();
  t.scout_alive = st.scout_alive();
  t.scout_current = st.scout_current();
  t.scout_finished = st.scout_finished();
  t.others = decode_others(st);
  return t;
}

msg::VelocityCommand encode_answer(const std::string& agent, const std::string& mission_id,
                                   std::uint64_t tick, double now_s,
                                   const mission::ScoutAnswer& a) {
  msg::VelocityCommand c;
  c.agent_id(agent);
  c.header(make_header(mission_id, tick, to_ns(now_s)));
  c.vx(a.done ? 0.0 : a.velocity.x);
  c.vy(a.done ? 0.0 : a.velocity.y);
  c.measure(a.measure && !a.done);
  c.done(a.done);
  c.certificate_seq(a.certificate_seq);
  c.closes(a.closes && !a.done);
  c.has_claim(a.claim.has_value() && !a.done);
  if (a.claim && !a.done) c.claim(point(*a.claim));
  return c;
}

mission::ScoutAnswer decode_answer(const msg::VelocityCommand& c, std::uint64_t previous) {
  mission::ScoutAnswer a;
  a.velocity = {c.vx(), c.vy()};
  a.measure = c.measure();
  a.done = c.done();
  a.certificate_seq = c.certificate_seq();
  a.time_step = c.certificate_seq() != previous;
  a.closes = c.closes();
  if (c.has_claim()) a.claim = Vec2{c.claim().x(), c.claim().y()};
  return a;
}

msg::VelocityCommand encode_rover_command(const std::string& agent, const std::string& mission_id,
                                          std::uint64_t tick, double now_s,
                                          const mission::RoverCommand& cmd, bool done,
                                          std::uint64_t plan_seq) {
  msg::VelocityCommand c;
  c.agent_id(agent);
  c.header(make_header(mission_id, tick, to_ns(now_s)));
  c.vx(cmd.v);
  c.omega(cmd.omega);
  c.done(done);
  c.certificate_seq(plan_seq);
  return c;
}

msg::ScoutHistory encode_history(const std::string& agent, const std::string& mission_id,
                                 double now_s, const mission::ScoutHistory& h) {
  msg::ScoutHistory m;
  m.agent_id(agent);
  m.header(make_header(mission_id, h.next_tick, to_ns(now_s)));
  m.bootstrap(h.bootstrap);
  for (const Vec2& p : h.positions) m.positions().push_back(point(p));
  for (const auto& [t, rs] : h.readings) {
    msg::TickReadings tr;
    tr.tick(t);
    for (const auto& r : rs) tr.readings().push_back(reading(r));
    m.readings().push_back(std::move(tr));
  }
  for (const auto& [t, os] : h.others) {
    msg::TickOthers to;
    to.tick(t);
    to.others(disc_msgs(os));
    m.others().push_back(std::move(to));
  }
  m.fleet_time_steps(h.fleet_time_steps);
  for (const auto& [t, cs] : h.claims) {
    msg::TickClaims tc;
    tc.tick(t);
    tc.claims(claim_msgs(cs));
    m.claims().push_back(std::move(tc));
  }
  return m;
}

mission::ScoutHistory decode_history(const msg::ScoutHistory& m) {
  mission::ScoutHistory h;
  h.next_tick = m.header().seq();
  h.bootstrap = m.bootstrap();
  for (const auto& p : m.positions()) h.positions.push_back({p.x(), p.y()});
  for (const auto& t : m.readings()) {
    for (const auto& r : t.readings()) h.readings[t.tick()].push_back(measurement(r));
  }
  for (const auto& t : m.others()) {
    h.others[t.tick()] = discs_of(t.others());
  }
  h.fleet_time_steps = m.fleet_time_steps();
  for (const auto& t : m.claims()) h.claims[t.tick()] = claims_of(t.claims());
  return h;
}

std::vector<msg::ReasonCount> encode_reasons(const std::map<std::string, long>& reasons) {
  std::vector<msg::ReasonCount> out;
  for (const auto& [k, v] : reasons) {
    msg::ReasonCount r;
    r.reason(k);
    r.count(v);
    out.push_back(std::move(r));
  }
  return out;
}

std::map<std::string, long> decode_reasons(const std::vector<msg::ReasonCount>& reasons) {
  std::map<std::string, long> out;
  for (const auto& r : reasons) out[r.reason()] = static_cast<long>(r.count());
  return out;
}

CertificateContent certificate_content(const mission::ScoutMission& scout,
                                       const core::GridParams& grid,
                                       std::vector<geometry::PolygonWithHoles> polygons) {
  const auto& ex = scout.explorer();
  const auto& sm = ex.safety();
  CertificateContent c;
  c.grid = grid;
  c.safe.assign(static_cast<std::size_t>(grid.nx) * static_cast<std::size_t>(grid.ny), 0);
  for (core::CellIndex k : sm.safe_cells()) c.safe[k] = 1;
  c.certificate = &scout.certificate();
  c.polygons = std::move(polygons);
  c.beta = sm.params().beta;
  c.lipschitz = sm.params().lipschitz;
  c.h = sm.params().h;
  c.epoch = static_cast<std::uint32_t>(ex.t());
  c.iteration = static_cast<std::uint32_t>(scout.iterations());
  c.measurement_count = static_cast<std::uint32_t>(ex.measurements());
  return c;
}

msg::Frontier encode_frontier(const mission::ScoutMission& scout) {
  const auto& sm = scout.explorer().safety();
  msg::Frontier f;
  f.epoch(static_cast<std::uint32_t>(scout.explorer().t()));
  for (core::CellIndex k : sm.frontier_cells()) {
    f.cells().push_back(static_cast<std::uint32_t>(k));
    f.expansion().push_back(static_cast<std::uint32_t>(
        std::clamp<std::int64_t>(sm.expansion_count(k), 0, 0xffffffffLL)));
  }
  return f;
}

msg::Subgoal encode_subgoal(const mission::ScoutMission& scout) {
  msg::Subgoal g;
  g.iteration(static_cast<std::uint32_t>(scout.iterations()));
  g.valid(scout.target().has_value());
  g.is_goal(scout.heading_for_goal());
  if (scout.target()) g.target(point(*scout.target()));
  for (const Vec2& v : scout.path()) g.path().push_back(point(v));
  return g;
}

std::vector<msg::TraversabilityMap> encode_map_tiles(const mission::ScoutMission& scout,
                                                     const core::GridParams& params, bool all) {
  const core::Grid grid(params);
  const auto& ex = scout.explorer();
  const auto& sm = ex.safety();
  const std::uint32_t gnx = static_cast<std::uint32_t>(grid.nx());
  const std::uint32_t gny = static_cast<std::uint32_t>(grid.ny());
  const std::uint32_t tiles_x = (gnx + kMapTile - 1) / kMapTile;
  const std::uint32_t tiles_y = (gny + kMapTile - 1) / kMapTile;
  std::set<std::uint32_t> dirty;
  if (all) {
    for (std::uint32_t i = 0; i < tiles_x * tiles_y; ++i) dirty.insert(i);
  } else {
    for (core::CellIndex k : sm.interval_changed()) {
      dirty.insert(static_cast<std::uint32_t>(grid.iy(k)) / kMapTile * tiles_x +
                   static_cast<std::uint32_t>(grid.ix(k)) / kMapTile);
    }
  }
  const auto& mean = ex.gp().mean();
  std::vector<msg::TraversabilityMap> out;
  for (std::uint32_t id : dirty) {
    const std::uint32_t ix0 = id % tiles_x * kMapTile, iy0 = id / tiles_x * kMapTile;
    const std::uint32_t nx = std::min(kMapTile, gnx - ix0), ny = std::min(kMapTile, gny - iy0);
    auto cell = [&](std::uint32_t x, std::uint32_t y) {
      return grid.index(static_cast<int>(x), static_cast<int>(y));
    };
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (std::uint32_t y = iy0; y < iy0 + ny; ++y) {
      for (std::uint32_t x = ix0; x < ix0 + nx; ++x) {
        for (const double v : {mean[cell(x, y)], sm.lower()[cell(x, y)], sm.upper()[cell(x, y)]}) {
          if (std::isfinite(v)) {
            lo = std::min(lo, v);
            hi = std::max(hi, v);
          }
        }
      }
    }
    if (!(lo <= hi)) lo = hi = 0.0;
    const double scale = hi > lo ? (hi - lo) / 65534.0 : 1.0;
    msg::TraversabilityMap m;
    m.tile_id(id);
    m.grid(to_msg(params));
    m.tile_size(kMapTile);
    m.tile_ix0(ix0);
    m.tile_iy0(iy0);
    m.tile_nx(nx);
    m.tile_ny(ny);
    m.value_offset(lo);
    m.value_scale(scale);
    for (std::uint32_t y = iy0; y < iy0 + ny; ++y) {
      for (std::uint32_t x = ix0; x < ix0 + nx; ++x) {
        m.mean().push_back(quantise(mean[cell(x, y)], lo, scale, 0));
        m.lower().push_back(quantise(sm.lower()[cell(x, y)], lo, scale, -1));
        m.upper().push_back(quantise(sm.upper()[cell(x, y)], lo, scale, +1));
      }
    }
    out.push_back(std::move(m));
  }
  return out;
}

TimeStepMessages encode_time_step(const mission::ScoutMission& scout, const core::GridParams& grid,
                                  Vec2 position, bool all_tiles) {
  TimeStepMessages m;
  m.region = encode_safe_region(certificate_content(
      scout, grid, mission::published_polygons(scout, core::Grid(grid), position)));
  m.frontier = encode_frontier(scout);
  m.subgoal = encode_subgoal(scout);
  m.tiles = encode_map_tiles(scout, grid, all_tiles);
  return m;
}

TimeStepMessages encode_time_step(const mission::ScoutMission& scout, const core::GridParams& grid,
                                  const std::vector<Vec2>& positions, bool all_tiles) {
  TimeStepMessages m;
  m.region = encode_safe_region(certificate_content(
      scout, grid, mission::published_polygons(scout, core::Grid(grid), positions)));
  m.frontier = encode_frontier(scout);
  m.subgoal = encode_subgoal(scout);
  m.tiles = encode_map_tiles(scout, grid, all_tiles);
  return m;
}

msg::MissionStatus encode_scout_status(const mission::ScoutAgent& agent, msg::AgentMode state,
                                       Vec2 position, double resolution,
                                       const std::optional<Vec2>& goal) {
  const auto& m = agent.mission();
  const auto& ex = m.explorer();
  msg::MissionStatus st;
  st.state(state);
  st.outcome(to_msg(m.outcome()));
  st.iteration(static_cast<std::uint32_t>(m.iterations()));
  st.time_steps(static_cast<std::uint32_t>(ex.t()));
  st.measurements(static_cast<std::uint32_t>(ex.measurements()));
  st.certified_area_m2(static_cast<double>(ex.safety().safe_count()) * resolution * resolution);
  st.distance_to_goal_m(goal ? (position - *goal).norm() : -1.0);
  st.x(position.x);
  st.y(position.y);
  st.shield_activations(m.shield_activations());
  st.controller_fallbacks(m.controller_fallbacks());
  st.fallback_reasons(encode_reasons(m.fallback_reasons()));
  st.agent_waits(static_cast<std::uint64_t>(agent.yields() + m.agent_waits()));
  st.reference_path_m(m.reference_path_m());
  st.straight_legs(static_cast<std::uint32_t>(m.straight_legs()));
  st.excursions(static_cast<std::uint32_t>(m.excursions()));
  st.retargets(static_cast<std::uint32_t>(m.retargets()));
  st.give_ways(static_cast<std::uint32_t>(m.give_ways()));
  st.step_compute_ms_median(agent.step_ms(0.5));
  st.step_compute_ms_p95(agent.step_ms(0.95));
  st.step_compute_ms_max(agent.step_ms(1.0));
  st.step_compute_ms_last(agent.last_step_ms());
  return st;
}

msg::MissionStatus encode_rover_status(const mission::RoverMission& m, Vec2 position) {
  msg::MissionStatus st;
  st.state(to_msg(m.state()));
  st.outcome(m.done() ? msg::OUTCOME_REACHED_GOAL : msg::OUTCOME_RUNNING);
  st.detail(m.reason());
  st.plans(static_cast<std::uint32_t>(m.plans()));
  st.replans(static_cast<std::uint32_t>(m.replans()));
  st.holds(static_cast<std::uint32_t>(m.holds()));
  st.agent_waits(static_cast<std::uint64_t>(m.agent_waits()));
  st.give_ways(static_cast<std::uint32_t>(m.give_ways()));
  st.shield_activations(m.shielded_periods());
  st.x(position.x);
  st.y(position.y);
  st.distance_to_goal_m((position - m.params().goal).norm());
  return st;
}

msg::RoverPlan encode_rover_plan(const mission::RoverMission& m) {
  msg::RoverPlan p;
  p.status(m.plans() == 0 ? msg::PLAN_NONE : to_msg(m.last_status()));
  p.certificate_seq(m.plan_certificate_seq());
  for (const Vec2& q : m.plan()) p.path().push_back(point(q));
  return p;
}

}  // namespace saegt::transport
