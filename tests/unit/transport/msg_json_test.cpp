// JSON views of the messages: fields by IDL name, non-finite numbers as strings.
#include "msg_json.hpp"

#include "service.hpp"

#include <gtest/gtest.h>

#include <limits>

namespace saegt::transport {
namespace {

TEST(MsgJson, StatusAndEventFields) {
  msg::MissionStatus st;
  st.agent_id("scout");
  st.header().seq(4);
  st.state(msg::MODE_EXPLORE);
  st.outcome(msg::OUTCOME_REACHED_GOAL);
  st.detail("why");
  msg::ReasonCount rc;
  rc.reason("stall");
  rc.count(3);
  st.fallback_reasons().push_back(rc);
  st.header(make_header("m/seed=1", 4, 0));
  st.iteration(9);
  st.distance_to_goal_m(std::numeric_limits<double>::quiet_NaN());
  const auto j = to_json(st);
  EXPECT_EQ(j["agent_id"], "scout");
  EXPECT_EQ(j["header"]["seq"], 4);
  EXPECT_EQ(j["iteration"], 9);
  EXPECT_EQ(j["distance_to_goal_m"], "nan");
  EXPECT_EQ(j["state"], "EXPLORE");
  EXPECT_EQ(j["outcome"], "reached_goal");
  EXPECT_EQ(j["detail"], "why");
  EXPECT_EQ(j["fallback_reasons"]["stall"], 3);
  EXPECT_EQ(j["header"]["frame_id"], "map");
  EXPECT_GT(j["header"]["stamp_utc_ns"].get<std::uint64_t>(), 1'600'000'000'000'000'000ULL);
  msg::MissionEvent e;
  e.code(msg::EVENT_SCOUT_LOST);
  e.severity(msg::SEVERITY_ERROR);
  e.count(2);
  EXPECT_EQ(to_json(e)["code"], "scout_lost");
  EXPECT_EQ(to_json(e)["count"], 2);
  EXPECT_EQ(to_json(e)["severity"], "error");
}

TEST(MsgJson, EveryTypeIsKnownWithARole) {
  const auto names = known_type_names();
  EXPECT_EQ(names.size(), 13u);
  EXPECT_EQ(role_for_type("saegt::msg::SafeRegion"), Role::kCertificate);
  EXPECT_EQ(role_for_type("saegt::msg::SafeRegionDelta"), Role::kStream);  // KEEP_LAST 8
  EXPECT_EQ(role_for_type("saegt::msg::MissionGoal"), Role::kCertificate);
  EXPECT_EQ(role_for_type("saegt::msg::MissionEvent"), Role::kEvent);
  EXPECT_EQ(role_for_type("saegt::msg::AgentState"), Role::kStream);
}

}  // namespace
}  // namespace saegt::transport
