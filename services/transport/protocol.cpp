#include "protocol.hpp"

#include <array>
#include <cstdint>

namespace saegt::transport {

namespace {

constexpr std::array<const char*, 8> kModes{"RUNNING", "EXPLORE", "WAIT",    "DRIVE",
                                            "HOLD",    "DONE",    "STOPPED", "ERROR"};
constexpr std::array<const char*, 9> kOutcomes{"running",         "reached_goal", "no_frontier",
                                               "iteration_limit", "no_path",      "time_limit",
                                               "trapped",         "agent_lost",   "stopped"};
constexpr std::array<const char*, 7> kPlans{
    "NONE",          "HOLD",   "SUCCEEDED", "START_OUTSIDE_CERTIFIED", "GOAL_OUTSIDE_CERTIFIED",
    "NO_VALID_PATH", "TIMEOUT"};
constexpr std::array<const char*, 3> kSeverities{"info", "warn", "error"};
constexpr std::array<const char*, 17> kEvents{
    "started",           "mission_end",       "agent_lost",       "agent_back",
    "rejoined",          "scout_lost",        "scout_back",       "certificate_rejected",
    "certificate_stale", "certificate_fresh", "command_rejected", "input_rejected",
    "goal_rejected",     "rover_state",       "internal_error",   "security_denied",
    "sim_lost"};

template <typename E, std::size_t N>
const char* name(const std::array<const char*, N>& names, E v) {
  const auto i = static_cast<std::uint32_t>(v);
  return i < N ? names[i] : "?";
}

template <typename E, std::size_t N>
std::optional<E> parse(const std::array<const char*, N>& names, const std::string& s) {
  for (std::size_t i = 0; i < N; ++i) {
    if (s == names[i]) return static_cast<E>(i);
  }
  return std::nullopt;
}

}  // namespace

const char* to_string(msg::AgentMode v) {
  return name(kModes, v);
}
const char* to_string(msg::MissionOutcome v) {
  return name(kOutcomes, v);
}
const char* to_string(msg::PlanStatus v) {
  return name(kPlans, v);
}
const char* to_string(msg::Severity v) {
  return name(kSeverities, v);
}
const char* to_string(msg::EventCode v) {
  return name(kEvents, v);
}

std::optional<msg::AgentMode> agent_mode_from_string(const std::string& s) {
  return parse<msg::AgentMode>(kModes, s);
}
std::optional<msg::MissionOutcome> outcome_from_string(const std::string& s) {
  return parse<msg::MissionOutcome>(kOutcomes, s);
}
std::optional<msg::PlanStatus> plan_status_from_string(const std::string& s) {
  return parse<msg::PlanStatus>(kPlans, s);
}
std::optional<msg::Severity> severity_from_string(const std::string& s) {
  return parse<msg::Severity>(kSeverities, s);
}
std::optional<msg::EventCode> event_code_from_string(const std::string& s) {
  return parse<msg::EventCode>(kEvents, s);
}

bool valid(msg::AgentMode v) {
  return static_cast<std::uint32_t>(v) < kModes.size();
}
bool valid(msg::MissionOutcome v) {
  return static_cast<std::uint32_t>(v) < kOutcomes.size();
}
bool valid(msg::PlanStatus v) {
  return static_cast<std::uint32_t>(v) < kPlans.size();
}
bool valid(msg::Severity v) {
  return static_cast<std::uint32_t>(v) < kSeverities.size();
}
bool valid(msg::EventCode v) {
  return static_cast<std::uint32_t>(v) < kEvents.size();
}

msg::MissionOutcome to_msg(mission::Outcome o) {
  switch (o) {
    case mission::Outcome::kRunning:
      return msg::OUTCOME_RUNNING;
    case mission::Outcome::kReachedGoal:
      return msg::OUTCOME_REACHED_GOAL;
    case mission::Outcome::kNoFrontier:
      return msg::OUTCOME_NO_FRONTIER;
    case mission::Outcome::kIterationLimit:
      return msg::OUTCOME_ITERATION_LIMIT;
    case mission::Outcome::kNoPath:
      return msg::OUTCOME_NO_PATH;
  }
  return msg::OUTCOME_RUNNING;
}

msg::AgentMode to_msg(mission::RoverState s) {
  switch (s) {
    case mission::RoverState::kWait:
      return msg::MODE_WAIT;
    case mission::RoverState::kDrive:
      return msg::MODE_DRIVE;
    case mission::RoverState::kHold:
      return msg::MODE_HOLD;
    case mission::RoverState::kDone:
      return msg::MODE_DONE;
  }
  return msg::MODE_WAIT;
}

msg::PlanStatus to_msg(planning::PlanStatus s) {
  switch (s) {
    case planning::PlanStatus::kSucceeded:
      return msg::PLAN_SUCCEEDED;
    case planning::PlanStatus::kStartOutsideCertified:
      return msg::PLAN_START_OUTSIDE_CERTIFIED;
    case planning::PlanStatus::kGoalOutsideCertified:
      return msg::PLAN_GOAL_OUTSIDE_CERTIFIED;
    case planning::PlanStatus::kNoValidPath:
      return msg::PLAN_NO_VALID_PATH;
    case planning::PlanStatus::kTimeout:
      return msg::PLAN_TIMEOUT;
  }
  return msg::PLAN_NONE;
}

}  // namespace saegt::transport
