// JSON views of the messages: fields by IDL name, non-finite numbers as strings.
#include "msg_json.hpp"

#include <gtest/gtest.h>

#include <limits>

namespace saegt::transport {
namespace {

TEST(MsgJson, StatusAndEventFields) {
  msg::MissionStatus st;
  st.agent_id("scout");
  st.header().seq(4);
  st.state("EXPLORE");
  st.iteration(9);
  st.distance_to_goal_m(std::numeric_limits<double>::quiet_NaN());
  const auto j = to_json(st);
  EXPECT_EQ(j["agent_id"], "scout");
  EXPECT_EQ(j["header"]["seq"], 4);
  EXPECT_EQ(j["iteration"], 9);
  EXPECT_EQ(j["distance_to_goal_m"], "nan");
  msg::MissionEvent e;
  e.code("scout_lost");
  e.count(2);
  EXPECT_EQ(to_json(e)["code"], "scout_lost");
  EXPECT_EQ(to_json(e)["count"], 2);
}

TEST(MsgJson, EveryTypeIsKnownWithARole) {
  const auto names = known_type_names();
  EXPECT_EQ(names.size(), 12u);
  EXPECT_EQ(role_for_type("saegt::msg::SafeRegion"), Role::kCertificate);
  EXPECT_EQ(role_for_type("saegt::msg::MissionGoal"), Role::kCertificate);
  EXPECT_EQ(role_for_type("saegt::msg::MissionEvent"), Role::kEvent);
  EXPECT_EQ(role_for_type("saegt::msg::AgentState"), Role::kStream);
}

}  // namespace
}  // namespace saegt::transport
