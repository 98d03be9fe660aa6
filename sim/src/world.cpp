#include "saegt/sim/world.hpp"

#include <algorithm>
#include <cmath>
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

double Sweep::distance(Vec2 p) const {
  if (!arc) {
    const Vec2 ab = b - a;
    const double len2 = ab.squared_norm();
    double t = len2 > 0.0 ? ((p.x - a.x) * ab.x + (p.y - a.y) * ab.y) / len2 : 0.0;
    t = std::clamp(t, 0.0, 1.0);
    return (p - (a + ab * t)).norm();
  }
  // The angle of p around the centre, measured from theta0 in the direction of the turn.
  const Vec2 d = p - centre;
  const double dist_end = std::min((p - a).norm(), (p - b).norm());
  if (d.squared_norm() == 0.0) return std::min(r, dist_end);
  const double sweep = std::abs(dtheta);
  double phi = std::atan2(d.y, d.x) - theta0;
  if (dtheta < 0) phi = -phi;
  phi = std::fmod(phi, 2 * M_PI);
  if (phi < 0) phi += 2 * M_PI;
  if (phi <= sweep) return std::abs(d.norm() - r);
  return dist_end;
}

bool swept_below(const TerrainField& field, const Sweep& sweep, double radius, double h,
                 bool* undecided, int max_evaluations) {
  const double L = field.lipschitz_bound();
  int evaluations = 0;
  bool out_of_budget = false;
  // Stack of discs (centre, R) that together cover the swept body.
  std::vector<std::pair<Vec2, double>> stack;
  const double len = sweep.length();
  const int pieces = std::max(1, static_cast<int>(std::ceil(len / std::max(2.0 * radius, 0.05))));
  const double half = len / (2.0 * pieces);
  for (int i = 0; i < pieces; ++i) {
    stack.push_back({sweep.at((i + 0.5) / pieces), radius + half * (1.0 + 1e-9) + 1e-12});
  }
  while (!stack.empty()) {
    const auto [c, R] = stack.back();
    stack.pop_back();
    const double dist = sweep.distance(c);
    if (dist > radius + R) continue;  // the disc misses the body
    if (evaluations >= max_evaluations) {
      out_of_budget = true;
      break;
    }
    const double fc = field.value(c);
    ++evaluations;
    if (fc < h && dist <= radius) return true;  // a witness on the body
    if (fc - L * R >= h) continue;              // f >= h on the whole disc
    if (R < 1e-9) {
      out_of_budget = true;
      break;
    }
    // Seven discs of radius R / 2 cover D(c, R): the centre one and six at distance
    // R sqrt(3) / 2 (a hair larger for rounding).
    const double r2 = 0.5 * R * (1.0 + 1e-9), d6 = R * std::sqrt(3.0) / 2.0;
    stack.push_back({c, r2});
    for (int k = 0; k < 6; ++k) {
      const double t = k * M_PI / 3.0;
      stack.push_back({c + Vec2{d6 * std::cos(t), d6 * std::sin(t)}, r2});
    }
  }
  if (out_of_budget && undecided != nullptr) *undecided = true;
  return out_of_budget;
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
  now_ += static_cast<core::SimTime>(std::llround(dt * 1e9));
}

}  // namespace saegt::sim
