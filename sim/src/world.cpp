#include "saegt/sim/world.hpp"

#include <algorithm>
#include <cmath>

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

World::World(std::shared_ptr<const TerrainField> field, double h, std::vector<AgentSpec> agents)
    : field_(std::move(field)), h_(h), specs_(std::move(agents)) {
  for (std::size_t i = 0; i < specs_.size(); ++i) {
    const AgentSpec& s = specs_[i];
    SAEGT_THROW_UNLESS(std::isfinite(s.max_speed) && s.max_speed > 0.0, s.name + ".speed",
                       format_number(s.max_speed), "a speed > 0 (m/s)");
    SAEGT_THROW_UNLESS(std::isfinite(s.max_turn_rate) && s.max_turn_rate > 0.0,
                       s.name + ".max_turn_rate", format_number(s.max_turn_rate),
                       "a turn rate > 0 (rad/s)");
    AgentState st;
    st.position = s.start;
    st.heading = s.heading;
    if (field_->value(s.start) < h_) st.trapped = true;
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
    if (!st.trapped) {
      const Vec2 before = st.position;
      if (specs_[i].kind == AgentKind::kPoint) {
        st.position = st.position + velocity_[i] * dt;
      } else {
        const double v = v_[i], w = omega_[i];
        if (std::abs(w) < 1e-12) {
          st.position = st.position + Vec2{std::cos(st.heading), std::sin(st.heading)} * (v * dt);
        } else {
          const double th1 = st.heading + w * dt;
          st.position = st.position + Vec2{(std::sin(th1) - std::sin(st.heading)) * v / w,
                                           (std::cos(st.heading) - std::cos(th1)) * v / w};
          st.heading = std::remainder(th1, 2 * M_PI);
        }
      }
      st.distance += (st.position - before).norm();
    }
    if (field_->value(st.position) < h_) {
      ++st.unsafe_steps;
      st.trapped = true;
    }
  }
  now_ += static_cast<core::SimTime>(std::llround(dt * 1e9));
}

}  // namespace saegt::sim
