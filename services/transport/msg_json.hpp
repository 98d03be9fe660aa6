#pragma once
/// @file
/// JSON views of the wire messages (for `saegt-gs echo --json` and `record`), and readers that
/// deliver any known message type as JSON, chosen by the DDS type name seen in discovery.

#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "transport.hpp"

namespace saegt::transport {

nlohmann::json to_json(const msg::AgentState& m);
nlohmann::json to_json(const msg::Measurement& m);
nlohmann::json to_json(const msg::VelocityCommand& m);
nlohmann::json to_json(const msg::SafeRegion& m);
nlohmann::json to_json(const msg::SafeRegionDelta& m);
nlohmann::json to_json(const msg::TraversabilityMap& m);
nlohmann::json to_json(const msg::Frontier& m);
nlohmann::json to_json(const msg::Subgoal& m);
nlohmann::json to_json(const msg::MissionGoal& m);
nlohmann::json to_json(const msg::RoverPlan& m);
nlohmann::json to_json(const msg::MissionStatus& m);
nlohmann::json to_json(const msg::MissionEvent& m);
nlohmann::json to_json(const msg::ScoutHistory& m);

/// One received sample as JSON with its receive times.
struct JsonSample {
  nlohmann::json data;
  std::uint64_t receive_wall_ns = 0;
  std::uint64_t receive_monotonic_ns = 0;
};

/// A reader of one topic that yields JSON.
class JsonReader {
 public:
  virtual ~JsonReader() = default;
  virtual std::size_t take(std::vector<JsonSample>& out) = 0;
  virtual ReaderBase& base() = 0;
  virtual const std::string& type_name() const = 0;
};

/// DDS type names of the project ("saegt::msg::SafeRegion", ...).
std::vector<std::string> known_type_names();
/// The QoS role a reader of `type_name` uses (certificates for SafeRegion, MissionGoal and
/// ScoutHistory,
/// events for MissionEvent, streams otherwise).
Role role_for_type(const std::string& type_name);
/// A JSON reader for `topic` of type `type_name`; nullptr when the type is not one of ours.
std::unique_ptr<JsonReader> make_json_reader(Participant& participant, const std::string& topic,
                                             const std::string& type_name);

}  // namespace saegt::transport
