// mission::AgentLink: the simulator's view of a remote lockstep agent (clock injected).
#include "saegt/mission/agent_link.hpp"

#include <gtest/gtest.h>

namespace saegt::mission {
namespace {

using Change = AgentLink::Change;
using State = AgentLink::State;

TEST(AgentLink, NotLostBeforeItWasEverSeen) {
  AgentLink l(5.0);
  EXPECT_EQ(l.observe({0, 0}, false, 0.0), Change::kNone);
  EXPECT_EQ(l.state(), State::kActive);
  EXPECT_FALSE(l.timed_out(100.0));
}

TEST(AgentLink, LostWhenItsWriterDiesAndBackWhenItAnswers) {
  AgentLink l(5.0);
  EXPECT_EQ(l.observe({1, 0}, false, 0.0), Change::kNone);
  // An answer already there wins over a liveliness loss.
  EXPECT_EQ(l.observe({0, 1}, true, 1.0), Change::kNone);
  EXPECT_EQ(l.observe({0, 1}, false, 2.0), Change::kLost);
  EXPECT_TRUE(l.lost());
  EXPECT_EQ(l.observe({0, 1}, false, 3.0), Change::kNone);  // reported once
  EXPECT_FALSE(l.timed_out(7.0));
  EXPECT_TRUE(l.timed_out(7.5));
  EXPECT_EQ(l.observe({1, 1}, true, 4.0), Change::kBack);
  EXPECT_EQ(l.state(), State::kActive);
  EXPECT_FALSE(l.timed_out(100.0));
}

TEST(AgentLink, AQuickRestartIsStillALoss) {
  // The writer count never reaches 0 (a restarted process is already there), but a liveliness
  // loss was counted.
  AgentLink l(5.0);
  l.observe({1, 0}, false, 0.0);
  EXPECT_EQ(l.observe({1, 1}, false, 1.0), Change::kLost);
  EXPECT_EQ(l.observe({1, 1}, true, 2.0), Change::kBack);
  // The same count again is not a new loss.
  EXPECT_EQ(l.observe({1, 1}, false, 3.0), Change::kNone);
  EXPECT_EQ(l.observe({1, 2}, false, 4.0), Change::kLost);
}

TEST(AgentLink, AFinishedAgentIsLostAndComesBackWithALiveWriterAndItsAnswer) {
  AgentLink l(5.0);
  l.observe({1, 0}, false, 0.0);
  l.finish();
  EXPECT_TRUE(l.finished());
  EXPECT_EQ(l.observe({1, 0}, true, 1.0), Change::kNone);
  EXPECT_EQ(l.observe({0, 1}, true, 2.0), Change::kLost);  // an answer does not hide the loss
  EXPECT_EQ(l.state(), State::kFinishedLost);
  EXPECT_EQ(l.observe({0, 1}, true, 3.0), Change::kNone);  // no live writer yet
  EXPECT_EQ(l.observe({1, 2}, true, 3.5), Change::kNone);  // a further loss was counted
  EXPECT_TRUE(l.timed_out(7.5));
  AgentLink m(5.0);
  m.observe({1, 0}, false, 0.0);
  m.finish();
  m.observe({0, 1}, false, 1.0);
  EXPECT_EQ(m.observe({1, 1}, false, 2.0), Change::kNone);  // alive, but no answer yet
  EXPECT_EQ(m.observe({1, 1}, true, 2.5), Change::kBack);
  EXPECT_EQ(m.state(), State::kFinished);
}

TEST(AgentLink, FinishingWhileLostKeepsItLost) {
  AgentLink l(5.0);
  l.observe({1, 0}, false, 0.0);
  l.observe({0, 1}, false, 1.0);
  l.finish();
  EXPECT_EQ(l.state(), State::kFinishedLost);
  EXPECT_TRUE(l.lost());
}

TEST(LivelinessWatch, ReportsEdgesAndABackOnlyAfterSeen) {
  LivelinessWatch w;
  using C = LivelinessWatch::Change;
  EXPECT_EQ(w.observe(false), C::kNone);  // never seen: not a loss
  EXPECT_EQ(w.observe(true), C::kFirstSeen);
  EXPECT_EQ(w.observe(true), C::kNone);
  EXPECT_EQ(w.observe(false), C::kLost);
  EXPECT_EQ(w.observe(false), C::kNone);
  EXPECT_EQ(w.observe(true), C::kBack);
  EXPECT_TRUE(w.alive());
  EXPECT_TRUE(w.seen());
}

}  // namespace
}  // namespace saegt::mission
