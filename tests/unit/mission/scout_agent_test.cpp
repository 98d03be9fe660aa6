// mission::ScoutAgent: the scout as a lockstep agent (bootstrap, certificate numbering, replay).
#include "saegt/mission/scout_agent.hpp"

#include <gtest/gtest.h>

#include <functional>
#include <limits>
#include <random>

#include "flat_world.hpp"

namespace saegt::mission {
namespace {

using core::Vec2;
using mission::Outcome;

struct World : test::FlatWorld {
  ScoutAgent make() const { return ScoutAgent(grid, params, {start_cell}, start, 0.1); }
};

// Drives an agent like the harness does; returns the history of what it was told, and its
// answers.
struct Walk {
  ScoutHistory history;
  std::vector<ScoutAnswer> answers;
};
using Others = std::function<std::vector<core::AgentDisc>(int tick)>;
Walk drive(ScoutAgent& a, int max_ticks, const Others& others = nullptr) {
  Walk r;
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 10.0);
  Vec2 pos = World{}.start;
  ScoutTick t;
  t.position = pos;
  t.readings = {{pos, 1500.0 + noise(rng)}, {pos + Vec2{0.1, 0.0}, 1500.0 + noise(rng)}};
  t.bootstrap = true;
  r.history.bootstrap = true;
  for (int k = 0; k < max_ticks; ++k) {
    t.tick = static_cast<std::uint64_t>(k);
    t.now_s = 0.1 * k;
    r.history.positions.push_back(t.position);
    if (!t.readings.empty()) r.history.readings[t.tick] = t.readings;
    if (others) {
      t.others = others(k);
      const auto& last = r.history.others;
      if (last.empty()
              ? !t.others.empty()
              : last.rbegin()->second.size() != t.others.size() ||
                    (!t.others.empty() &&
                     (last.rbegin()->second[0].position - t.others[0].position).norm() > 0.0)) {
        r.history.others[t.tick] = t.others;
      }
    }
    const ScoutAnswer ans = a.step(t);
    r.answers.push_back(ans);
    if (ans.done) break;
    t.position = t.position + ans.velocity * 0.1;
    t.readings.clear();
    t.bootstrap = false;
    if (ans.measure) t.readings.push_back({t.position, 1500.0 + noise(rng)});
  }
  return r;
}

TEST(ScoutAgent, NumbersCertificatesOnePerTimeStep) {
  const World w;
  ScoutAgent a = w.make();
  const Walk r = drive(a, 100000);
  ASSERT_TRUE(r.answers.back().done);
  EXPECT_EQ(a.mission().outcome(), Outcome::kReachedGoal);
  std::uint64_t seq = 0;
  for (const ScoutAnswer& ans : r.answers) {
    if (ans.time_step) ++seq;
    EXPECT_EQ(ans.certificate_seq, seq);
    if (ans.done) {
      EXPECT_EQ(ans.velocity.norm(), 0.0);
      EXPECT_FALSE(ans.measure);
    }
  }
  // (The bootstrap batch and the first update share tick 0's time step.)
  EXPECT_GT(seq, 2u);
  EXPECT_EQ(a.certificate_seq(), seq);
  EXPECT_EQ(a.next_tick(), r.answers.size());
  EXPECT_GT(a.step_ms(1.0), 0.0);
}

// A restarted agent that replays ticks 0..n-1 answers tick n and every later tick exactly as an
// uninterrupted one.
// Replays the first n ticks of `r` into `again`, then steps it through the rest (with the other
// agents of `others`, if any) and checks that it answers exactly as the live agent did.
void expect_replay_answers_alike(ScoutAgent& again, const Walk& r, std::uint64_t n,
                                 const Others& others = nullptr) {
  ScoutHistory h = r.history;
  h.positions.resize(n + 1);
  h.readings.erase(h.readings.upper_bound(n), h.readings.end());
  h.others.erase(h.others.upper_bound(n), h.others.end());
  h.next_tick = n;
  ASSERT_FALSE(again.replay(h).has_value());
  EXPECT_EQ(again.next_tick(), n);
  EXPECT_EQ(again.certificate_seq(), r.answers[n - 1].certificate_seq);
  for (std::uint64_t k = n; k < r.answers.size(); ++k) {
    ScoutTick t;
    t.tick = k;
    t.position = r.history.positions[k];
    if (const auto it = r.history.readings.find(k); it != r.history.readings.end()) {
      t.readings = it->second;
    }
    if (others) t.others = others(static_cast<int>(k));
    const ScoutAnswer a = again.step(t);
    ASSERT_EQ(a.velocity.x, r.answers[k].velocity.x) << "tick " << k;
    ASSERT_EQ(a.velocity.y, r.answers[k].velocity.y) << "tick " << k;
    ASSERT_EQ(a.certificate_seq, r.answers[k].certificate_seq) << "tick " << k;
    ASSERT_EQ(a.done, r.answers[k].done);
  }
}

TEST(ScoutAgent, ReplayMakesTheSameDecisions) {
  const World w;
  ScoutAgent live = w.make();
  const Walk r = drive(live, 100000);
  ASSERT_GT(r.answers.size(), 60u);
  ScoutAgent again = w.make();
  expect_replay_answers_alike(again, r, 40);
  EXPECT_EQ(again.mission().iterations(), live.mission().iterations());
}

TEST(ScoutAgent, RefusesAMalformedHistoryAndReplaysNothing) {
  const World w;
  ScoutAgent a = w.make();
  ScoutHistory h;
  h.positions = {w.start, w.start};
  h.next_tick = 2;  // needs 3 positions
  EXPECT_EQ(*a.replay(h), "history: 2 positions for tick 2, expected 3");
  h.next_tick = ~std::uint64_t{0};  // cannot wrap around
  EXPECT_TRUE(a.replay(h).has_value());
  h.next_tick = 1;
  h.positions[1] = {1e9, 0.0};
  EXPECT_EQ(*a.replay(h), "history: a position is not a finite point inside the grid");
  h.positions[1] = w.start;
  h.readings[0] = {{w.start, std::nan("")}};
  EXPECT_EQ(*a.replay(h), "history: a reading at tick 0 is not finite or not inside the grid");
  EXPECT_EQ(a.next_tick(), 0u);
  EXPECT_EQ(a.mission().explorer().t(), 0);
}

// The closest the scout's centre came to `c` over a walk.
double closest_to(const Walk& w, Vec2 c) {
  double d = std::numeric_limits<double>::infinity();
  for (const Vec2& p : w.history.positions) d = std::min(d, (p - c).norm());
  return d;
}

// Another agent stands on the straight line to the goal: the scout's planners route around its
// body (scout body 0.2 m + its 0.2 m + agent_margin 0.1 m), and the scout still reaches the goal.
// Negative control: told of no agents, the scout walks through where the agent stands.
TEST(ScoutAgent, RoutesAroundAnAgentInItsWay) {
  const World w;
  const Vec2 c{2.9, 1.6};
  const Others one = [&](int) { return std::vector<core::AgentDisc>{{c, 0.2, 0.4}}; };
  ScoutAgent a = w.make();
  const Walk r = drive(a, 100000, one);
  EXPECT_EQ(a.mission().outcome(), Outcome::kReachedGoal) << to_string(a.mission().outcome());
  EXPECT_GE(closest_to(r, c), 0.4);
  EXPECT_EQ(a.yields(), 0);  // the planners kept clear; the yield never had to act
  ScoutAgent blind = w.make();
  const Walk b = drive(blind, 100000);
  EXPECT_LT(closest_to(b, c), 0.4);
  // A replay with the history's agents rebuilds the same legs.
  ScoutAgent again = w.make();
  expect_replay_answers_alike(again, r, r.answers.size() / 2, one);
}

// An agent stands on the goal for 60 s: the scout waits for it (and measures near it after
// agent_wait_ticks) instead of ending the mission, then reaches the goal once it has left.
TEST(ScoutAgent, WaitsWhileAnAgentStandsOnItsGoal) {
  const World w;
  const Vec2 goal = *w.params.explorer.goal;
  int last_with_agent = 600;
  const Others on_goal = [&](int k) {
    return k < last_with_agent ? std::vector<core::AgentDisc>{{goal, 0.2, 0.4}}
                               : std::vector<core::AgentDisc>{};
  };
  ScoutAgent a = w.make();
  const Walk r = drive(a, 100000, on_goal);
  EXPECT_EQ(a.mission().outcome(), Outcome::kReachedGoal) << to_string(a.mission().outcome());
  EXPECT_GT(a.mission().agent_waits(), 0);
  EXPECT_GT(r.answers.size(), static_cast<std::size_t>(last_with_agent));
  for (int k = 0; k < last_with_agent && k < static_cast<int>(r.history.positions.size()); ++k) {
    ASSERT_GE((r.history.positions[static_cast<std::size_t>(k)] - goal).norm(), 0.4 - 1e-9)
        << "tick " << k;
  }
}

TEST(Quantile, IsTheElementAtFloorQn) {
  EXPECT_EQ(quantile({}, 0.5), 0.0);
  EXPECT_EQ(quantile({3, 1, 2}, 0.5), 2.0);
  EXPECT_EQ(quantile({3, 1, 2}, 1.0), 3.0);
  EXPECT_EQ(quantile({3, 1, 2}, 0.0), 1.0);
}

}  // namespace
}  // namespace saegt::mission
