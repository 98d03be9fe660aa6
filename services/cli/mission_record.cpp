// In-process mission recordings (see mission_record.hpp).
#include "mission_record.hpp"

#include "codec.hpp"
#include "saegt/core/error.hpp"
#include "service.hpp"
#include "setup.hpp"
#include "topics.hpp"

namespace saegt::cli {

namespace {
namespace topics = transport::topics;

recording::Recorder make_recorder(const std::string& path, const scenario::Scenario& s,
                                  const std::string& text) {
  recording::MissionInfo info;
  info.mission_id = scenario::mission_id(s);
  info.scenario_text = text;
  info.seed = std::to_string(s.seed);
  info.source = "in-process";
  try {
    return recording::Recorder(path, info);
  } catch (const std::exception& e) {
    throw core::ConfigError("--record", path, std::string("a writable file (") + e.what() + ")");
  }
}
}  // namespace

MissionRecording::MissionRecording(const std::string& path, const scenario::Scenario& s,
                                   const std::string& text)
    : s_(s), mission_id_(scenario::mission_id(s)), rec_(make_recorder(path, s, text)) {}

template <typename M>
void MissionRecording::add(const std::string& topic, const char* type, M& m, std::uint64_t seq,
                           std::uint64_t sim_ns) {
  m.header(transport::make_header(mission_id_, seq, sim_ns));
  transport::RawSample r;
  r.cdr = transport::to_cdr(m);
  r.agent_id = m.agent_id();
  r.seq = seq;
  r.sim_time_ns = sim_ns;
  r.stamp_utc_ns = m.header().stamp_utc_ns();
  r.mission_id = mission_id_;
  rec_.add(topic, type, r, sim_ns);
}

void MissionRecording::tick(const harness::MissionHarness& h) {
  const std::uint64_t ns = transport::to_ns(h.world().now_seconds());
  for (std::size_t a = 0; a < h.world().agent_count(); ++a) {
    const auto& st = h.world().state(a);
    msg::AgentState m;
    m.agent_id(h.world().spec(a).name);
    m.x(st.position.x);
    m.y(st.position.y);
    m.heading(st.heading);
    m.distance_m(st.distance);
    m.unsafe_steps(static_cast<std::uint32_t>(st.unsafe_steps));
    m.trapped(st.trapped);
    add(topics::state(m.agent_id()), "saegt::msg::AgentState", m, h.ticks() + 1, ns);
  }
}

void MissionRecording::time_step(const harness::MissionHarness& h,
                                 const std::vector<const harness::InProcessScout*>& scouts,
                                 const std::vector<const harness::InProcessRover*>& rovers) {
  const std::uint64_t ns = transport::to_ns(h.world().now_seconds());
  const bool first = first_step_;
  first_step_ = false;
  ++status_seq_;
  for (std::size_t i = 0; i < scouts.size(); ++i) {
    const auto& agent = scouts[i]->agent();
    const auto& mission = agent.mission();
    const std::string scout_id = h.world().spec(i).name;
    const core::Vec2 p = h.world().state(i).position;
    const std::uint64_t seq = agent.certificate_seq();
    const auto& goal = s_.scout_params(i).explorer.goal;
    if (first) {
      msg::MissionGoal g;
      g.agent_id(scout_id);
      g.has_goal(goal.has_value());
      if (goal) {
        g.goal().x(goal->x);
        g.goal().y(goal->y);
      }
      add(topics::kGoal, "saegt::msg::MissionGoal", g, 1 + i, ns);
    }
    std::vector<core::Vec2> at;  // a fleet's polygons: the components holding any agent
    for (std::size_t a = 0; a < h.world().agent_count(); ++a) {
      at.push_back(h.world().state(a).position);
    }
    transport::TimeStepMessages m = scouts.size() > 1
                                        ? transport::encode_time_step(mission, s_.grid, at, first)
                                        : transport::encode_time_step(mission, s_.grid, p, first);
    m.region.agent_id(scout_id);
    m.region.header(transport::make_header(mission_id_, seq, ns));
    transport::seal(m.region);
    // A keyframe or a delta against the last one, as the scout writes it over DDS.
    {
      const auto delta = deltas_[scout_id].encode(m.region);
      transport::RawSample r;
      r.cdr = delta ? transport::to_cdr(*delta) : transport::to_cdr(m.region);
      r.agent_id = scout_id;
      r.seq = seq;
      r.stamp_utc_ns = m.region.header().stamp_utc_ns();
      r.mission_id = mission_id_;
      if (delta) {
        rec_.add(topics::safe_region_delta(scout_id), "saegt::msg::SafeRegionDelta", r, ns);
      } else {
        rec_.add(topics::safe_region(scout_id), "saegt::msg::SafeRegion", r, ns);
      }
    }
    m.frontier.agent_id(scout_id);
    add(topics::frontier(scout_id), "saegt::msg::Frontier", m.frontier, seq, ns);
    m.subgoal.agent_id(scout_id);
    add(topics::subgoal(scout_id), "saegt::msg::Subgoal", m.subgoal, seq, ns);
    for (auto& tile : m.tiles) {
      tile.agent_id(scout_id);
      add(topics::map(scout_id), "saegt::msg::TraversabilityMap", tile, seq, ns);
    }
    msg::MissionStatus st = transport::encode_scout_status(agent, msg::MODE_EXPLORE, p,
                                                           core::Grid(s_.grid).resolution(), goal);
    st.agent_id(scout_id);
    add(topics::status(scout_id), "saegt::msg::MissionStatus", st, status_seq_, ns);
  }
  if (!rovers.empty()) ++rover_seq_;
  for (std::size_t j = 0; j < rovers.size(); ++j) {
    const std::size_t a = scouts.size() + j;
    if (a >= h.world().agent_count()) break;
    const std::string rover_id = h.world().spec(a).name;
    const auto& rm = rovers[j]->agent().mission();
    msg::RoverPlan plan = transport::encode_rover_plan(rm);
    plan.agent_id(rover_id);
    add(topics::plan(rover_id), "saegt::msg::RoverPlan", plan, rover_seq_, ns);
    msg::MissionStatus rs = transport::encode_rover_status(rm, h.world().state(a).position);
    rs.agent_id(rover_id);
    add(topics::status(rover_id), "saegt::msg::MissionStatus", rs, rover_seq_, ns);
  }
}

recording::Recorder& MissionRecording::finish() {
  rec_.finish();
  return rec_;
}

}  // namespace saegt::cli
