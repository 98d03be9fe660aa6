#include "saegt/sim/world.hpp"

#include <algorithm>
#include <cmath>
#include <queue>
#include <utility>
#include <vector>

#include "saegt/core/error.hpp"
#include "saegt/core/format.hpp"

namespace saegt::sim {

using core::format_number;
using core::Vec2;

ProprioceptiveSensor::ProprioceptiveSensor(std::shared_ptr<const TerrainField> field, double sigma,
                                           std::uint64_t seed)
    : field_(std::move(field)), sigma_(sigma), rng_(seed), noise_(0.0, 1.0) {
  SAEGT_THROW_UNLESS(std::isfinite(sigma) && sigma >= 0.0, "sensor.noise", format_number(sigma),
                     "a finite number >= 0");
}

double ProprioceptiveSensor::measure(Vec2 p) {
  return field_->value(p) + sigma_ * noise_(rng_);
}

double Sweep::length() const {
  return arc ? std::abs(r * dtheta) : (b - a).norm();
}

Vec2 Sweep::at(double s) const {
  if (!arc) return a + (b - a) * s;
  const double t = theta0 + dtheta * s;
  return centre + Vec2{r * std::cos(t), r * std::sin(t)};
}

Vec2 Sweep::closest(Vec2 p) const {
  if (!arc) {
    const Vec2 ab = b - a;
    const double len2 = ab.squared_norm();
    double t = len2 > 0.0 ? ((p.x - a.x) * ab.x + (p.y - a.y) * ab.y) / len2 : 0.0;
    t = std::clamp(t, 0.0, 1.0);
    return a + ab * t;
  }
  const Vec2 end0 = at(0.0), end1 = at(1.0);
  const Vec2 nearer_end = (p - end0).squared_norm() <= (p - end1).squared_norm() ? end0 : end1;
  const Vec2 d = p - centre;
  if (d.squared_norm() == 0.0) return end0;  // every arc point is at distance r
  // The angle of p around the centre, measured from theta0 in the direction of the turn.
  double phi = std::atan2(d.y, d.x) - theta0;
  if (dtheta < 0) phi = -phi;
  phi = std::fmod(phi, 2 * M_PI);
  if (phi < 0) phi += 2 * M_PI;
  if (phi <= std::abs(dtheta)) return centre + d * (r / d.norm());
  return nearer_end;
}

bool swept_below(const TerrainField& field, const Sweep& sweep, double radius, double h,
                 bool* undecided, int max_evaluations) {
  const double L = field.lipschitz_bound();
  int evaluations = 0;
  // Squares (centre, half side) covering the swept body: a quadtree over its bounding box, so
  // that refinement never overlaps (4 children of half the side).
  double x0 = std::min(sweep.a.x, sweep.b.x), x1 = std::max(sweep.a.x, sweep.b.x);
  double y0 = std::min(sweep.a.y, sweep.b.y), y1 = std::max(sweep.a.y, sweep.b.y);
  if (sweep.arc) {
    for (int i = 1; i < 16; ++i) {
      const Vec2 q = sweep.at(i / 16.0);
      x0 = std::min(x0, q.x), x1 = std::max(x1, q.x), y0 = std::min(y0, q.y),
      y1 = std::max(y1, q.y);
    }
    // Chords of 1/16 of the arc stay within its sagitta of it.
    const double sag = sweep.r * (1.0 - std::cos(std::abs(sweep.dtheta) / 32.0));
    x0 -= sag, x1 += sag, y0 -= sag, y1 += sag;
  }
  x0 -= radius, x1 += radius, y0 -= radius, y1 += radius;
  const double side = std::max(std::max(x1 - x0, y1 - y0) / 64.0, std::max(2.0 * radius, 0.05));
  const int nx = std::max(1, static_cast<int>(std::ceil((x1 - x0) / side)));
  const int ny = std::max(1, static_cast<int>(std::ceil((y1 - y0) / side)));
  // Best first: the square with the lowest lower bound of f is refined first, so a witness is
  // found at the coarsest level that shows one, and the budget goes where f comes near h.
  struct Square {
    double bound;  // lower bound of f on the square's part of the body
    Vec2 c;
    double half;
    bool operator<(const Square& o) const { return bound > o.bound; }  // min-heap
  };
  std::priority_queue<Square> open;
  bool witness = false;
  // Evaluates one square: a witness ends the search, a proven square is dropped, the rest wait.
  auto examine = [&](Vec2 c, double half) {
    const double reach = half * std::sqrt(2.0) * (1.0 + 1e-12) + 1e-15;  // centre to corner
    const Vec2 on_path = sweep.closest(c);
    const double dist = (c - on_path).norm();
    if (dist > radius + reach) return;  // the square misses the body
    // w: the body's point nearest to c (within the square's reach of c).
    const Vec2 w = dist <= radius ? c : on_path + (c - on_path) * (radius / dist);
    const double fw = field.value(w);
    ++evaluations;
    if (fw < h) {
      witness = true;  // a point of the body with f < h
      return;
    }
    const double bound = fw - L * (reach + (c - w).norm());
    if (bound >= h) return;  // f >= h on the whole square
    open.push({bound, c, half});
  };
  for (int j = 0; j < ny && !witness; ++j) {
    for (int i = 0; i < nx && !witness; ++i) {
      examine({x0 + (i + 0.5) * side, y0 + (j + 0.5) * side}, 0.5 * side);
    }
  }
  while (!witness && !open.empty()) {
    const Square sq = open.top();
    open.pop();
    if (evaluations + 4 > max_evaluations || sq.half < 1e-9) {
      if (undecided != nullptr) *undecided = true;
      return true;  // not settled: counted as unsafe
    }
    const double q = 0.5 * sq.half;
    for (const Vec2 d : {Vec2{-q, -q}, Vec2{q, -q}, Vec2{-q, q}, Vec2{q, q}}) {
      examine(sq.c + d, q);
      if (witness) break;
    }
  }
  return witness;
}

World::World(std::shared_ptr<const TerrainField> field, double h, std::vector<AgentSpec> agents)
    : field_(std::move(field)), h_(h), specs_(std::move(agents)) {
  for (std::size_t i = 0; i < specs_.size(); ++i) {
    const AgentSpec& s = specs_[i];
    SAEGT_THROW_UNLESS(std::isfinite(s.max_speed) && s.max_speed > 0.0, s.name + ".speed",
                       format_number(s.max_speed), "a speed > 0 (m/s)");
    SAEGT_THROW_UNLESS(std::isfinite(s.max_turn_rate) && s.max_turn_rate > 0.0,
                       s.name + ".max_turn_rate", format_number(s.max_turn_rate),
                       "a turn rate > 0 (rad/s)");
    SAEGT_THROW_UNLESS(std::isfinite(s.radius) && s.radius >= 0.0, s.name + ".radius",
                       format_number(s.radius), "a body radius >= 0 (metres)");
    AgentState st;
    st.position = s.start;
    st.heading = s.heading;
    st.motion.a = st.motion.b = s.start;
    if (swept_below(*field_, st.motion, s.radius, h_)) st.trapped = true;
    states_.push_back(st);
  }
  velocity_.assign(specs_.size(), Vec2{0, 0});
  v_.assign(specs_.size(), 0.0);
  omega_.assign(specs_.size(), 0.0);
}

void World::command_velocity(std::size_t agent, Vec2 velocity) {
  const double n = velocity.norm();
  const double vmax = specs_[agent].max_speed;
  velocity_[agent] = n > vmax ? velocity * (vmax / n) : velocity;
}

void World::command_unicycle(std::size_t agent, double v, double omega) {
  v_[agent] = std::clamp(v, -specs_[agent].max_speed, specs_[agent].max_speed);
  omega_[agent] = std::clamp(omega, -specs_[agent].max_turn_rate, specs_[agent].max_turn_rate);
}

void World::step(double dt) {
  for (std::size_t i = 0; i < specs_.size(); ++i) {
    AgentState& st = states_[i];
    Sweep sweep;
    sweep.a = sweep.b = st.position;
    if (!st.trapped) {
      const Vec2 before = st.position;
      if (specs_[i].kind == AgentKind::kPoint) {
        st.position = st.position + velocity_[i] * dt;
        sweep.b = st.position;
      } else {
        const double v = v_[i], w = omega_[i];
        if (std::abs(w) < 1e-12) {
          st.position = st.position + Vec2{std::cos(st.heading), std::sin(st.heading)} * (v * dt);
          sweep.b = st.position;
        } else {
          const double th1 = st.heading + w * dt;
          st.position = st.position + Vec2{(std::sin(th1) - std::sin(st.heading)) * v / w,
                                           (std::cos(st.heading) - std::cos(th1)) * v / w};
          // The arc's centre is v / w to the left of the heading; the point starts at angle
          // heading - pi/2 around it (for the signed radius rho = v / w).
          const double rho = v / w;
          sweep.b = st.position;
          if (rho != 0.0) {
            sweep.arc = true;
            sweep.centre = before + Vec2{-std::sin(st.heading), std::cos(st.heading)} * rho;
            sweep.r = std::abs(rho);
            const Vec2 d = before - sweep.centre;
            sweep.theta0 = std::atan2(d.y, d.x);
            sweep.dtheta = w * dt;
          }
          st.heading = std::remainder(th1, 2 * M_PI);
        }
      }
      st.distance += (st.position - before).norm();
    }
    st.motion = sweep;
    bool undecided = false;
    if (swept_below(*field_, sweep, specs_[i].radius, h_, &undecided)) {
      ++st.unsafe_steps;
      if (undecided) ++st.undecided_steps;
      st.trapped = true;
    }
  }
  bool contact = false;
  for (std::size_t i = 0; i < specs_.size(); ++i) {
    for (std::size_t j = i + 1; j < specs_.size(); ++j) {
      const Sweep &mi = states_[i].motion, &mj = states_[j].motion;
      const double reach = specs_[i].contact_radius() + specs_[j].contact_radius();
      const double slack = (mi.length() + mj.length()) / 64.0;
      double d = std::numeric_limits<double>::infinity();
      for (int k = 0; k <= 32; ++k) {
        const double s = k / 32.0;
        d = std::min(d, (mi.at(s) - mj.at(s)).norm());
      }
      closest_ = std::min(closest_, d - slack - reach);
      if (d - slack < reach) contact = true;
    }
  }
  if (contact) ++contacts_;
  now_ += static_cast<core::SimTime>(std::llround(dt * 1e9));
}

}  // namespace saegt::sim
