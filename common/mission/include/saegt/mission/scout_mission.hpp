#pragma once
/// @file
/// The scout's behaviour: Algorithm 1 driven by motion. Pick a subgoal, move there along a path
/// inside the continuous certified region, measure, update, repeat until the goal is reached, the
/// frontier is empty or the iteration limit is hit. No I/O and no clock: the owner calls tick()
/// at a fixed control period with the scout's position and the readings it asked for, and applies
/// the returned velocity for one period. The in-process runner and the DDS scout share it.

#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "saegt/control/diffeomorphism.hpp"
#include "saegt/control/local_free_space.hpp"
#include "saegt/core/grid.hpp"
#include "saegt/explore/explorer.hpp"
#include "saegt/geometry/certified_region.hpp"
#include "saegt/planning/certified_path.hpp"
#include "saegt/safety/certificate.hpp"

namespace saegt::mission {

/// Where the scout takes its proprioceptive measurements.
enum class MeasurementMode {
  kSubgoal,   ///< only on arriving at each subgoal (Algorithm 1; the paper's scenarios)
  kFootstep,  ///< also every `footstep_length` metres of walking; one batch per iteration
};

/// How the scout moves between sampling points.
enum class Controller {
  kGrid,      ///< shortest path over certified cells, every segment covered by the discs
  kFallback,  ///< reactive: local free space of the certified polygon's obstacle pieces, towards
              ///< the farthest visible waypoint of an A* over the polygon's cells, shielded
  kDiffeomorphic,  ///< the paper's controller: the certified polygon's obstacles purged onto
                   ///< disks (or the border) by a diffeomorphism, a model-space local free
                   ///< space, the command pulled back through Dh^-1, shielded; faults and stalls
                   ///< switch the leg to kFallback
};

/// Parameters of the scout behaviour.
struct ScoutParams {
  explore::ExplorerParams explorer;  ///< SAEGT parameters (goal, beta, L, h, kernel, ...)
  MeasurementMode measurement = MeasurementMode::kSubgoal;
  double footstep_length = 0.3;  ///< metres between footstep readings, > 0
  double speed = 0.5;            ///< m/s, > 0 (the scout's speed limit)
  double goal_tolerance = 0.05;  ///< metres; the goal is reached within it, >= 0
  /// The scout's body radius for other agents, metres, >= 0 (ScoutAgent keeps it clear of them).
  double body_radius = 0.2;
  /// Metres, >= 0: the scout's planned paths keep body_radius + this margin clear of every other
  /// agent's body (ScoutMission::set_others); a leg blocked only by agents waits and replans.
  double agent_margin = 0.1;
  /// Periods a blocked leg waits for the agents to move before the scout measures where it
  /// stands instead (one Algorithm 1 iteration), >= 1.
  int agent_wait_ticks = 100;
  /// Waits (of agent_wait_ticks periods, each ended by a detour around the agents) in one
  /// iteration before the scout measures where it stands instead, >= 1: an agent that stays for
  /// good (a finished scout parked beside the subgoal) cannot hold it forever.
  int agent_wait_rounds = 2;
  /// Metres; > 0: the goal counts as reached only once a disc of this radius around it lies in
  /// the certified polygon (sampled at 32 points of the circle widened by half a cell), so that
  /// a rover of that footprint can stand there; until then the scout keeps exploring around it.
  double goal_clearance = 0.0;
  /// Points visited in order before explorer.goal (metres), each reached like the goal (within
  /// goal_tolerance, its goal_clearance disc certified); the explorer then turns to the next
  /// (Explorer::set_goal). A scout that certifies a rover's goal as a waypoint and then walks on
  /// to a lookout parks out of the rover's way.
  std::vector<core::Vec2> waypoints;
  int max_iterations = 1000;  ///< Algorithm 1 iterations (subgoal visits), >= 1
  Controller controller =
      Controller::kDiffeomorphic;    ///< how the scout moves between sampling points
  control::FallbackParams fallback;  ///< reactive gain and shield (the speed limit is `speed`)
  geometry::RegionParams region;     ///< certified polygon: exact (default, optionally simplified)
                                     ///< or the paper's concave hull ∩ U (figure parity)
  /// Diffeomorphism parameters with lengths in cells (epsilon, collar, mu1, ray_offset are
  /// multiplied by the grid resolution): epsilon = collar = 0.5 cells, mu1 = 1 cell, mu2 = 0.05
  /// (scenario `mission.diffeo`). The map is the identity outside the collars, so narrow collars
  /// on the smoothed model keep most of a leg straight (paper_navigation_b: walked path 2841 m
  /// with 0.5-cell collars, 2929 m with the 2-cell collars the exact staircase model needed).
  control::DiffeoParams diffeo_cells = [] {
    control::DiffeoParams d;
    d.epsilon = 0.5;
    d.collar = 0.5;
    d.mu1 = 1.0;
    d.ray_offset = 0.2;
    return d;
  }();
  double diffeo_gain_per_period = 0.5;  ///< k dt of the diffeomorphic controller, in (0, 1]
  /// The diffeomorphic controller's model polygon: the certified polygon P simplified inward by
  /// this many cells (geometry::smoothed_region: the staircase of certified squares cut into
  /// chords, fewer and larger obstacle pieces), >= 0; 0 builds the model on P itself. The model
  /// polygon P_m is a subset of P: legs enter it and leave it by straight pieces in plain view
  /// inside P (along the A* path where it can, else the shortest way), and the diffeomorphic
  /// steps are shielded against P_m, so the model is never evaluated outside its free space.
  double diffeo_smoothing_cells = 1.5;
  /// The model is local to the leg: P_m is cut to the bounding box of the leg's A* path widened
  /// by this many cells (the part holding the path), so that boundary pockets are purged onto a
  /// nearby border instead of along the whole certified region, > 0 (0: no window). Ignored when
  /// diffeo_smoothing_cells is 0.
  double diffeo_window_cells = 4.0;
  /// The diffeomorphic controller walks a leg straight when the segment from its start to its
  /// target lies strictly inside the certified polygon P (the shortest motion the certificate
  /// allows, needing no model; counted in straight_legs()); the model is built for the legs that
  /// must go around obstacles. false: every leg through the model (scenario
  /// `mission.straight_legs`).
  bool straight_legs = true;
  int stall_ticks = 200;  ///< reactive legs without progress for this many periods switch to the
                          ///< grid path (counted as a controller fallback), >= 1
  /// In a fleet: frontier cells within this many cells of another scout's subgoal are not chosen
  /// as this scout's subgoal (ScoutMission::set_claims), >= 0 (0: only the same cell).
  double subgoal_spacing_cells = 2.0;

  /// @throws core::ConfigError naming `scout.*`, `mission.*` or an explorer field.
  void validate() const;
};

/// How a mission ended (or that it is still running).
enum class Outcome { kRunning, kReachedGoal, kNoFrontier, kIterationLimit, kNoPath };
/// Lower-case name of an outcome ("running", "reached_goal", ...).
const char* to_string(Outcome outcome);

/// One control period's output.
struct ScoutCommand {
  core::Vec2 velocity;   ///< m/s, to apply for the period (zero when done or measuring)
  bool measure = false;  ///< take a reading at the position reached after this period
  /// The reading ends one of the scout's iterations (it arrived at its subgoal, or measures
  /// where it stands): the tick that delivers it runs a time step, for the whole fleet.
  bool closes = false;
};

/// Another fleet scout's subgoal, as a scout is told it at the start of a period.
struct SubgoalClaim {
  core::Vec2 position;    ///< the claimed frontier cell's centre, m
  bool precedes = false;  ///< that scout ranks before this one (lower fleet index): on a
                          ///< clash its claim stands and this scout chooses again
};

/// The scout behaviour state machine (phases: plan, move, measure, done).
class ScoutMission {
 public:
  /// @param initial_safe S_0 (flat indices); `start` must lie in the certificate once the first
  ///        step has run (S_0 cells certify their own centres).
  /// @throws core::ConfigError for invalid parameters.
  ScoutMission(const core::Grid& grid, const ScoutParams& params,
               const std::vector<core::CellIndex>& initial_safe, core::Vec2 start);

  /// Measurements taken before the first iteration (e.g. random points of S_0 to bootstrap the
  /// GP, as in the paper's experiments). Observed as the first time step's batch.
  void bootstrap(const std::vector<gp::Measurement>& readings);

  /// One control period of length dt (seconds): `position` is the scout's current position,
  /// `readings` the measurements requested by the previous tick (taken at `position`).
  ///
  /// In a fleet with shared measurements, `readings` are every scout's readings of the last
  /// period in fleet order (the same batch for every scout), and `fleet_time_step` says that
  /// another scout's reading among them ends that scout's iteration. A time step then runs here
  /// too, whatever this scout is doing (a leg in progress goes on: certificates only grow), so
  /// every scout's explorer sees the same batches at the same ticks and every scout holds the
  /// same certificate (docs/fleets.md). Alone, `readings` are its own and `fleet_time_step` false.
  ScoutCommand tick(core::Vec2 position, double dt, const std::vector<gp::Measurement>& readings,
                    bool fleet_time_step = false);

  /// The other fleet scouts' subgoals at the start of the coming period (empty: alone). Subgoals
  /// are chosen away from them (Explorer::subgoal_unclaimed, subgoal_spacing_cells); when this
  /// scout's own subgoal lies within the spacing of a claim that precedes it (two scouts chose
  /// in the same period), it chooses again where it stands (counted by retargets()). O(1).
  void set_claims(std::vector<SubgoalClaim> claims) { claims_ = std::move(claims); }
  /// The frontier subgoal the current leg serves (nullopt when heading for the goal or idle).
  const std::optional<core::Vec2>& claim() const { return claim_; }
  /// Legs given up because a preceding scout claimed the same subgoal.
  long retargets() const { return retargets_; }
  /// Times it gave way to an agent that ranks before it (core::AgentDisc::precedes): held
  /// still beside it for agent_wait_ticks / 2 periods, it walked to the nearest certified cell a
  /// metre clear of it and measured there.
  long give_ways() const { return give_ways_; }

  /// The other agents' bodies at the start of the coming period (empty: alone). Planned paths
  /// keep clear of them; a target reachable only through them makes the scout wait (zero
  /// velocity, replanning every 10 periods) for up to agent_wait_ticks periods, then detour
  /// around them; after agent_wait_rounds such waits in one iteration it measures where it stands
  /// (a new iteration and subgoal). Staying clear within a period is the owner's shield
  /// (ScoutAgent's yield).
  void set_others(std::vector<core::AgentDisc> others) { others_ = std::move(others); }
  /// Periods spent waiting for other agents to clear the way.
  long agent_waits() const { return agent_waits_; }
  /// Reactive periods driven by the local free space with other agents' bodies as obstacles
  /// (agents within half a metre of their reach; the diffeomorphic leg resumes after).
  long agent_avoidance_periods() const { return agent_avoidance_periods_; }

  Outcome outcome() const { return outcome_; }
  bool done() const { return outcome_ != Outcome::kRunning; }
  /// Iterations completed: subgoals reached and measured.
  int iterations() const { return iterations_; }
  const explore::Explorer& explorer() const { return explorer_; }
  /// The certificate valid now (rebuilt after every time step). The scout's whole path so far
  /// lies in it, since certificates only grow.
  const safety::Certificate& certificate() const { return certificate_; }
  /// The path being followed (empty when not moving), and the point it leads to.
  const std::vector<core::Vec2>& path() const { return path_; }
  std::optional<core::Vec2> target() const { return target_; }
  /// True when the current target is the mission goal (not a frontier subgoal).
  bool heading_for_goal() const { return to_goal_; }
  /// Iterations in which the subgoal was the cell the scout already stood in.
  int in_place_measurements() const { return in_place_; }
  const ScoutParams& params() const { return params_; }
  /// Reactive controller: the certified region of the current leg (nullopt for grid legs).
  const std::optional<geometry::CertifiedRegion>& region() const { return region_; }
  /// Whether the current leg is driven by the diffeomorphic controller.
  bool diffeomorphic_leg() const { return diffeo_leg_; }
  const control::Diffeomorphism& diffeomorphism() const { return diffeo_; }
  /// The local free space of the last reactive period (empty otherwise; in model space for
  /// diffeomorphic periods).
  const control::ConvexPolygon& local_free_space() const { return lf_; }
  /// Periods in which the shield had to shorten the reactive step.
  long shield_activations() const { return shield_activations_; }
  /// The certified shortest paths of the legs so far, summed, metres: for each leg, the path the
  /// grid controller plans from the leg's start to its target (CertifiedPathPlanner, without the
  /// other agents; a grid leg's own path). The walked path over this compares controllers on the
  /// legs a mission actually ran, free of the divergence of subgoal sequences between
  /// controllers that makes whole-mission paths differ from seed to seed. Cost: one more
  /// certified A* per reactive leg, O(|S| log |S|) (a grid leg reuses its own path, O(n)); the
  /// accessor itself is O(1).
  double reference_path_m() const { return reference_path_m_; }
  /// Legs the diffeomorphic controller walked straight (ScoutParams::straight_legs).
  long straight_legs() const { return straight_legs_; }
  /// Legs walked straight to a subgoal outside the certified polygon, inside the continuous
  /// certificate, because the subgoal projected to where the scout stood.
  long excursions() const { return excursions_; }
  /// Legs switched from the reactive controller to the grid path (no region, stall, refusal).
  long controller_fallbacks() const { return controller_fallbacks_; }
  /// Why legs left the diffeomorphic or fallback controller, with counts.
  const std::map<std::string, long>& fallback_reasons() const { return fallback_reasons_; }

 private:
  ScoutCommand period(core::Vec2 position, double dt, const std::vector<gp::Measurement>& readings,
                      bool fleet_time_step);
  void run_time_step();
  void choose_target(core::Vec2 position);
  std::optional<explore::Subgoal> fleet_subgoal() const;
  bool claim_clashes() const;
  std::vector<SubgoalClaim> claims_;
  std::optional<core::Vec2> claim_;
  long retargets_ = 0;
  bool give_way_if_held(core::Vec2 position);
  bool grid_leg_to_nearest(core::Vec2 position,
                           std::vector<std::pair<double, core::CellIndex>> cells);
  core::Vec2 give_way_at_{std::numeric_limits<double>::quiet_NaN(), 0.0};
  int give_way_held_ = 0;
  core::Vec2 reactive_still_at_{std::numeric_limits<double>::quiet_NaN(), 0.0};
  int reactive_still_ = 0;
  long give_ways_ = 0;
  bool goal_area_certified(core::Vec2 goal) const;
  bool plan_reactive_leg(core::Vec2 position, core::Vec2 target);
  void fall_back_to_grid(core::Vec2 position);
  ScoutCommand reactive_tick(core::Vec2 position, double dt);

  core::Grid grid_;
  ScoutParams params_;
  explore::Explorer explorer_;
  safety::Certificate certificate_;
  planning::CertifiedPathPlanner planner_;
  Outcome outcome_ = Outcome::kRunning;
  std::size_t waypoint_ = 0;  // the next waypoint (== waypoints.size(): the goal)
  std::optional<core::Vec2> current_goal() const {
    return waypoint_ < params_.waypoints.size()
               ? std::optional<core::Vec2>(params_.waypoints[waypoint_])
               : params_.explorer.goal;
  }
  enum class Phase { kPlan, kMove, kMeasure, kWait } phase_ = Phase::kPlan;
  std::vector<core::AgentDisc> others_;
  planning::AgentClearance clearance_;  // the discs the planners respect (empty: none)
  int waited_ = 0;
  int wait_rounds_ = 0;  // waits ended by a detour in this iteration
  int held_ = 0;
  int held_replans_ = 0;  // replans in a row that left it held
  core::Vec2 last_position_{std::numeric_limits<double>::quiet_NaN(), 0.0};
  long agent_waits_ = 0;
  void plan_or_wait(core::Vec2 position);
  bool detour(core::Vec2 position);
  std::vector<control::ConvexPolygon> agent_obstacles(core::Vec2 position, double dt) const;
  long agent_avoidance_periods_ = 0;
  std::vector<gp::Measurement> batch_;
  std::vector<core::Vec2> path_;
  std::size_t next_waypoint_ = 0;
  std::optional<core::Vec2> target_;
  bool to_goal_ = false;
  bool started_ = false;
  double since_footstep_ = 0.0;
  int iterations_ = 0;
  int in_place_ = 0;
  // Reactive controller state.
  bool reactive_leg_ = false;
  bool diffeo_leg_ = false;
  std::size_t aim_ = static_cast<std::size_t>(-1);  // waypoint aimed at
  int aim_age_ = 0;
  control::Diffeomorphism diffeo_;
  std::size_t model_goal_for_ = static_cast<std::size_t>(-1);
  core::Vec2 model_goal_;
  std::optional<geometry::CertifiedRegion> region_;
  std::optional<geometry::CertifiedRegion> model_region_;  // the diffeomorphism's smoothed P
  bool entry_ = false, exit_ = false;                 // the leg's first / last piece is straight
  std::vector<control::ConvexPolygon> model_pieces_;  // model_region_'s obstacle pieces
  void add_reference(core::Vec2 position);
  ScoutCommand straight_step(core::Vec2 position, core::Vec2 to, double dt, bool& landing);
  ScoutCommand waypoint_step(core::Vec2 position, core::Vec2 to, double dt);
  std::optional<geometry::CertifiedRegion> smoothed_leg(const geometry::CertifiedRegion& reg,
                                                        core::Vec2 start, core::Vec2 target,
                                                        double tolerance);
  std::vector<control::ConvexPolygon> pieces_;
  control::ConvexPolygon lf_;
  core::Vec2 leg_target_;
  double best_distance_ = 0.0;
  int stalled_ = 0;
  long shield_activations_ = 0;
  double reference_path_m_ = 0.0;
  bool straight_leg_ = false;
  core::Vec2 leg_start_{0.0, 0.0};          // where the reactive leg's plan starts (in P)
  std::optional<core::Vec2> return_point_;  // where the last excursion to a subgoal left P
  std::optional<core::Vec2> return_to_;     // the straight piece back into P still to walk
  long excursions_ = 0;
  long straight_legs_ = 0;
  long controller_fallbacks_ = 0;
  std::map<std::string, long> fallback_reasons_;
  void count_fallback(const std::string& reason) {
    ++controller_fallbacks_;
    ++fallback_reasons_[reason];
  }
};

}  // namespace saegt::mission
