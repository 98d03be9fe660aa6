#pragma once
/// @file
/// The simulated world: one terrain field, a proprioceptive sensor, agents integrated with
/// injected time by World::step(dt).

#include <cstdint>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "saegt/core/types.hpp"
#include "saegt/sim/terrain.hpp"

namespace saegt::sim {

/// y = f(x) + N(0, sigma^2) with a seeded generator (the only randomness of a simulated mission).
class ProprioceptiveSensor {
 public:
  /// @param sigma noise standard deviation (units of f), finite, >= 0
  ProprioceptiveSensor(std::shared_ptr<const TerrainField> field, double sigma, std::uint64_t seed);
  /// One noisy reading at p.
  double measure(core::Vec2 p);
  double sigma() const { return sigma_; }

 private:
  std::shared_ptr<const TerrainField> field_;
  double sigma_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> noise_;
};

/// Kinematic model of an agent.
enum class AgentKind {
  kPoint,     ///< holonomic point with a speed limit (the paper's scout)
  kUnicycle,  ///< unicycle (v, omega) with speed and turn-rate limits (the rover)
};

/// Static description of an agent.
struct AgentSpec {
  std::string name = "scout";  ///< identifier used in traces and topics
  AgentKind kind = AgentKind::kPoint;
  core::Vec2 start;            ///< metres
  double heading = 0.0;        ///< radians (unicycle)
  double max_speed = 0.5;      ///< m/s, > 0
  double max_turn_rate = 1.0;  ///< rad/s, > 0 (unicycle)
  double radius = 0.0;         ///< body radius, metres, >= 0 (0: a point)
  /// Radius of the body for contacts with other agents, metres, >= 0; negative: `radius`. (A
  /// legged scout's terrain safety is judged at its point, the paper's model; its body still
  /// has an extent that another agent must not touch.)
  double body_radius = -1.0;
  double contact_radius() const { return body_radius >= 0.0 ? body_radius : radius; }
};

/// The motion of a point over one period: the segment a -> b, or (when `arc`) the circular arc
/// from a around `centre` of radius `r`, starting at angle `theta0` and turning by `dtheta`.
struct Sweep {
  core::Vec2 a, b;
  bool arc = false;
  core::Vec2 centre;
  double r = 0.0, theta0 = 0.0, dtheta = 0.0;
  /// The point of the path nearest to p. O(1).
  core::Vec2 closest(core::Vec2 p) const;
  /// Distance from p to the path, metres. O(1).
  double distance(core::Vec2 p) const { return (p - closest(p)).norm(); }
  /// The path's point at parameter s in [0, 1].
  core::Vec2 at(double s) const;
  /// Path length, metres.
  double length() const;
};

/// Dynamic state of an agent.
struct AgentState {
  core::Vec2 position;
  double heading = 0.0;
  double distance = 0.0;  ///< path length travelled, metres
  /// Periods in which some point of the body swept over the period had f < h (or could not be
  /// shown to have f >= h within the evaluation budget: counted, conservatively, as unsafe).
  std::int64_t unsafe_steps = 0;
  std::int64_t undecided_steps = 0;  ///< of those, the ones counted only for want of budget
  bool trapped = false;              ///< f < h was reached: the agent cannot move any more
  Sweep motion;                      ///< the path of the last step (a point when it stood)
};

/// Whether some point within `radius` of the path of `sweep` has f < h, decided by branch and
/// bound with the field's proven Lipschitz bound L over a quadtree of squares covering the body:
/// for a square of centre c and circumradius R that meets the body, w is the body's point
/// nearest to c (c itself when c is on the body); f(w) < h is a witness; f(w) - L (R + |c - w|)
/// >= h proves f >= h on the square; otherwise its 4 quarters are examined. Exact for any field
/// whose bound holds (FeatureField, RasterField). When `max_evaluations` terrain evaluations do not
/// settle it (f within about L times the square size of h along the body), returns true and sets
/// `*undecided`. Cost: O(length / radius) evaluations where f - h >> L radius, more near the f = h
/// contour.
bool swept_below(const TerrainField& field, const Sweep& sweep, double radius, double h,
                 bool* undecided = nullptr, int max_evaluations = 100000);

/// One terrain, several agents, a threshold h. Time advances only through step(dt).
class World {
 public:
  /// @param h the traversability threshold below which an agent is trapped
  World(std::shared_ptr<const TerrainField> field, double h, std::vector<AgentSpec> agents);

  /// Holonomic velocity for a kPoint agent (m/s), clamped to its speed limit.
  void command_velocity(std::size_t agent, core::Vec2 velocity);
  /// (v, omega) for a kUnicycle agent, clamped to its limits.
  void command_unicycle(std::size_t agent, double v, double omega);

  /// Integrates every agent over dt seconds (exact for constant commands: a segment for point
  /// agents, a circular arc for unicycles), then counts an unsafe step for each agent whose body
  /// disc, swept along that whole motion, touches f < h (swept_below), and traps it. Then counts
  /// a contact for every pair of agents whose body discs (contact_radius) overlap at some instant
  /// of the period: the distance of the two motions at equal times, sampled at 33 instants, less
  /// the most the pair can close between samples (the sum of the motions' lengths / 64). Commands
  /// persist. O(agents² + agents x swept_below).
  void step(double dt);
  /// Periods in which some pair of agents was in contact, and the closest distance between two
  /// agents' bodies seen so far (metres; negative: overlap; +inf with one agent).
  std::int64_t contacts() const { return contacts_; }
  double closest_approach() const { return closest_; }

  core::SimTime now() const { return now_; }
  double now_seconds() const { return static_cast<double>(now_) * 1e-9; }
  std::size_t agent_count() const { return specs_.size(); }
  const AgentSpec& spec(std::size_t agent) const { return specs_[agent]; }
  const AgentState& state(std::size_t agent) const { return states_[agent]; }
  /// Ground truth f(p) (for scoring and pictures; never given to the algorithm).
  double truth(core::Vec2 p) const { return field_->value(p); }
  double threshold() const { return h_; }
  const TerrainField& field() const { return *field_; }

 private:
  std::shared_ptr<const TerrainField> field_;
  double h_;
  std::vector<AgentSpec> specs_;
  std::vector<AgentState> states_;
  std::vector<core::Vec2> velocity_;
  std::vector<double> v_, omega_;
  core::SimTime now_ = 0;
  std::int64_t contacts_ = 0;
  double closest_ = std::numeric_limits<double>::infinity();
};

}  // namespace saegt::sim
