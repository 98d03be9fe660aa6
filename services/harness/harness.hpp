#pragma once
/// @file
/// The one mission harness: it owns the simulated World, steps it at the control period, takes
/// the scout's readings, judges every period against the ground truth (swept bodies) and against
/// the certificate valid for it (whole steps, whole footprints), writes trace.csv, series.csv and
/// series.png (one row per time step: iteration, sim time, certified area, frontier size,
/// distance to goal, step compute time, rover state), metrics.json and final.png, and summarises.
/// The agents are reached through two small endpoint interfaces with two implementations each: in
/// process (in_process.hpp, `saegt mission`) and DDS proxies (services/sim_host, `saegt-sim`). Both
/// run mission::ScoutAgent / mission::RoverAgent on the same ticks in the same order, so a DDS
/// mission equals the in-process one by construction.
///
/// One tick k (sim time t_k): the scout answers ScoutTick k (its position, the readings it asked
/// for); then the rover answers RoverTick k, naming the scout's certificate in force; then the
/// world moves both for one period; the period is judged; the readings are taken. In a fleet every
/// scout's tick is posted before any answer is collected, then every rover's: the ticks depend
/// only on the state before the tick (the claims are those of the last answers), so a fleet over
/// DDS pays two round trips per tick, not one per agent, and its scouts compute in parallel.
/// Cost per tick: the agents' answers + sim::World::step (ground truth) + the certificate judge.

#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "judge.hpp"
#include "record.hpp"
#include "render.hpp"
#include "saegt/mission/rover_agent.hpp"
#include "saegt/mission/scout_agent.hpp"
#include "saegt/safety/certificate.hpp"
#include "scenario.hpp"

namespace saegt::harness {

/// How an agent answered a tick.
enum class Reply {
  kAnswer,  ///< it answered
  kAbsent,  ///< it is lost for now (it stands still; the mission goes on while others run)
  kEnd,     ///< the mission ends (`end` says why: agent_lost, stopped)
};

struct ScoutReply {
  Reply kind = Reply::kAnswer;
  mission::ScoutAnswer answer;
  /// The certificate valid for the period (as the receiver verified it); null: none yet.
  std::shared_ptr<const safety::Certificate> certificate;
  std::string end;
};

/// The scout, as the harness reaches it.
class ScoutEndpoint {
 public:
  virtual ~ScoutEndpoint() = default;
  /// Sends the lockstep tick ahead of step(), which then collects the answer: the harness posts
  /// every agent's tick first so that agents in other processes compute in parallel. The
  /// default does nothing (step() does it all); the tick given to step() is the same one.
  virtual void post(const mission::ScoutTick& tick) { (void)tick; }
  /// Lockstep tick while the scout's mission runs.
  virtual ScoutReply step(const mission::ScoutTick& tick) = 0;
  /// Every tick after the scout finished (it still serves the certificate the rover drives on):
  /// kAbsent while it is lost, kEnd to end the mission.
  virtual ScoutReply idle(double now_s) {
    (void)now_s;
    return {};
  }
  /// The scout's own counters at the end (outcome: mission::to_string, "running" when unknown;
  /// safe: S_t).
  virtual record::ScoutSummary summary() = 0;
  /// Its layers of the picture: S_t, G_t, subgoal, planned path, obstacles, local free space.
  virtual void draw(render::MapPicture& picture, core::Vec2 scout_position) const = 0;
  /// The certified polygon(s) of its last certificate.
  virtual std::vector<geometry::PolygonWithHoles> final_polygons(core::Vec2 position) const = 0;
  /// Its progress for series.csv, read after a time step.
  struct Progress {
    long iteration = 0;              ///< Algorithm 1 iterations completed
    double step_ms = 0.0;            ///< compute time of the last time step, ms
    double certified_area_m2 = 0.0;  ///< |S_t| * resolution^2
    long frontier_cells = 0;         ///< |G_t|
  };
  virtual Progress progress() const = 0;
};

struct RoverReply {
  Reply kind = Reply::kAnswer;
  mission::RoverCommand command;
  bool done = false;  ///< the rover reached its goal
  std::string end;
};

/// The rover's summary as its endpoint knows it (the harness adds path length, safety counts
/// and time).
struct RoverReport {
  bool reached_goal = false;
  std::string state, reason, last_plan_status;
  int plans = 0, replans = 0, holds = 0;
  long shielded_periods = 0;
  long agent_waits = 0, give_ways = 0;
};

class RoverEndpoint {
 public:
  virtual ~RoverEndpoint() = default;
  /// As ScoutEndpoint::post().
  virtual void post(const mission::RoverTick& tick) { (void)tick; }
  virtual RoverReply step(const mission::RoverTick& tick) = 0;
  virtual RoverReport report() = 0;
  /// Its current global plan (for the picture).
  virtual std::vector<core::Vec2> plan() const = 0;
};

struct HarnessOptions {
  std::string out_dir;  ///< trace.csv, final.png, metrics.json here (empty: none)
  bool write_trace = true;
  bool write_picture = true;
  std::string picture_label = "final";  ///< final.png's title: "<name>  <label> (...)"
  /// The rover's real footprint radius for the independent footprint check (default: the
  /// scenario's; a test sets a larger one to show that the check catches a wrong belief).
  std::optional<double> rover_true_radius;
  /// Negative controls only: the ticks carry no other agents (no avoidance).
  bool agents_blind = false;
  /// Negative controls only (fleets): each scout is given its own readings alone, and no
  /// other scout's claims (their certificates drift apart and their subgoals may coincide).
  bool fleet_unshared = false;
};

class MissionHarness {
 public:
  /// @throws core::ConfigError when out_dir cannot be written.
  MissionHarness(const scenario::Scenario& scenario, HarnessOptions options);

  /// Called after every scout answer that ran a time step (frames, certificate dumps, progress).
  std::function<void(const MissionHarness&)> on_time_step;
  /// Called at the end of every tick (after the period was judged and the readings taken).
  std::function<void(const MissionHarness&)> on_tick;
  /// Adds transport-specific fields to metrics.json before it is written.
  std::function<void(nlohmann::json&)> annotate;

  /// Runs the mission to its end; `rover` must be given exactly when the scenario has one.
  record::MissionResult run(ScoutEndpoint& scout, RoverEndpoint* rover);
  /// Runs a fleet (docs/fleets.md): one endpoint per scout and per rover of the scenario, in
  /// fleet order. Each tick: every active scout answers in fleet order (with every scout's
  /// readings of the last period, the shared batch, and the other scouts' subgoal claims from
  /// their last answers), then every rover, naming the fleet's newest certificate; the world
  /// moves all; every agent's period is judged (a scout against its own certificate, a rover
  /// against the newest it was told of). A one-scout fleet is run(scout, rover).
  /// @throws core::ConfigError when the endpoints do not match the scenario's agents.
  record::MissionResult run(const std::vector<ScoutEndpoint*>& scouts,
                            const std::vector<RoverEndpoint*>& rovers);

  const sim::World& world() const { return world_; }
  std::uint64_t ticks() const { return tick_; }
  /// Why the loop ended: time_limit, scout_done, trapped, agent_lost or stopped.
  const std::string& end() const { return end_; }
  /// The picture of the current state (agents' layers included).
  render::MapPicture picture(const std::string& title) const;
  /// The bootstrap readings (tick 0), drawn from the sensor when the harness was made.
  const std::vector<gp::Measurement>& bootstrap() const { return boot_; }

 private:
  void trace_row();
  void series_row();

  const scenario::Scenario& s_;
  HarnessOptions o_;
  core::Grid grid_;
  sim::World world_;
  sim::ProprioceptiveSensor sensor_;
  record::TraceWriter trace_;
  std::vector<gp::Measurement> boot_;
  std::vector<std::uint8_t> truth_safe_;
  std::vector<float> truth_field_;
  record::SeriesWriter series_;
  std::vector<core::Vec2> measured_;
  std::vector<ScoutEndpoint*> scouts_;
  std::size_t newest_ = 0;  // the scout that answered with the newest certificate
  std::vector<RoverEndpoint*> rovers_;
  std::vector<std::vector<core::Vec2>> scouts_driven_, rovers_driven_;
  std::uint64_t tick_ = 0;
  std::string end_;
};

}  // namespace saegt::harness
