// The lockstep protocol's conversions round-trip, and every enum's names round-trip.
#include "protocol.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "codec.hpp"
#include "intake.hpp"

namespace saegt::transport {
namespace {

TEST(Protocol, EveryEnumNameRoundTrips) {
  for (std::uint32_t i = 0; i <= msg::MODE_ERROR; ++i) {
    const auto v = static_cast<msg::AgentMode>(i);
    EXPECT_TRUE(valid(v));
    EXPECT_EQ(agent_mode_from_string(to_string(v)), v);
  }
  for (std::uint32_t i = 0; i <= msg::OUTCOME_STOPPED; ++i) {
    const auto v = static_cast<msg::MissionOutcome>(i);
    EXPECT_EQ(outcome_from_string(to_string(v)), v);
  }
  for (std::uint32_t i = 0; i <= msg::PLAN_TIMEOUT; ++i) {
    const auto v = static_cast<msg::PlanStatus>(i);
    EXPECT_EQ(plan_status_from_string(to_string(v)), v);
  }
  for (std::uint32_t i = 0; i <= msg::SEVERITY_ERROR; ++i) {
    const auto v = static_cast<msg::Severity>(i);
    EXPECT_EQ(severity_from_string(to_string(v)), v);
  }
  for (std::uint32_t i = 0; i <= msg::EVENT_SIM_LOST; ++i) {
    const auto v = static_cast<msg::EventCode>(i);
    EXPECT_EQ(event_code_from_string(to_string(v)), v);
  }
  EXPECT_FALSE(valid(static_cast<msg::AgentMode>(99)));
  EXPECT_STREQ(to_string(static_cast<msg::EventCode>(99)), "?");
  EXPECT_FALSE(agent_mode_from_string("drive").has_value());
}

TEST(Protocol, DomainEnumsMapOntoTheWire) {
  EXPECT_STREQ(to_string(to_msg(mission::Outcome::kReachedGoal)),
               mission::to_string(mission::Outcome::kReachedGoal));
  EXPECT_STREQ(to_string(to_msg(mission::Outcome::kIterationLimit)),
               mission::to_string(mission::Outcome::kIterationLimit));
  EXPECT_STREQ(to_string(to_msg(mission::RoverState::kHold)),
               mission::to_string(mission::RoverState::kHold));
  EXPECT_STREQ(to_string(to_msg(planning::PlanStatus::kNoValidPath)),
               planning::to_string(planning::PlanStatus::kNoValidPath));
}

TEST(Codec, ScoutTickRoundTrips) {
  mission::ScoutTick t;
  t.tick = 12;
  t.position = {1.5, -2.25};
  t.now_s = to_seconds(1'200'000'000);  // sim times are whole nanoseconds
  t.readings = {{{1.5, -2.25}, 0.75}, {{1.0, 1.0}, -3.0}};
  t.bootstrap = true;
  const ScoutTickMessages m = encode_scout_tick("scout", "m/seed=1", t);
  EXPECT_EQ(m.state.header().seq(), 12u);
  EXPECT_EQ(m.state.header().sim_time_ns(), 1'200'000'000u);
  EXPECT_EQ(m.state.header().frame_id(), "map");
  EXPECT_EQ(m.state.pending_measurements(), 2u);
  ASSERT_TRUE(m.readings.has_value());
  const mission::ScoutTick d = decode_scout_tick(m.state, &*m.readings);
  EXPECT_EQ(d.tick, t.tick);
  EXPECT_EQ(d.position.x, t.position.x);
  EXPECT_EQ(d.position.y, t.position.y);
  EXPECT_EQ(d.now_s, t.now_s);
  ASSERT_EQ(d.readings.size(), 2u);
  EXPECT_EQ(d.readings[1].position.y, 1.0);
  EXPECT_EQ(d.readings[1].value, -3.0);
  EXPECT_TRUE(d.bootstrap);
  t.readings.clear();
  EXPECT_FALSE(encode_scout_tick("scout", "m", t).readings.has_value());
}

TEST(Codec, RoverTickRoundTrips) {
  mission::RoverTick t;
  t.tick = 7;
  t.pose = {{3.0, 4.0}, 0.5};
  t.now_s = to_seconds(700'000'000);
  t.certificate_seq = 41;
  t.scout_alive = true;
  t.scout_current = false;
  t.scout_finished = true;
  const mission::RoverTick d = decode_rover_tick(encode_rover_tick("rover", "m", t));
  EXPECT_EQ(d.tick, 7u);
  EXPECT_EQ(d.pose.p.x, 3.0);
  EXPECT_EQ(d.pose.theta, 0.5);
  EXPECT_EQ(d.now_s, t.now_s);
  EXPECT_EQ(d.certificate_seq, 41u);
  EXPECT_TRUE(d.scout_alive);
  EXPECT_FALSE(d.scout_current);
  EXPECT_TRUE(d.scout_finished);
}

// The other agents ride on every tick; a tick whose discs are not finite, or have a negative
// radius or speed, is refused by the intake check (naming others[i]) before anything uses it.
TEST(Codec, OtherAgentsRoundTripAndBadDiscsAreRefused) {
  mission::RoverTick t;
  t.pose = {{3.0, 4.0}, 0.5};
  t.others = {{{1.0, 2.0}, 0.2, 0.5}, {{5.0, 6.0}, 0.3, 0.0}};
  msg::AgentState st = encode_rover_tick("rover", "m", t);
  const mission::RoverTick d = decode_rover_tick(st);
  ASSERT_EQ(d.others.size(), 2u);
  EXPECT_EQ(d.others[1].position.y, 6.0);
  EXPECT_EQ(d.others[0].radius, 0.2);
  EXPECT_EQ(d.others[0].max_speed, 0.5);
  const core::Grid grid(core::GridParams{10, 10, 1.0, {0.0, 0.0}});
  EXPECT_FALSE(invalid_state(st, grid).has_value());
  st.others()[1].radius(-0.1);
  ASSERT_TRUE(invalid_state(st, grid).has_value());
  EXPECT_NE(invalid_state(st, grid)->find("others[1]"), std::string::npos);
  st.others()[1].radius(0.3);
  st.others()[0].x(std::numeric_limits<double>::quiet_NaN());
  EXPECT_TRUE(invalid_state(st, grid).has_value());
  mission::ScoutTick s;
  s.position = {2.0, 2.0};
  s.others = t.others;
  EXPECT_EQ(decode_scout_tick(encode_scout_tick("scout", "m", s).state, nullptr).others.size(), 2u);
}

TEST(Codec, AnswersRoundTrip) {
  mission::ScoutAnswer a;
  a.velocity = {0.25, -0.5};
  a.measure = true;
  a.certificate_seq = 9;
  const msg::VelocityCommand c = encode_answer("scout", "m", 3, 0.3, a);
  EXPECT_EQ(c.header().seq(), 3u);
  const mission::ScoutAnswer d = decode_answer(c, 8);
  EXPECT_EQ(d.velocity.x, 0.25);
  EXPECT_EQ(d.velocity.y, -0.5);
  EXPECT_TRUE(d.measure);
  EXPECT_FALSE(d.done);
  EXPECT_EQ(d.certificate_seq, 9u);
  EXPECT_TRUE(d.time_step);
  EXPECT_FALSE(decode_answer(c, 9).time_step);
  a.done = true;  // a done answer carries no motion
  const mission::ScoutAnswer e = decode_answer(encode_answer("scout", "m", 4, 0.4, a), 9);
  EXPECT_TRUE(e.done);
  EXPECT_EQ(e.velocity.x, 0.0);
  EXPECT_FALSE(e.measure);
  const msg::VelocityCommand r = encode_rover_command("rover", "m", 5, 0.5, {0.4, -0.1}, false, 17);
  EXPECT_EQ(r.vx(), 0.4);
  EXPECT_EQ(r.omega(), -0.1);
  EXPECT_EQ(r.certificate_seq(), 17u);
}

TEST(Codec, HistoryAndReasonsRoundTrip) {
  mission::ScoutHistory h;
  h.next_tick = 2;
  h.bootstrap = true;
  h.positions = {{0, 0}, {0.1, 0}, {0.2, 0}};
  h.readings[0] = {{{0, 0}, 1.0}, {{0.05, 0}, 2.0}};
  h.readings[2] = {{{0.2, 0}, 3.0}};
  h.others[1] = {{{1.5, 2.5}, 0.3, 0.4}};
  h.others[2] = {};  // the other agent is gone from tick 2 on
  const mission::ScoutHistory d = decode_history(encode_history("scout", "m", 0.2, h));
  ASSERT_EQ(d.others.size(), 2u);
  ASSERT_EQ(d.others.at(1).size(), 1u);
  EXPECT_EQ(d.others.at(1)[0].position.y, 2.5);
  EXPECT_EQ(d.others.at(1)[0].radius, 0.3);
  EXPECT_EQ(d.others.at(1)[0].max_speed, 0.4);
  EXPECT_TRUE(d.others.at(2).empty());
  EXPECT_EQ(d.next_tick, 2u);
  EXPECT_TRUE(d.bootstrap);
  ASSERT_EQ(d.positions.size(), 3u);
  EXPECT_EQ(d.positions[2].x, 0.2);
  ASSERT_EQ(d.readings.size(), 2u);
  EXPECT_EQ(d.readings.at(0).size(), 2u);
  EXPECT_EQ(d.readings.at(2)[0].value, 3.0);
  const std::map<std::string, long> reasons{{"det_dh", 2}, {"stall", 5}};
  const auto wire = encode_reasons(reasons);
  ASSERT_EQ(wire.size(), 2u);
  EXPECT_EQ(wire[0].reason(), "det_dh");  // sorted by reason
  EXPECT_EQ(decode_reasons(wire), reasons);
}

TEST(Codec, TimesConvertToNanoseconds) {
  EXPECT_EQ(to_ns(0.1), 100'000'000u);
  EXPECT_EQ(to_ns(-1.0), 0u);
  EXPECT_EQ(to_seconds(to_ns(258.8)), 258.8);
}

}  // namespace
}  // namespace saegt::transport
