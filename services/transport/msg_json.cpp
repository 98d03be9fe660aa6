#include "msg_json.hpp"

#include <cmath>
#include <functional>
#include <map>

#include "protocol.hpp"

namespace saegt::transport {

using nlohmann::json;

namespace {

json num(double v) {
  if (std::isfinite(v)) return v;
  return std::isnan(v) ? json("nan") : json(v > 0 ? "inf" : "-inf");
}
json header(const msg::MsgHeader& h) {
  return {{"mission_id", h.mission_id()},
          {"frame_id", h.frame_id()},
          {"seq", h.seq()},
          {"sim_time_ns", h.sim_time_ns()},
          {"stamp_ns", h.stamp_ns()},
          {"stamp_utc_ns", h.stamp_utc_ns()}};
}
json reasons(const std::vector<msg::ReasonCount>& rs) {
  json o = json::object();
  for (const auto& r : rs) o[r.reason()] = r.count();
  return o;
}
json point(const msg::Point2& p) {
  return json::array({num(p.x()), num(p.y())});
}
json points(const std::vector<msg::Point2>& ps) {
  json a = json::array();
  for (const auto& p : ps) a.push_back(point(p));
  return a;
}
json grid(const msg::GridGeometry& g) {
  return {{"origin", {num(g.origin_x()), num(g.origin_y())}},
          {"resolution", num(g.resolution())},
          {"nx", g.nx()},
          {"ny", g.ny()}};
}

}  // namespace

json to_json(const msg::AgentState& m) {
  return {{"agent_id", m.agent_id()},
          {"header", header(m.header())},
          {"position", {num(m.x()), num(m.y())}},
          {"heading", num(m.heading())},
          {"velocity", {num(m.vx()), num(m.vy())}},
          {"distance_m", num(m.distance_m())},
          {"unsafe_steps", m.unsafe_steps()},
          {"trapped", m.trapped()},
          {"pending_measurements", m.pending_measurements()},
          {"others",
           [&] {
             json o = json::array();
             for (const auto& d : m.others()) {
               o.push_back({{"position", {num(d.x()), num(d.y())}},
                            {"radius", num(d.radius())},
                            {"max_speed", num(d.max_speed())},
                            {"precedes", d.precedes()}});
             }
             return o;
           }()},
          {"fleet_time_step", m.fleet_time_step()},
          {"claims", [&] {
             json o = json::array();
             for (const auto& c : m.claims()) {
               o.push_back({{"position", {num(c.x()), num(c.y())}}, {"precedes", c.precedes()}});
             }
             return o;
           }()}};
}

json to_json(const msg::Measurement& m) {
  json r = json::array();
  for (const auto& x : m.readings()) r.push_back({num(x.x()), num(x.y()), num(x.value())});
  return {{"agent_id", m.agent_id()},
          {"header", header(m.header())},
          {"bootstrap", m.bootstrap()},
          {"readings", std::move(r)}};
}

json to_json(const msg::VelocityCommand& m) {
  return {{"agent_id", m.agent_id()},
          {"header", header(m.header())},
          {"velocity", {num(m.vx()), num(m.vy())}},
          {"omega", num(m.omega())},
          {"measure", m.measure()},
          {"done", m.done()},
          {"certificate_seq", m.certificate_seq()},
          {"closes", m.closes()},
          {"claim",
           m.has_claim() ? json::array({num(m.claim().x()), num(m.claim().y())}) : json(nullptr)}};
}

json to_json(const msg::SafeRegion& m) {
  json polys = json::array();
  for (const auto& p : m.polygons()) {
    json holes = json::array();
    for (const auto& h : p.holes()) holes.push_back(points(h.points()));
    polys.push_back({{"outer", points(p.outer().points())}, {"holes", std::move(holes)}});
  }
  return {{"agent_id", m.agent_id()},
          {"header", header(m.header())},
          {"epoch", m.epoch()},
          {"iteration", m.iteration()},
          {"grid", grid(m.grid())},
          {"beta", num(m.beta())},
          {"lipschitz", num(m.lipschitz())},
          {"h", num(m.h())},
          {"measurement_count", m.measurement_count()},
          {"safe_runs", m.safe_runs()},
          {"disc_runs", m.disc_runs()},
          {"radius_quantum_m", num(m.radius_quantum_m())},
          {"radii", m.radii()},
          {"polygons", std::move(polys)},
          {"crc32", m.crc32()}};
}

json to_json(const msg::SafeRegionDelta& m) {
  return {{"agent_id", m.agent_id()},
          {"header", header(m.header())},
          {"base_seq", m.base_seq()},
          {"base_crc32", m.base_crc32()},
          {"epoch", m.epoch()},
          {"iteration", m.iteration()},
          {"measurement_count", m.measurement_count()},
          {"changed_runs", m.changed_runs()},
          {"flags", m.flags()},
          {"radii", m.radii()},
          {"labels", m.labels()},
          {"polygon_count", m.polygon_count()},
          {"region_crc32", m.region_crc32()},
          {"crc32", m.crc32()}};
}

json to_json(const msg::TraversabilityMap& m) {
  return {{"agent_id", m.agent_id()},
          {"tile_id", m.tile_id()},
          {"header", header(m.header())},
          {"grid", grid(m.grid())},
          {"tile_size", m.tile_size()},
          {"tile_origin_cell", {m.tile_ix0(), m.tile_iy0()}},
          {"tile_cells", {m.tile_nx(), m.tile_ny()}},
          {"value_offset", num(m.value_offset())},
          {"value_scale", num(m.value_scale())},
          {"mean", m.mean()},
          {"lower", m.lower()},
          {"upper", m.upper()}};
}

json to_json(const msg::Frontier& m) {
  return {{"agent_id", m.agent_id()},
          {"header", header(m.header())},
          {"epoch", m.epoch()},
          {"cells", m.cells()},
          {"expansion", m.expansion()}};
}

json to_json(const msg::Subgoal& m) {
  return {{"agent_id", m.agent_id()}, {"header", header(m.header())}, {"iteration", m.iteration()},
          {"valid", m.valid()},       {"is_goal", m.is_goal()},       {"target", point(m.target())},
          {"path", points(m.path())}};
}

json to_json(const msg::MissionGoal& m) {
  return {{"agent_id", m.agent_id()},
          {"header", header(m.header())},
          {"has_goal", m.has_goal()},
          {"goal", point(m.goal())},
          {"tolerance_m", num(m.tolerance_m())}};
}

json to_json(const msg::RoverPlan& m) {
  return {{"agent_id", m.agent_id()},
          {"header", header(m.header())},
          {"status", to_string(m.status())},
          {"certificate_seq", m.certificate_seq()},
          {"path", points(m.path())}};
}

json to_json(const msg::MissionStatus& m) {
  return {{"agent_id", m.agent_id()},
          {"header", header(m.header())},
          {"state", to_string(m.state())},
          {"outcome", to_string(m.outcome())},
          {"detail", m.detail()},
          {"iteration", m.iteration()},
          {"time_steps", m.time_steps()},
          {"measurements", m.measurements()},
          {"certified_area_m2", num(m.certified_area_m2())},
          {"distance_to_goal_m", num(m.distance_to_goal_m())},
          {"position", {num(m.x()), num(m.y())}},
          {"shield_activations", m.shield_activations()},
          {"controller_fallbacks", m.controller_fallbacks()},
          {"fallback_reasons", reasons(m.fallback_reasons())},
          {"error_code", m.error_code()},
          {"rejected_messages", m.rejected_messages()},
          {"plans", m.plans()},
          {"replans", m.replans()},
          {"holds", m.holds()},
          {"agent_waits", m.agent_waits()},
          {"give_ways", m.give_ways()},
          {"reference_path_m", num(m.reference_path_m())},
          {"straight_legs", m.straight_legs()},
          {"excursions", m.excursions()},
          {"retargets", m.retargets()},
          {"give_ways", m.give_ways()},
          {"step_compute_ms",
           {{"median", num(m.step_compute_ms_median())},
            {"p95", num(m.step_compute_ms_p95())},
            {"max", num(m.step_compute_ms_max())}}}};
}

json to_json(const msg::MissionEvent& m) {
  return {{"agent_id", m.agent_id()},
          {"header", header(m.header())},
          {"severity", to_string(m.severity())},
          {"code", to_string(m.code())},
          {"text", m.text()},
          {"count", m.count()}};
}

json to_json(const msg::ScoutHistory& m) {
  json r = json::array();
  for (const auto& t : m.readings()) {
    json rs = json::array();
    for (const auto& x : t.readings()) rs.push_back({num(x.x()), num(x.y()), num(x.value())});
    r.push_back({{"tick", t.tick()}, {"readings", std::move(rs)}});
  }
  return {{"agent_id", m.agent_id()},
          {"header", header(m.header())},
          {"bootstrap", m.bootstrap()},
          {"positions", points(m.positions())},
          {"readings", std::move(r)}};
}

namespace {

template <typename T>
class TypedJsonReader final : public JsonReader {
 public:
  TypedJsonReader(Participant& p, const std::string& topic, std::string type, Role role)
      : reader_(p, topic, role), type_(std::move(type)) {}
  std::size_t take(std::vector<JsonSample>& out) override {
    buffer_.clear();
    const std::size_t n = reader_.take(buffer_);
    for (const auto& s : buffer_) {
      out.push_back({to_json(s.data), s.receive_wall_ns, s.receive_monotonic_ns});
    }
    return n;
  }
  ReaderBase& base() override { return reader_; }
  const std::string& type_name() const override { return type_; }

 private:
  Reader<T> reader_;
  std::string type_;
  std::vector<Sample<T>> buffer_;
};

using Factory = std::function<std::unique_ptr<JsonReader>(Participant&, const std::string&, Role)>;

const std::map<std::string, Factory>& factories() {
  static const std::map<std::string, Factory> f = [] {
    std::map<std::string, Factory> m;
    auto add = [&m](const std::string& name, auto tag) {
      using T = decltype(tag);
      m[name] = [name](Participant& p, const std::string& topic, Role role) {
        return std::unique_ptr<JsonReader>(new TypedJsonReader<T>(p, topic, name, role));
      };
    };
    add("saegt::msg::AgentState", msg::AgentState{});
    add("saegt::msg::Measurement", msg::Measurement{});
    add("saegt::msg::VelocityCommand", msg::VelocityCommand{});
    add("saegt::msg::SafeRegion", msg::SafeRegion{});
    add("saegt::msg::SafeRegionDelta", msg::SafeRegionDelta{});
    add("saegt::msg::TraversabilityMap", msg::TraversabilityMap{});
    add("saegt::msg::Frontier", msg::Frontier{});
    add("saegt::msg::Subgoal", msg::Subgoal{});
    add("saegt::msg::MissionGoal", msg::MissionGoal{});
    add("saegt::msg::RoverPlan", msg::RoverPlan{});
    add("saegt::msg::MissionStatus", msg::MissionStatus{});
    add("saegt::msg::MissionEvent", msg::MissionEvent{});
    add("saegt::msg::ScoutHistory", msg::ScoutHistory{});
    return m;
  }();
  return f;
}

}  // namespace

std::vector<std::string> known_type_names() {
  std::vector<std::string> names;
  for (const auto& [name, f] : factories()) names.push_back(name);
  return names;
}

Role role_for_type(const std::string& type_name) {
  if (type_name == "saegt::msg::SafeRegion" || type_name == "saegt::msg::MissionGoal" ||
      type_name == "saegt::msg::ScoutHistory") {
    return Role::kCertificate;
  }
  if (type_name == "saegt::msg::MissionEvent") return Role::kEvent;
  return Role::kStream;
}

std::unique_ptr<JsonReader> make_json_reader(Participant& participant, const std::string& topic,
                                             const std::string& type_name) {
  const auto it = factories().find(type_name);
  if (it == factories().end()) return nullptr;
  return it->second(participant, topic, role_for_type(type_name));
}

}  // namespace saegt::transport
