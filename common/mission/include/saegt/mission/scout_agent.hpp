#pragma once
/// @file
/// The scout as one lockstep agent: what it is told each tick (ScoutTick), what it answers
/// (ScoutAnswer), and the agent itself (ScoutAgent: ScoutMission plus the bootstrap rule, the
/// certificate numbering and the restart replay). DDS-free and clock-free (compute times are
/// measured with std::chrono::steady_clock and only reported). The in-process mission and the
/// saegt-scout process run this same class, so they make the same decisions for the same ticks.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "saegt/core/grid.hpp"
#include "saegt/gp/measurement.hpp"
#include "saegt/mission/scout_mission.hpp"

namespace saegt::mission {

/// What the simulator tells the scout at lockstep tick `tick` (0 = before the first period).
struct ScoutTick {
  std::uint64_t tick = 0;
  core::Vec2 position;                       ///< m, where the scout stands
  double now_s = 0.0;                        ///< sim time, s
  std::vector<gp::Measurement> readings;     ///< taken at `position` (asked for by the last answer)
  bool bootstrap = false;                    ///< the readings are the bootstrap batch (tick 0)
  std::vector<core::AgentDisc> others = {};  ///< the other agents at the start of the period
  /// Fleets (docs/fleets.md): `readings` are every scout's readings of the last period in fleet
  /// order, and this says another scout's reading among them ends its iteration (a time step
  /// runs for the whole fleet).
  bool fleet_time_step = false;
  std::vector<SubgoalClaim> claims = {};  ///< the other scouts' subgoals (their last answers)
};

/// The scout's answer for one tick: a velocity for one control period.
struct ScoutAnswer {
  core::Vec2 velocity;                ///< m/s (zero when done)
  bool measure = false;               ///< take a reading where the period ends
  bool done = false;                  ///< the scout's mission is over
  std::uint64_t certificate_seq = 0;  ///< the certificate valid for this period (0: none yet)
  bool time_step = false;             ///< a SAEGT time step ran: certificate_seq is new
  bool closes = false;  ///< the reading asked for ends an iteration (ScoutCommand::closes)
  std::optional<core::Vec2> claim;  ///< the subgoal the scout's leg serves (ScoutMission::claim)
};

/// A restarted scout's history: what the simulator told it at ticks 0..n-1.
struct ScoutHistory {
  std::uint64_t next_tick = 0;                                     ///< n, the tick to answer next
  bool bootstrap = false;                                          ///< tick 0's readings bootstrap
  std::vector<core::Vec2> positions;                               ///< n + 1 positions, m
  std::map<std::uint64_t, std::vector<gp::Measurement>> readings;  ///< by tick
  /// The other agents from each tick at which they changed on (tick 0 implied empty); the
  /// scout's planners keep clear of them, so a replay needs them to rebuild the same legs.
  std::map<std::uint64_t, std::vector<core::AgentDisc>> others;
  /// Fleets: the ticks whose readings ran a fleet time step, and the other scouts' claims from
  /// each tick at which they changed on (tick 0 implied empty).
  std::vector<std::uint64_t> fleet_time_steps;
  std::map<std::uint64_t, std::vector<SubgoalClaim>> claims;
};

/// ScoutMission as a lockstep agent. Certificates are numbered 1, 2, ... one per time step (a
/// replay renumbers them identically).
class ScoutAgent {
 public:
  /// @throws core::ConfigError for invalid parameters (as ScoutMission).
  ScoutAgent(const core::Grid& grid, const ScoutParams& params,
             const std::vector<core::CellIndex>& initial_safe, core::Vec2 start, double dt);

  /// One control period. Tick 0's readings, when `bootstrap`, are observed as the bootstrap
  /// batch. Yielding: when the period's step would bring the scout's body (body_radius) closer to
  /// another agent than that agent's body grown by its speed limit x dt (+1 cm) and
  /// agent_margin, the scout stands this period instead (counted by yields()). The mission's
  /// planners keep clear of the other agents too (ScoutMission::set_others), so a history carries
  /// them. Cost: one ScoutMission::tick.
  ScoutAnswer step(const ScoutTick& tick);

  /// Replays ticks 0..n-1 of `history` (deterministic: the same inputs give the same state),
  /// then expects tick n. Returns the rejection (one line naming what is wrong, nothing
  /// replayed) for a history that is not n + 1 finite in-grid positions with finite in-grid
  /// readings. Cost: n ticks.
  std::optional<std::string> replay(const ScoutHistory& history);

  const ScoutMission& mission() const { return mission_; }
  /// Periods the scout stood for another agent.
  long yields() const { return yields_; }
  std::uint64_t certificate_seq() const { return certificate_seq_; }
  /// The tick it expects next.
  std::uint64_t next_tick() const { return next_tick_; }
  /// Quantile q in [0, 1] of the time steps' compute times so far, ms (0 without any).
  double step_ms(double q) const;
  /// Compute time of the last time step, ms (0 before the first).
  double last_step_ms() const { return step_ms_.empty() ? 0.0 : step_ms_.back(); }

 private:
  ScoutAnswer run(core::Vec2 position, std::vector<gp::Measurement> readings, bool bootstrap,
                  bool fleet_time_step, bool timed);

  core::Grid grid_;
  double dt_;
  long yields_ = 0;
  ScoutMission mission_;
  std::uint64_t certificate_seq_ = 0, next_tick_ = 0;
  std::vector<double> step_ms_;
};

/// The polygons the scout publishes with a certificate: the exact certified polygon (union of
/// strictly certified squares) of the component around its position, built from its current
/// certificate with radii quantised as on the wire (safety::quantise_down), so that it passes
/// every receiver's verification (mission::verify_certificate). O(|D| + discs).
std::vector<geometry::PolygonWithHoles> published_polygons(const mission::ScoutMission& scout,
                                                           const core::Grid& grid,
                                                           core::Vec2 scout_position);
/// A fleet's polygons: the exact certified polygons of every component holding one of
/// `positions` (the fleet's agents; each component once), in the order of the positions sorted
/// by (x, y), so that every scout of the fleet publishes the same polygons for the same
/// certificate and agents. O(k (|D| + discs)) for k distinct components.
std::vector<geometry::PolygonWithHoles> published_polygons(const mission::ScoutMission& scout,
                                                           const core::Grid& grid,
                                                           std::vector<core::Vec2> positions);

/// The q-quantile of `v` (the element at floor(q n), clamped), 0 for an empty v. O(n log n).
double quantile(std::vector<double> v, double q);

}  // namespace saegt::mission
