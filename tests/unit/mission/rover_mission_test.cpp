// RoverMission: WAIT until the goal is certified, plan, drive inside the certificate, HOLD when the
// scout is lost or the certificate is stale, resume, DONE at the goal.
#include "saegt/mission/rover_mission.hpp"

#include <gtest/gtest.h>

#include "saegt/core/error.hpp"
#include "saegt/mission/rover_agent.hpp"

namespace saegt::mission {
namespace {

using core::Vec2;

geometry::PolygonWithHoles box(double x1, double y1, bool with_hole) {
  geometry::PolygonWithHoles p;
  p.outer = {{0, 0}, {x1, 0}, {x1, y1}, {0, y1}};
  if (with_hole) p.holes.push_back({{8, 1}, {8, 3}, {10, 3}, {10, 1}});
  return p;
}

struct Sim {
  RoverParams params;
  core::Pose2 pose;
  double now = 0.0;
  std::shared_ptr<const RoverCertificate> cert;
  std::uint64_t seq = 0;
  void certify(geometry::PolygonWithHoles p) {
    cert = rover_certificate(params, {std::move(p)}, ++seq, now);
  }
};

RoverParams params() {
  RoverParams p;
  p.start = {1.0, 2.0};
  p.goal = {15.0, 2.0};
  p.radius = 0.3;
  p.planner.time_budget_s = 0.2;
  return p;
}

// Another agent in the way: the rover plans around it (the path keeps radius + margin +
// agent_margin from its body), and when the agent steps onto the path the shield stops the rover
// short of the agent's reach (its body grown by its speed x dt), the rover waits, then plans
// around it; its footprint never comes within the agent's reach.
TEST(RoverMission, AvoidsAnotherAgent) {
  Sim s;
  s.params = params();
  s.pose = {s.params.start, 0.0};
  s.certify(box(20, 4, false));
  RoverMission rover(s.params);
  core::AgentDisc scout{{6.0, 2.0}, 0.2, 0.5};
  double closest = 1e9;
  bool waited = false;
  for (int i = 0; i < 3000 && !rover.done(); ++i) {
    if (i == 40) scout.position = {s.pose.p.x + 1.2, s.pose.p.y};  // steps in front of it
    if (i == 200) scout.position = {12.0, 0.6};                    // and out of the way
    RoverInputs in{s.pose, s.now, true, s.cert};
    in.others = {scout};
    in.certificate_final = true;
    const auto cmd = rover.tick(in, 0.1);
    waited = waited || rover.reason() == "waiting for an agent to clear the way";
    const auto next = control::predict_unicycle(s.pose, cmd.v, cmd.omega, 0.1);
    ASSERT_TRUE(s.cert->shield->contains_capsule(s.pose.p, next.p));
    ASSERT_TRUE(
        planning::clear_of({scout}, s.params.radius, s.pose.p, next.p, scout.max_speed * 0.1))
        << "came within the agent's reach at step " << i;
    closest = std::min(closest, (next.p - scout.position).norm() - s.params.radius - 0.2);
    s.pose = next;
    s.now += 0.1;
  }
  EXPECT_TRUE(rover.done()) << rover.reason();
  EXPECT_TRUE(waited);
  EXPECT_GT(rover.agent_waits(), 0);
  EXPECT_GT(closest, 0.05);
  RoverParams bad = params();
  bad.agent_margin = -1;
  EXPECT_THROW(RoverMission{bad}, core::ConfigError);
}

TEST(RoverMission, WaitsPlansDrivesHoldsResumes) {
  Sim s;
  s.params = params();
  s.pose = {s.params.start, 0.0};
  RoverMission rover(s.params);
  // No certificate: WAIT.
  auto cmd = rover.tick({s.pose, s.now, true, nullptr}, 0.1);
  EXPECT_EQ(rover.state(), RoverState::kWait);
  EXPECT_EQ(cmd.v, 0.0);
  // The goal is not certified yet: WAIT.
  s.certify(box(10, 4, false));
  cmd = rover.tick({s.pose, s.now, true, s.cert}, 0.1);
  EXPECT_EQ(rover.state(), RoverState::kWait);
  EXPECT_EQ(rover.reason(), "goal not certified yet");
  // Certified: plan and drive around the hole.
  s.certify(box(20, 4, true));
  int held = 0;
  for (int i = 0; i < 2000 && !rover.done(); ++i) {
    const bool alive = !(i >= 50 && i < 80);  // the scout is lost for 3 s
    cmd = rover.tick({s.pose, s.now, alive, s.cert}, 0.1);
    if (!alive) {
      EXPECT_EQ(rover.state(), RoverState::kHold);
      EXPECT_EQ(rover.reason(), "scout lost");
      EXPECT_EQ(cmd.v, 0.0);
      ++held;
    }
    const auto next = control::predict_unicycle(s.pose, cmd.v, cmd.omega, 0.1);
    ASSERT_TRUE(s.cert->shield->contains_capsule(s.pose.p, next.p))
        << "left the certificate at step " << i;
    s.pose = next;
    s.now += 0.1;
    // Keep the certificate fresh (the scout publishes every few seconds).
    if (i % 20 == 0 && alive) s.certify(box(20, 4, true));
  }
  EXPECT_TRUE(rover.done());
  EXPECT_EQ(held, 30);
  EXPECT_EQ(rover.holds(), 1);
  EXPECT_LT((s.pose.p - s.params.goal).norm(), s.params.goal_tolerance + 1e-9);
  EXPECT_GE(rover.plans(), 1);
}

TEST(RoverMission, HoldsOnAStaleCertificate) {
  Sim s;
  s.params = params();
  s.params.stale_after_s = 2.0;
  s.pose = {s.params.start, 0.0};
  RoverMission rover(s.params);
  s.certify(box(20, 4, false));
  for (int i = 0; i < 25; ++i) {
    rover.tick({s.pose, s.now, true, s.cert}, 0.1);
    s.now += 0.1;
  }
  EXPECT_EQ(rover.state(), RoverState::kHold);
  EXPECT_EQ(rover.reason(), "certificate stale");
  s.certify(box(20, 4, false));
  const auto cmd = rover.tick({s.pose, s.now, true, s.cert}, 0.1);
  EXPECT_EQ(rover.state(), RoverState::kDrive);
  EXPECT_NE(cmd.v + cmd.omega, 0.0);
}

TEST(RoverMission, ApproachesTheNearestCertifiedPoint) {
  Sim s;
  s.params = params();
  s.params.approach_nearest = true;
  s.pose = {s.params.start, 0.0};
  RoverMission rover(s.params);
  s.certify(box(10, 4, false));
  for (int i = 0; i < 600; ++i) {
    const auto cmd = rover.tick({s.pose, s.now, true, s.cert}, 0.1);
    s.pose = control::predict_unicycle(s.pose, cmd.v, cmd.omega, 0.1);
    s.now += 0.1;
    if (i % 50 == 0) s.certify(box(10, 4, false));  // fresh, but no bigger
  }
  // At the box's end nearest to the goal (x = 10 - r - margin), waiting.
  EXPECT_NEAR(s.pose.p.x, 10.0 - 0.35, 0.1);
  EXPECT_EQ(rover.state(), RoverState::kWait);
}

TEST(RoverMission, StartOutsideIsReported) {
  Sim s;
  s.params = params();
  s.params.start = {0.1, 2.0};  // the footprint sticks out of the box
  s.pose = {s.params.start, 0.0};
  RoverMission rover(s.params);
  s.certify(box(20, 4, false));
  rover.tick({s.pose, s.now, true, s.cert}, 0.1);
  EXPECT_EQ(rover.state(), RoverState::kWait);
  EXPECT_EQ(rover.last_status(), planning::PlanStatus::kStartOutsideCertified);
}

TEST(RoverMission, RejectsBadParameters) {
  RoverParams p = params();
  p.radius = 0.0;
  EXPECT_THROW(RoverMission{p}, core::ConfigError);
  p = params();
  p.replan_gain = 1.0;
  EXPECT_THROW(RoverMission{p}, core::ConfigError);
}

// RoverAgent: the tick's certificate seq gates the answer; a current scout keeps the certificate
// fresh, a final one never goes stale, and a scout the simulator does not hear means HOLD.
TEST(RoverAgent, ReadinessFreshnessAndLiveliness) {
  Sim s;
  s.params = params();
  s.params.stale_after_s = 2.0;
  s.pose = {s.params.start, 0.0};
  RoverAgent a(s.params, 0.1);
  RoverTick t;
  t.pose = s.pose;
  t.scout_alive = true;
  EXPECT_TRUE(a.ready(t));  // certificate_seq 0: nothing to wait for
  t.certificate_seq = 1;
  EXPECT_FALSE(a.ready(t));
  s.certify(box(20, 4, false));
  a.offer(s.cert);
  EXPECT_TRUE(a.ready(t));
  a.offer(rover_certificate(s.params, {box(10, 4, false)}, 1, 0.0));  // not newer: ignored
  EXPECT_EQ(a.certificate(), s.cert);
  // Current: never stale however old the certificate.
  t.scout_current = true;
  for (int i = 0; i < 40; ++i) {
    t.now_s = 0.1 * i;
    a.step(t);
  }
  EXPECT_EQ(a.mission().state(), RoverState::kDrive);
  // Not current: stale after 2 s of sim time.
  t.scout_current = false;
  t.now_s = 6.0;
  a.step(t);
  EXPECT_EQ(a.mission().reason(), "certificate stale");
  ASSERT_TRUE(a.transition().has_value());
  EXPECT_TRUE(a.transition()->became_stale);
  EXPECT_EQ(a.transition()->text, "DRIVE -> HOLD (certificate stale)");
  // Final: never stale.
  t.scout_finished = true;
  t.now_s = 7.0;
  a.step(t);
  EXPECT_EQ(a.mission().state(), RoverState::kDrive);
  ASSERT_TRUE(a.transition().has_value());
  EXPECT_TRUE(a.transition()->became_fresh);
  a.step(t);
  EXPECT_FALSE(a.transition().has_value());
  // Not heard by the simulator, or not by the receiver itself: HOLD.
  t.scout_alive = false;
  a.step(t);
  EXPECT_EQ(a.mission().reason(), "scout lost");
  t.scout_alive = true;
  a.step(t, false);
  EXPECT_EQ(a.mission().reason(), "scout lost");
  const RoverCommand c = a.step(t, true);
  EXPECT_EQ(a.mission().state(), RoverState::kDrive);
  EXPECT_NE(c.v + c.omega, 0.0);
}

}  // namespace
}  // namespace saegt::mission
