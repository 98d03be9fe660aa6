#pragma once
/// @file
/// Topic names and their QoS roles (README "DDS topics"). Names are `saegt/<agent>/<name>`.

#include <string>

#include "transport.hpp"

namespace saegt::transport::topics {

// Written by saegt-sim.
inline std::string state(const std::string& agent) {
  return "saegt/" + agent + "/state";
}
inline std::string measurement(const std::string& agent) {
  return "saegt/" + agent + "/measurement";
}
inline const std::string kGoal = "saegt/mission/goal";
inline std::string history(const std::string& agent) {
  return "saegt/" + agent + "/history";
}
// Written by each agent's process.
inline std::string cmd_vel(const std::string& agent) {
  return "saegt/" + agent + "/cmd_vel";
}
inline std::string status(const std::string& agent) {
  return "saegt/" + agent + "/status";
}
inline std::string events(const std::string& agent) {
  return "saegt/" + agent + "/events";
}
// Written by saegt-scout.
inline std::string safe_region(const std::string& agent) {
  return "saegt/" + agent + "/safe_region";
}
/// Certificates as deltas against the last keyframe on safe_region (region_delta.hpp).
inline std::string safe_region_delta(const std::string& agent) {
  return "saegt/" + agent + "/safe_region_delta";
}
inline std::string map(const std::string& agent) {
  return "saegt/" + agent + "/map";
}
inline std::string frontier(const std::string& agent) {
  return "saegt/" + agent + "/frontier";
}
inline std::string subgoal(const std::string& agent) {
  return "saegt/" + agent + "/subgoal";
}
// Written by saegt-rover.
inline std::string plan(const std::string& agent) {
  return "saegt/" + agent + "/plan";
}

}  // namespace saegt::transport::topics
