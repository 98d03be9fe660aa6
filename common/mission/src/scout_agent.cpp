#include "saegt/mission/scout_agent.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "saegt/geometry/certified_region.hpp"

namespace saegt::mission {

std::vector<geometry::PolygonWithHoles> published_polygons(const ScoutMission& scout,
                                                           const core::Grid& grid,
                                                           core::Vec2 position) {
  // Built from the certificate as receivers decode it (radii rounded down to the wire's quantum),
  // so that every receiver's exact check of the polygons against the discs passes.
  if (auto e =
          geometry::exact_component(grid, safety::quantise_down(scout.certificate()), position)) {
    return {std::move(e->polygon)};
  }
  return {};
}

std::vector<geometry::PolygonWithHoles> published_polygons(const ScoutMission& scout,
                                                           const core::Grid& grid,
                                                           std::vector<core::Vec2> positions) {
  std::sort(positions.begin(), positions.end(),
            [](core::Vec2 a, core::Vec2 b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
  const safety::Certificate quantised = safety::quantise_down(scout.certificate());
  std::vector<geometry::PolygonWithHoles> out;
  std::vector<geometry::CellMask> seen;
  for (const core::Vec2& p : positions) {
    const auto cell = grid.cell_of(p);
    if (!cell) continue;
    if (std::any_of(seen.begin(), seen.end(),
                    [&](const geometry::CellMask& c) { return c[*cell] != 0; })) {
      continue;
    }
    if (auto e = geometry::exact_component(grid, quantised, p)) {
      seen.push_back(std::move(e->component));
      out.push_back(std::move(e->polygon));
    }
  }
  return out;
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t i =
      std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())));
  return v[i];
}

ScoutAgent::ScoutAgent(const core::Grid& grid, const ScoutParams& params,
                       const std::vector<core::CellIndex>& initial_safe, core::Vec2 start,
                       double dt)
    : grid_(grid), dt_(dt), mission_(grid, params, initial_safe, start) {}

double ScoutAgent::step_ms(double q) const {
  return quantile(step_ms_, q);
}

ScoutAnswer ScoutAgent::run(core::Vec2 position, std::vector<gp::Measurement> readings,
                            bool bootstrap, bool fleet_time_step, bool timed) {
  const int t_before = mission_.explorer().t();
  if (bootstrap) {
    mission_.bootstrap(readings);
    readings.clear();
  }
  const auto c0 = std::chrono::steady_clock::now();
  const ScoutCommand cmd = mission_.tick(position, dt_, readings, fleet_time_step);
  const auto c1 = std::chrono::steady_clock::now();
  ScoutAnswer a;
  if (mission_.explorer().t() != t_before) {
    ++certificate_seq_;
    a.time_step = true;
    if (timed) step_ms_.push_back(std::chrono::duration<double, std::milli>(c1 - c0).count());
  }
  a.done = mission_.done();
  if (!a.done) {
    a.velocity = cmd.velocity;
    a.measure = cmd.measure;
    a.closes = cmd.closes;
    a.claim = mission_.claim();
  }
  a.certificate_seq = certificate_seq_;
  ++next_tick_;
  return a;
}

ScoutAnswer ScoutAgent::step(const ScoutTick& tick) {
  mission_.set_others(tick.others);
  mission_.set_claims(tick.claims);
  ScoutAnswer a = run(tick.position, tick.readings, tick.bootstrap && tick.tick == 0,
                      tick.fleet_time_step, true);
  if (!tick.others.empty() && (a.velocity.x != 0.0 || a.velocity.y != 0.0)) {
    const core::Vec2 a0 = tick.position, a1 = tick.position + a.velocity * dt_;
    const core::Vec2 ab = a1 - a0;
    const double l2 = ab.x * ab.x + ab.y * ab.y;
    for (const auto& o : tick.others) {
      const double t =
          std::clamp(((o.position - a0).x * ab.x + (o.position - a0).y * ab.y) / l2, 0.0, 1.0);
      const double gap = mission_.params().body_radius + o.radius + o.max_speed * dt_ + 0.01 +
                         mission_.params().agent_margin;
      const double closest = (o.position - (a0 + ab * t)).norm();
      // Within the gap already (e.g. landed side by side): only steps that do not approach.
      if (closest < gap && closest < (o.position - a0).norm() - 1e-12) {
        a.velocity = {0.0, 0.0};
        ++yields_;
        break;
      }
    }
  }
  return a;
}

std::optional<std::string> ScoutAgent::replay(const ScoutHistory& h) {
  auto inside = [&](core::Vec2 p) {
    return std::isfinite(p.x) && std::isfinite(p.y) && grid_.cell_of(p).has_value();
  };
  for (const core::Vec2& p : h.positions) {
    if (!inside(p)) return "history: a position is not a finite point inside the grid";
  }
  for (const auto& [t, rs] : h.readings) {
    for (const auto& r : rs) {
      if (!std::isfinite(r.value) || !inside(r.position)) {
        return "history: a reading at tick " + std::to_string(t) +
               " is not finite or not inside the grid";
      }
    }
  }
  const std::uint64_t n = h.next_tick;
  // n + 1 positions (written so that n = UINT64_MAX cannot wrap around).
  if (h.positions.empty() || n > h.positions.size() - 1) {
    return "history: " + std::to_string(h.positions.size()) + " positions for tick " +
           std::to_string(n) + ", expected " + std::to_string(n + 1);
  }
  for (const auto& [t, os] : h.others) {
    for (const auto& o : os) {
      if (!std::isfinite(o.position.x) || !std::isfinite(o.position.y) ||
          !std::isfinite(o.radius) || !std::isfinite(o.max_speed) || o.radius < 0.0 ||
          o.max_speed < 0.0) {
        return "history: another agent at tick " + std::to_string(t) +
               " is not a finite disc with radius >= 0 and max_speed >= 0";
      }
    }
  }
  for (const auto& [t, cs] : h.claims) {
    for (const auto& c : cs) {
      if (!std::isfinite(c.position.x) || !std::isfinite(c.position.y)) {
        return "history: a subgoal claim at tick " + std::to_string(t) + " is not a finite point";
      }
    }
  }
  std::vector<std::uint64_t> steps = h.fleet_time_steps;
  std::sort(steps.begin(), steps.end());
  for (std::uint64_t k = 0; k < n && !mission_.done(); ++k) {
    if (const auto o = h.others.find(k); o != h.others.end()) mission_.set_others(o->second);
    if (const auto c = h.claims.find(k); c != h.claims.end()) mission_.set_claims(c->second);
    const auto it = h.readings.find(k);
    run(h.positions[k], it != h.readings.end() ? it->second : std::vector<gp::Measurement>{},
        k == 0 && h.bootstrap, std::binary_search(steps.begin(), steps.end(), k), false);
  }
  next_tick_ = n;
  return std::nullopt;
}

}  // namespace saegt::mission
