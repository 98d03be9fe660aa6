#pragma once
/// @file
/// `saegt mission --record FILE.mcap`: an in-process mission written as the same MCAP channels a
/// DDS mission's recorder writes (saegt/<agent>/state every tick; safe_region, map, frontier,
/// subgoal and status every time step; the goal once; the rover's state, plan and status), each
/// sample encoded exactly as the services put it on the wire. Log times are sim time, so
/// `saegt-gs play` replays it at the mission's own pace.

#include <map>
#include <memory>
#include <string>

#include "harness.hpp"
#include "in_process.hpp"
#include "recording.hpp"
#include "region_delta.hpp"

namespace saegt::cli {

class MissionRecording {
 public:
  /// Creates `path`. @throws core::ConfigError naming --record when it cannot.
  MissionRecording(const std::string& path, const scenario::Scenario& scenario,
                   const std::string& scenario_text);
  /// After every tick: the agents' states.
  void tick(const harness::MissionHarness& h);
  /// After every time step of the scout: certificate, map tiles, frontier, subgoal, statuses.
  /// A fleet's time step: every scout's and every rover's messages, each on its own topics.
  void time_step(const harness::MissionHarness& h,
                 const std::vector<const harness::InProcessScout*>& scouts,
                 const std::vector<const harness::InProcessRover*>& rovers);
  /// The summary; returns what was written.
  recording::Recorder& finish();

 private:
  template <typename M>
  void add(const std::string& topic, const char* type, M& message, std::uint64_t seq,
           std::uint64_t sim_ns);

  const scenario::Scenario& s_;
  std::string mission_id_;
  recording::Recorder rec_;
  bool first_step_ = true;
  std::uint64_t status_seq_ = 0, rover_seq_ = 0;
  /// Per scout: keyframes and deltas as a scout over DDS writes them (region_delta.hpp).
  std::map<std::string, transport::RegionDeltaEncoder> deltas_;
};

}  // namespace saegt::cli
