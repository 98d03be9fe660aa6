#pragma once
/// @file
/// The typed protocol's enumerations (idl/saegt_msgs.idl): to_string / from_string for each, and
/// the conversions from the algorithm's enums. Names are the enumerator without its prefix:
/// AgentMode and PlanStatus upper case ("DRIVE", "START_OUTSIDE_CERTIFIED"), MissionOutcome,
/// Severity and EventCode lower case ("reached_goal", "warn", "certificate_rejected"), as the
/// JSON tools and metrics.json spell them. from_string returns nullopt for an unknown name.
/// No Fast DDS headers (the generated enums need only Fast CDR).

#include <optional>
#include <string>

#include "saegt/mission/rover_mission.hpp"
#include "saegt/mission/scout_mission.hpp"
#include "saegt/planning/global_planner.hpp"
#include "saegt_msgs.h"

namespace saegt::transport {

const char* to_string(msg::AgentMode v);
const char* to_string(msg::MissionOutcome v);
const char* to_string(msg::PlanStatus v);
const char* to_string(msg::Severity v);
const char* to_string(msg::EventCode v);

std::optional<msg::AgentMode> agent_mode_from_string(const std::string& s);
std::optional<msg::MissionOutcome> outcome_from_string(const std::string& s);
std::optional<msg::PlanStatus> plan_status_from_string(const std::string& s);
std::optional<msg::Severity> severity_from_string(const std::string& s);
std::optional<msg::EventCode> event_code_from_string(const std::string& s);

/// The algorithm's enums on the wire.
msg::MissionOutcome to_msg(mission::Outcome outcome);
msg::AgentMode to_msg(mission::RoverState state);
msg::PlanStatus to_msg(planning::PlanStatus status);

/// Whether a received enum value is one the IDL defines (a sender may put any 32-bit value).
bool valid(msg::AgentMode v);
bool valid(msg::MissionOutcome v);
bool valid(msg::PlanStatus v);
bool valid(msg::Severity v);
bool valid(msg::EventCode v);

}  // namespace saegt::transport
