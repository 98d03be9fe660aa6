#include "saegt/mission/scout_mission.hpp"

#include "saegt/geometry/polygon_check.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <string>

#include "saegt/core/error.hpp"
#include "saegt/core/format.hpp"

namespace saegt::mission {

using core::format_number;
using core::Vec2;

void ScoutParams::validate() const {
  explorer.validate();
  SAEGT_THROW_UNLESS(std::isfinite(footstep_length) && footstep_length > 0.0,
                     "sensor.footstep_length", format_number(footstep_length),
                     "a length > 0 (metres)");
  SAEGT_THROW_UNLESS(std::isfinite(speed) && speed > 0.0, "scout.speed", format_number(speed),
                     "a speed > 0 (m/s)");
  SAEGT_THROW_UNLESS(std::isfinite(goal_clearance) && goal_clearance >= 0.0,
                     "mission.goal_clearance", format_number(goal_clearance), "metres >= 0");
  SAEGT_THROW_UNLESS(std::isfinite(goal_tolerance) && goal_tolerance >= 0.0,
                     "mission.goal_tolerance", format_number(goal_tolerance),
                     "a distance >= 0 (metres)");
  SAEGT_THROW_UNLESS(max_iterations >= 1, "mission.max_iterations", std::to_string(max_iterations),
                     "an integer >= 1");
  for (std::size_t i = 0; i < waypoints.size(); ++i) {
    SAEGT_THROW_UNLESS(
        std::isfinite(waypoints[i].x) && std::isfinite(waypoints[i].y),
        "scout.waypoints[" + std::to_string(i) + "]",
        "[" + format_number(waypoints[i].x) + ", " + format_number(waypoints[i].y) + "]",
        "a finite point in metres");
  }
  SAEGT_THROW_UNLESS(std::isfinite(body_radius) && body_radius >= 0.0, "scout.body_radius",
                     format_number(body_radius), "metres >= 0");
  SAEGT_THROW_UNLESS(std::isfinite(agent_margin) && agent_margin >= 0.0, "scout.agent_margin",
                     format_number(agent_margin), "metres >= 0");
  SAEGT_THROW_UNLESS(agent_wait_ticks >= 1, "scout.agent_wait_ticks",
                     std::to_string(agent_wait_ticks), "an integer >= 1");
  SAEGT_THROW_UNLESS(agent_wait_rounds >= 1, "scout.agent_wait_rounds",
                     std::to_string(agent_wait_rounds), "an integer >= 1");
  SAEGT_THROW_UNLESS(std::isfinite(diffeo_smoothing_cells) && diffeo_smoothing_cells >= 0.0,
                     "mission.diffeo_smoothing", format_number(diffeo_smoothing_cells),
                     "cells >= 0");
  SAEGT_THROW_UNLESS(std::isfinite(diffeo_window_cells) && diffeo_window_cells >= 0.0,
                     "mission.diffeo_window", format_number(diffeo_window_cells), "cells >= 0");
  SAEGT_THROW_UNLESS(stall_ticks >= 1, "mission.stall_ticks", std::to_string(stall_ticks),
                     "an integer >= 1");
  SAEGT_THROW_UNLESS(std::isfinite(subgoal_spacing_cells) && subgoal_spacing_cells >= 0.0,
                     "fleet.subgoal_spacing", format_number(subgoal_spacing_cells), "cells >= 0");
}

const char* to_string(Outcome outcome) {
  switch (outcome) {
    case Outcome::kRunning:
      return "running";
    case Outcome::kReachedGoal:
      return "reached_goal";
    case Outcome::kNoFrontier:
      return "no_frontier";
    case Outcome::kIterationLimit:
      return "iteration_limit";
    case Outcome::kNoPath:
      return "no_path";
  }
  return "unknown";
}

ScoutMission::ScoutMission(const core::Grid& grid, const ScoutParams& params,
                           const std::vector<core::CellIndex>& initial_safe, Vec2 start)
    : grid_(grid),
      params_((params.validate(), params)),
      explorer_(
          grid,
          [&params] {
            explore::ExplorerParams e = params.explorer;
            if (!params.waypoints.empty()) e.goal = params.waypoints.front();
            return e;
          }(),
          initial_safe),
      certificate_(grid),
      planner_(grid) {
  SAEGT_THROW_UNLESS(grid_.cell_of(start).has_value(), "scout.start",
                     "[" + format_number(start.x) + ", " + format_number(start.y) + "]",
                     "a point inside the grid");
}

void ScoutMission::bootstrap(const std::vector<gp::Measurement>& readings) {
  batch_.insert(batch_.end(), readings.begin(), readings.end());
}

void ScoutMission::run_time_step() {
  if (!started_) {
    explorer_.advance();  // t = 1: S_1 = S_0, nothing observed yet
    started_ = true;
  }
  explorer_.observe(batch_);  // lines 12-14 with everything measured since the last step
  batch_.clear();
  explorer_.advance();  // lines 5-10
  certificate_ = safety::Certificate::from_safety(explorer_.safety());
}

bool ScoutMission::goal_area_certified(Vec2 goal) const {
  if (params_.goal_clearance <= 0.0) return true;
  const auto r = geometry::build_certified_region(grid_, certificate_, goal, params_.region);
  if (!r.region) return false;
  // The whole disc (not sampled points of its circle), with half a cell of slack as before.
  return geometry::disc_strictly_inside(r.region->exact, goal,
                                        params_.goal_clearance + 0.5 * grid_.resolution());
}

std::optional<explore::Subgoal> ScoutMission::fleet_subgoal() const {
  std::vector<Vec2> claimed;
  claimed.reserve(claims_.size());
  for (const SubgoalClaim& c : claims_) claimed.push_back(c.position);
  return explorer_.subgoal_unclaimed(claimed, params_.subgoal_spacing_cells * grid_.resolution());
}

bool ScoutMission::claim_clashes() const {
  if (!claim_) return false;
  const double spacing = params_.subgoal_spacing_cells * grid_.resolution();
  for (const SubgoalClaim& c : claims_) {
    if (c.precedes && (c.position - *claim_).norm() <= spacing) return true;
  }
  return false;
}

void ScoutMission::choose_target(Vec2 position) {
  path_.clear();
  target_.reset();
  claim_.reset();
  to_goal_ = false;
  reactive_leg_ = false;
  straight_leg_ = false;
  diffeo_leg_ = false;
  region_.reset();
  model_region_.reset();
  lf_.clear();
  const std::optional<explore::Subgoal> sub = fleet_subgoal();
  // At the goal but its surroundings are not certified yet: explore around it instead.
  const std::optional<Vec2> current = current_goal();
  const bool goal_pending = current && (position - *current).norm() <= params_.goal_tolerance;
  const std::optional<Vec2> goal = goal_pending ? std::nullopt : current;
  if (params_.controller != Controller::kGrid) {
    std::optional<Vec2> aim;
    if (goal && certificate_.contains(*goal)) {
      aim = *goal;
    } else if (sub) {
      aim = sub->position;
      claim_ = sub->position;
    }
    if (aim && plan_reactive_leg(position, *aim)) {
      // The subgoal projects to where the leg starts: measuring there again teaches the map
      // nothing about the subgoal (the scout would measure in place until the iteration limit).
      // Walk to the subgoal itself, straight inside the continuous certificate as a grid leg
      // does; the next leg returns to this point inside P first (plan_reactive_leg).
      if ((leg_target_ - leg_start_).norm() <= 1e-9 && (*aim - position).norm() > 1e-9 &&
          certificate_.covers_segment(position, *aim) &&
          clearance_.from(position).clear(position, *aim)) {
        reactive_leg_ = straight_leg_ = diffeo_leg_ = false;
        region_.reset();
        model_region_.reset();
        return_to_.reset();
        path_ = {position, *aim};
        return_point_ = leg_start_;
        ++excursions_;
        target_ = *aim;
        to_goal_ = goal && (*aim - *goal).norm() <= params_.goal_tolerance;
        return;
      }
      target_ = leg_target_;
      to_goal_ = goal && (leg_target_ - *goal).norm() <= params_.goal_tolerance;
      return;
    }
    if (aim) count_fallback("no certified polygon or waypoints: grid path");
  }
  claim_.reset();
  if (goal && certificate_.contains(*goal)) {
    if (auto p = planner_.plan(explorer_.safety(), certificate_, position, *goal, &clearance_)) {
      path_ = std::move(*p);
      target_ = *goal;
      to_goal_ = true;
      return;
    }
  }
  if (!sub) {
    outcome_ = Outcome::kNoFrontier;
    return;
  }
  if (auto p =
          planner_.plan(explorer_.safety(), certificate_, position, sub->position, &clearance_)) {
    path_ = std::move(*p);
    target_ = sub->position;
    claim_ = sub->position;
    return;
  }
  outcome_ = Outcome::kNoPath;
}

// The next leg, keeping clear of the other agents; when only they block it (the same target is
// reachable without them), wait instead of ending the mission.
void ScoutMission::plan_or_wait(Vec2 position) {
  clearance_ = {others_, params_.body_radius, params_.agent_margin};
  const auto fallbacks = fallback_reasons_;
  const long fallback_count = controller_fallbacks_;
  choose_target(position);
  if ((outcome_ == Outcome::kNoPath || outcome_ == Outcome::kNoFrontier) &&
      !clearance_.discs.empty()) {
    clearance_ = {};
    fallback_reasons_ = fallbacks;
    controller_fallbacks_ = fallback_count;
    outcome_ = Outcome::kRunning;
    choose_target(position);
    if (!done()) {  // blocked by agents only
      path_.clear();
      target_.reset();
      reactive_leg_ = false;
      straight_leg_ = false;
      diffeo_leg_ = false;
      region_.reset();
      model_region_.reset();
      lf_.clear();
      fallback_reasons_ = fallbacks;
      controller_fallbacks_ = fallback_count;
      phase_ = Phase::kWait;
      return;
    }
  }
  if (done()) return;
  phase_ = Phase::kMove;
  next_waypoint_ = 1;
  since_footstep_ = 0.0;
  add_reference(position);
}

// A grid leg's own path (it is the certified shortest path); for a reactive leg, the one the grid
// planner finds to the leg's target. O(|S| log |S|) for a reactive leg, O(n) for a grid leg.
void ScoutMission::add_reference(Vec2 position) {
  if (!target_) return;
  if (!reactive_leg_) {
    reference_path_m_ += core::polyline_length(path_);
  } else if (const auto p =
                 planner_.plan(explorer_.safety(), certificate_, position, leg_target_)) {
    reference_path_m_ += core::polyline_length(*p);
  }
}

// Fleets: held (standing still) with an agent that ranks before it within reach for half the
// wait, the scout gives way: a grid leg, clear of the agents, to the nearest certified cell at
// least a metre clear of every such agent's body, where it measures (a new subgoal follows).
// Two scouts bound for each other's places would otherwise hold each other up for good.
bool ScoutMission::give_way_if_held(Vec2 position) {
  if (phase_ != Phase::kMove) return false;
  const double reach = 2.0 * (params_.body_radius + params_.agent_margin) + 0.5;
  bool near = false;
  for (const core::AgentDisc& o : others_) {
    near = near || (o.precedes && (o.position - position).norm() <= o.radius + reach);
  }
  if (!near || (position - give_way_at_).norm() > 1e-12) {
    give_way_at_ = position;
    give_way_held_ = 0;
    return false;
  }
  if (++give_way_held_ <= params_.agent_wait_ticks / 2) return false;
  give_way_held_ = 0;
  std::vector<std::pair<double, core::CellIndex>> cells;
  for (core::CellIndex k : explorer_.safety().safe_cells()) {
    const Vec2 c = grid_.centre(k);
    bool clear = true;
    for (const core::AgentDisc& o : others_) {
      clear = clear && !(o.precedes && (o.position - c).norm() < o.radius + reach + 0.5);
    }
    if (clear) cells.push_back({(c - position).norm(), k});
  }
  if (!grid_leg_to_nearest(position, std::move(cells))) return false;
  claim_.reset();
  region_.reset();
  model_region_.reset();
  return_to_.reset();
  lf_.clear();
  next_waypoint_ = 1;
  since_footstep_ = 0.0;
  ++give_ways_;
  while (next_waypoint_ < path_.size() && (path_[next_waypoint_] - position).norm() <= 1e-12) {
    ++next_waypoint_;
  }
  return next_waypoint_ < path_.size();
}

// A grid leg, clear of the agents, to the first of the 32 nearest `cells` (distance, index) a
// path reaches. O(|cells| + 32 A*).
bool ScoutMission::grid_leg_to_nearest(Vec2 position,
                                       std::vector<std::pair<double, core::CellIndex>> cells) {
  const std::size_t n = std::min<std::size_t>(32, cells.size());
  std::partial_sort(cells.begin(), cells.begin() + static_cast<std::ptrdiff_t>(n), cells.end());
  clearance_ = {others_, params_.body_radius, params_.agent_margin};
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 c = grid_.centre(cells[i].second);
    if (auto p = planner_.plan(explorer_.safety(), certificate_, position, c, &clearance_)) {
      path_ = std::move(*p);
      target_ = c;
      to_goal_ = false;
      reactive_leg_ = false;
      straight_leg_ = false;
      diffeo_leg_ = false;
      add_reference(position);
      return true;
    }
  }
  return false;
}

// A grid leg to the certified cell nearest the blocked target that a path clear of the agents
// reaches (of the 32 nearest; the scout measures there). False when none is reachable.
bool ScoutMission::detour(Vec2 position) {
  std::optional<Vec2> aim;
  if (const auto goal = current_goal(); goal && certificate_.contains(*goal)) {
    aim = *goal;
  } else if (const auto sub = fleet_subgoal()) {
    aim = sub->position;
  }
  if (!aim) return false;
  std::vector<std::pair<double, core::CellIndex>> cells;
  for (core::CellIndex k = 0; k < grid_.size(); ++k) {
    if (explorer_.safety().is_safe(k)) cells.push_back({(grid_.centre(k) - *aim).norm(), k});
  }
  return grid_leg_to_nearest(position, std::move(cells));
}

// Octagons around the other agents within half a metre of their reach: each circumscribes the
// agent's body grown by what it can move in one period plus the scout's body, so a point outside
// it keeps the two bodies apart for the period. Agents the scout is already within are left to
// ScoutAgent's yield (it only allows steps that do not approach them).
std::vector<control::ConvexPolygon> ScoutMission::agent_obstacles(Vec2 position, double dt) const {
  std::vector<control::ConvexPolygon> out;
  constexpr double kPi = 3.14159265358979323846;
  const double circumscribe = 1.0 / std::cos(kPi / 8.0);
  for (const auto& o : others_) {
    const double r =
        (params_.body_radius + o.radius + o.max_speed * dt + 0.01 + params_.agent_margin) *
        circumscribe;
    const double d = (position - o.position).norm();
    if (d <= r || d > r + 0.5) continue;
    control::ConvexPolygon oct;
    for (int i = 0; i < 8; ++i) {
      const double a = kPi / 8.0 + i * kPi / 4.0;
      oct.push_back(o.position + Vec2{r * std::cos(a), r * std::sin(a)});
    }
    out.push_back(std::move(oct));
  }
  return out;
}

// The diffeomorphism's model of a leg: P smoothed by `tolerance` (geometry::smoothed_region), with
// a straight entry piece when the start lies outside it or within a quarter cell of its boundary
// (to the start projected a quarter cell inside) and a straight exit piece likewise for the
// target, both strictly inside P. Falls back to P smoothed around the start and the target kept
// inside, then to nullopt (the exact P). Inserts the pieces' inner points into path_.
std::optional<geometry::CertifiedRegion> ScoutMission::smoothed_leg(
    const geometry::CertifiedRegion& reg, Vec2 start, Vec2 target, double tolerance) {
  entry_ = exit_ = false;
  if (!(tolerance > 0.0)) return std::nullopt;
  const double margin = 0.25 * grid_.resolution();
  std::optional<geometry::Box> clip;
  if (params_.diffeo_window_cells > 0.0) {
    geometry::Box b{path_.front(), path_.front()};
    for (const Vec2& p : path_) {
      b.min = {std::min(b.min.x, p.x), std::min(b.min.y, p.y)};
      b.max = {std::max(b.max.x, p.x), std::max(b.max.y, p.y)};
    }
    const double e = params_.diffeo_window_cells * grid_.resolution();
    clip = geometry::Box{b.min - Vec2{e, e}, b.max + Vec2{e, e}};
  }
  if (auto m = geometry::smoothed_region(reg, tolerance, {}, clip)) {
    auto inner = [&](Vec2 p) -> std::optional<Vec2> {
      const auto q = geometry::project_inside(m->polygon, p, margin);
      if (!q) return std::nullopt;
      if ((*q - p).norm() <= 1e-12) return p;
      if (!geometry::segment_strictly_inside(reg.polygon, p, *q)) return std::nullopt;
      return q;
    };
    // Along the A* path first (no detour): the first point of the path from its end, within
    // three cells, that lies `margin` inside the smoothed polygon and in plain view (in P) of it.
    auto along = [&](bool from_start) -> bool {
      if (path_.size() < 2) return false;
      std::vector<Vec2> poly = path_;
      if (!from_start) std::reverse(poly.begin(), poly.end());
      const Vec2 p0 = poly.front();
      if (geometry::disc_strictly_inside(m->polygon, p0, margin)) return false;
      const double step = 0.1 * grid_.resolution(), limit = 3.0 * grid_.resolution();
      double walked = 0.0;
      for (std::size_t i = 1; i < poly.size() && walked <= limit; ++i) {
        const Vec2 a = poly[i - 1], d = poly[i] - poly[i - 1];
        const double len = d.norm();
        for (double t = step; t <= len + 1e-12 && walked + t <= limit; t += step) {
          const Vec2 q = a + d * (std::min(t, len) / len);
          if (geometry::disc_strictly_inside(m->polygon, q, margin) &&
              geometry::segment_strictly_inside(reg.polygon, p0, q)) {
            std::vector<Vec2> out{p0, q};
            out.insert(out.end(), poly.begin() + static_cast<std::ptrdiff_t>(i), poly.end());
            if (!from_start) std::reverse(out.begin(), out.end());
            path_ = std::move(out);
            return true;
          }
        }
        walked += len;
      }
      return false;
    };
    if (along(true)) entry_ = true;
    if (along(false)) exit_ = true;
    const auto a = entry_ ? std::optional<Vec2>(start) : inner(start);
    const auto b = exit_ ? std::optional<Vec2>(target) : inner(target);
    if (a && b && path_.size() >= 2) {
      if ((*a - start).norm() > 1e-12) {
        while (path_.size() > 2 && (path_[1] - *a).norm() < 0.5 * grid_.resolution()) {
          path_.erase(path_.begin() + 1);
        }
        path_.insert(path_.begin() + 1, *a);
        entry_ = true;
      }
      if ((*b - target).norm() > 1e-12) {
        while (path_.size() > 2 &&
               (path_[path_.size() - 2] - *b).norm() < 0.5 * grid_.resolution()) {
          path_.erase(path_.end() - 2);
        }
        path_.insert(path_.end() - 1, *b);
        exit_ = true;
      }
      // The waypoints between guide the model: those outside the smoothed polygon (cell centres
      // near a cut corner) are moved a quarter cell inside it.
      const std::size_t first = entry_ ? 2 : 1, last = path_.size() - (exit_ ? 2 : 1);
      for (std::size_t i = first; i < last; ++i) {
        if (!geometry::disc_strictly_inside(m->polygon, path_[i], 0.5 * margin)) {
          if (auto q = geometry::project_inside(m->polygon, path_[i], margin)) path_[i] = *q;
        }
      }
      return m;
    }
  }
  return geometry::smoothed_region(reg, tolerance, {start, target});
}

// A reactive leg: the certified polygon of the robot's component, the target (projected just
// inside it when it is not strictly inside), and A* waypoints over the
// component's cells (8-connected; a diagonal step needs both side cells, so every segment between
// consecutive centres lies in the polygon).
bool ScoutMission::plan_reactive_leg(Vec2 robot, Vec2 target) {
  return_to_.reset();
  Vec2 position = robot;
  geometry::RegionResult r =
      geometry::build_certified_region(grid_, certificate_, position, params_.region);
  // Back from a subgoal outside P (choose_target): the leg starts at the point it left P from,
  // reached by the straight certified segment it came along.
  std::optional<Vec2> back;
  if (!r && return_point_ && certificate_.covers_segment(robot, *return_point_) &&
      clearance_.from(robot).clear(robot, *return_point_)) {
    r = geometry::build_certified_region(grid_, certificate_, *return_point_, params_.region);
    if (r) back = position = *return_point_;
  }
  if (!r) return false;
  const geometry::CertifiedRegion& reg = *r.region;
  const geometry::CellMask& comp = reg.component;
  const geometry::PolygonWithHoles& poly = reg.polygon;
  if (!poly.strictly_contains(target)) {
    // Subgoals outside the polygon (other components, frontier cells whose squares are not
    // strictly certified) are replaced by the nearest point 1 % of a cell inside it.
    const auto projected = geometry::project_inside(poly, target, 0.01 * grid_.resolution());
    if (!projected) return false;
    target = *projected;
  }
  const auto from = grid_.cell_of(position), to = grid_.cell_of(target);
  if (!from || !to || !comp[*from] || !comp[*to]) return false;
  const planning::AgentClearance agents = clearance_.from(position);
  if (!agents.clear(target, target)) return false;
  // A* over the component.
  const std::size_t n = static_cast<std::size_t>(grid_.size());
  std::vector<double> g(n, std::numeric_limits<double>::infinity());
  std::vector<core::CellIndex> parent(n, -1);
  using Item = std::pair<double, core::CellIndex>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
  g[*from] = 0.0;
  open.push({(grid_.centre(*from) - target).norm(), *from});
  auto in = [&](int ix, int iy) { return grid_.in_bounds(ix, iy) && comp[grid_.index(ix, iy)]; };
  while (!open.empty()) {
    const auto [f, k] = open.top();
    open.pop();
    if (k == *to) break;
    if (f - (grid_.centre(k) - target).norm() > g[k] + 1e-12) continue;
    const int ix = grid_.ix(k), iy = grid_.iy(k);
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if ((dx == 0 && dy == 0) || !in(ix + dx, iy + dy)) continue;
        if (dx != 0 && dy != 0 && !(in(ix + dx, iy) && in(ix, iy + dy))) continue;
        const core::CellIndex j = grid_.index(ix + dx, iy + dy);
        if (!agents.discs.empty() && !agents.clear(k == *from ? position : grid_.centre(k),
                                                   j == *to ? target : grid_.centre(j))) {
          continue;
        }
        const double gj = g[k] + grid_.offset_distance(dx, dy);
        if (gj < g[j]) {
          g[j] = gj;
          parent[j] = k;
          open.push({gj + (grid_.centre(j) - target).norm(), j});
        }
      }
    }
  }
  if (!std::isfinite(g[*to])) return false;
  std::vector<Vec2> cells;
  for (core::CellIndex k = *to; k >= 0; k = parent[k]) cells.push_back(grid_.centre(k));
  std::reverse(cells.begin(), cells.end());
  path_ = {position};
  for (const Vec2& c : cells) {
    if ((c - path_.back()).norm() > 1e-12) path_.push_back(c);
  }
  if ((target - path_.back()).norm() > 1e-12) path_.push_back(target);
  pieces_.clear();
  for (const auto& obstacle : reg.obstacle_pieces) {
    pieces_.insert(pieces_.end(), obstacle.begin(), obstacle.end());
  }
  region_ = reg;
  reactive_leg_ = true;
  aim_ = static_cast<std::size_t>(-1);
  diffeo_leg_ = false;
  model_goal_for_ = static_cast<std::size_t>(-1);
  straight_leg_ = false;
  if (params_.controller == Controller::kDiffeomorphic && params_.straight_legs &&
      geometry::segment_strictly_inside(reg.polygon, position, target) &&
      agents.clear(position, target)) {
    straight_leg_ = true;
    ++straight_legs_;
    path_ = {position, target};
    model_region_.reset();
  } else if (params_.controller == Controller::kDiffeomorphic) {
    const double res = grid_.resolution();
    control::DiffeoParams dp = params_.diffeo_cells;
    dp.epsilon *= res;
    dp.collar *= res;
    dp.mu1 *= res;
    dp.ray_offset *= res;
    try {
      control::Diffeomorphism d({}, dp);
      model_region_ = smoothed_leg(reg, position, target, params_.diffeo_smoothing_cells * res);
      const geometry::CertifiedRegion& mr = model_region_ ? *model_region_ : reg;
      model_pieces_.clear();
      for (const auto& obstacle : mr.obstacle_pieces) {
        model_pieces_.insert(model_pieces_.end(), obstacle.begin(), obstacle.end());
      }
      for (std::size_t o = 0; o < mr.obstacle_pieces.size(); ++o) {
        if (o < mr.pockets.size()) {
          d.add_boundary_obstacle(mr.obstacle_pieces[o], mr.workspace);
        } else {
          d.add_interior_obstacle(mr.obstacle_pieces[o], mr.workspace);
        }
      }
      d.separate_collars();
      diffeo_ = std::move(d);
      diffeo_leg_ = true;
    } catch (const core::ConfigError&) {
      // e.g. a pocket touching the border only at a point (a pinch)
      count_fallback("diffeomorphism not constructible: fallback");
    }
  }
  leg_target_ = target;
  leg_start_ = position;
  return_to_ = back;
  return_point_.reset();
  best_distance_ = std::numeric_limits<double>::infinity();
  stalled_ = 0;
  return true;
}

void ScoutMission::fall_back_to_grid(Vec2 position) {
  count_fallback("fallback stall or refusal: grid path");
  return_to_.reset();
  reactive_leg_ = false;
  straight_leg_ = false;
  diffeo_leg_ = false;
  lf_.clear();
  region_.reset();
  model_region_.reset();
  next_waypoint_ = 1;
  clearance_ = {others_, params_.body_radius, params_.agent_margin};
  if (auto p =
          planner_.plan(explorer_.safety(), certificate_, position, leg_target_, &clearance_)) {
    path_ = std::move(*p);
  } else if (!others_.empty() &&
             planner_.plan(explorer_.safety(), certificate_, position, leg_target_)) {
    path_.clear();  // only the other agents block it: wait for them, then plan the leg again
    target_.reset();
    waited_ = 0;
    phase_ = Phase::kWait;
  } else {
    outcome_ = Outcome::kNoPath;
  }
}

// One period straight toward `to` at full speed, landing on it when within reach; footstep
// measurements counted. Sets `landing` when the period ends on `to`.
ScoutCommand ScoutMission::straight_step(Vec2 position, Vec2 to, double dt, bool& landing) {
  const Vec2 d = to - position;
  const double dist = d.norm(), reach = params_.speed * dt;
  ScoutCommand cmd;
  landing = dist <= reach;
  cmd.velocity = landing ? d * (1.0 / dt) : d * (params_.speed / dist);
  if (params_.measurement == MeasurementMode::kFootstep) {
    since_footstep_ += std::min(dist, reach);
    if (since_footstep_ >= params_.footstep_length) {
      since_footstep_ = 0.0;
      cmd.measure = true;
    }
  }
  return cmd;
}

// straight_step() toward the path's next waypoint `to`; landing on the path's last one ends the
// leg with a measurement there.
ScoutCommand ScoutMission::waypoint_step(Vec2 position, Vec2 to, double dt) {
  bool landing = false;
  ScoutCommand cmd = straight_step(position, to, dt, landing);
  if (landing && next_waypoint_ + 1 == path_.size()) {
    phase_ = Phase::kMeasure;
    cmd.measure = true;
  }
  return cmd;
}

ScoutCommand ScoutMission::reactive_tick(Vec2 position, double dt) {
  // Held still by its owner's yield on a straight piece (which the progress test below does not
  // see) for as long as a stall: the grid path, which waits for the agents or plans around them.
  if (!others_.empty() && (position - reactive_still_at_).norm() <= 1e-12) {
    if (++reactive_still_ > params_.stall_ticks) {
      reactive_still_ = 0;
      fall_back_to_grid(position);
      return {{0.0, 0.0}, false};
    }
  } else {
    reactive_still_ = 0;
    reactive_still_at_ = position;
  }
  if (return_to_) {  // back into P first, along the certified segment the scout came by
    bool landing = false;
    const ScoutCommand cmd = straight_step(position, *return_to_, dt, landing);
    if (landing) return_to_.reset();
    return cmd;
  }
  // Intermediate waypoints count as passed within a quarter cell (the diffeomorphic controller
  // approaches them smoothly); the last one only when reached.
  const double pass = diffeo_leg_ ? 0.25 * grid_.resolution() : 1e-9;
  // (A straight entry piece is walked to its end: the model starts there.)
  while (next_waypoint_ + 1 < path_.size() && !(entry_ && model_region_ && next_waypoint_ == 1) &&
         (path_[next_waypoint_] - position).norm() <= pass) {
    ++next_waypoint_;
  }
  while (next_waypoint_ < path_.size() && (path_[next_waypoint_] - position).norm() <= 1e-9) {
    ++next_waypoint_;
  }
  if (next_waypoint_ >= path_.size()) {
    phase_ = Phase::kMeasure;
    return {{0.0, 0.0}, true};
  }
  const geometry::CertifiedRegion& reg = *region_;
  // Aim at the farthest of the next few waypoints in plain view inside the polygon; the view is
  // re-examined every 10 periods (and when the aim is passed), point-in-polygon tests being the
  // costly part of a reactive period.
  const geometry::PolygonWithHoles& view =
      diffeo_leg_ && model_region_ ? model_region_->polygon : reg.polygon;
  if (entry_ && model_region_ && diffeo_leg_ && next_waypoint_ == 1) {
    aim_ = 1;  // the straight entry piece first
  } else if (aim_ < next_waypoint_ || aim_ >= path_.size() || aim_age_++ >= 10) {
    aim_age_ = 0;
    std::size_t aim = next_waypoint_;
    const double res = grid_.resolution();
    for (std::size_t j = next_waypoint_ + 1; j < std::min(path_.size(), next_waypoint_ + 6); ++j) {
      const Vec2 d = path_[j] - position;
      const int samples = static_cast<int>(std::ceil(d.norm() / (0.5 * res))) + 1;
      bool visible = true;
      for (int s = 1; s <= samples && visible; ++s) {
        visible = view.strictly_contains(position + d * (static_cast<double>(s) / samples));
      }
      if (!visible) break;
      aim = j;
    }
    aim_ = aim;
    next_waypoint_ = aim;  // waypoints before a visible one no longer matter
  }
  const std::size_t aim = aim_;
  Vec2 velocity{0.0, 0.0};
  bool refused = false;
  // Other agents near: this period is driven by the local free space with their bodies as
  // obstacles (below), whichever the leg's controller.
  const std::vector<control::ConvexPolygon> agent_pieces = agent_obstacles(position, dt);
  // The straight entry and exit pieces of a smoothed diffeomorphic leg (smoothed_leg).
  bool exit_by_fallback = false;
  if (agent_pieces.empty() &&
      (straight_leg_ ||
       (diffeo_leg_ && model_region_ &&
        ((entry_ && next_waypoint_ == 1) || (exit_ && next_waypoint_ + 1 == path_.size()))))) {
    const Vec2 to = path_[next_waypoint_];
    if (geometry::segment_strictly_inside(reg.polygon, position, to)) {
      return waypoint_step(position, to, dt);
    }
    exit_by_fallback = true;  // not in plain view: the always-safe controller for this period
  }
  if (diffeo_leg_ && agent_pieces.empty() && !exit_by_fallback) {
    if (model_goal_for_ != aim) {
      Vec2 g = path_[aim];
      if (model_region_ && !model_region_->polygon.strictly_contains(g)) {
        if (auto q =
                geometry::project_inside(model_region_->polygon, g, 0.01 * grid_.resolution())) {
          g = *q;
        }
      }
      model_goal_ = diffeo_.eval(g).y;
      model_goal_for_ = aim;
    }
    control::DiffeoControlParams cp;
    cp.gain = params_.diffeo_gain_per_period / dt;
    cp.max_speed = params_.speed;
    const control::DiffeoStep step =
        control::diffeo_step(diffeo_, position, model_goal_, dt,
                             model_region_ ? model_region_->workspace : reg.workspace,
                             model_region_ ? model_region_->polygon : reg.polygon, cp);
    lf_ = step.model_free_space;
    if (step.shield_halvings > 0) ++shield_activations_;
    if (step.fault && model_region_ && step.shield_halvings > 0) {
      // Every shortened step leaves the model polygon (the robot at its boundary): this period
      // only, the always-safe step inside the model polygon (a shield activation, counted above).
      control::FallbackParams fp = params_.fallback;
      fp.max_speed = params_.speed;
      fp.gain = 1.0 / dt;
      const control::StepResult sub =
          control::fallback_step(position, path_[aim], dt, model_region_->workspace, model_pieces_,
                                 model_region_->polygon, fp);
      velocity = sub.velocity;
    } else if (step.fault) {
      diffeo_leg_ = false;  // continue this leg with the always-safe fallback
      count_fallback(std::string(step.reason) + ": fallback");
      stalled_ = 0;
    } else {
      velocity = step.velocity;
    }
  }
  if (!diffeo_leg_ || !agent_pieces.empty() || exit_by_fallback) {
    control::FallbackParams fp = params_.fallback;
    fp.max_speed = params_.speed;
    fp.gain = 1.0 / dt;  // deadbeat: the largest gain whose step stays in LF
    std::vector<control::ConvexPolygon> pieces;
    const std::vector<control::ConvexPolygon>* use = &pieces_;
    if (!agent_pieces.empty()) {
      ++agent_avoidance_periods_;
      pieces = pieces_;
      pieces.insert(pieces.end(), agent_pieces.begin(), agent_pieces.end());
      use = &pieces;
    }
    const control::StepResult step =
        control::fallback_step(position, path_[aim], dt, reg.workspace, *use, reg.polygon, fp);
    lf_ = step.local_free_space;
    if (step.shield_halvings > 0) ++shield_activations_;
    velocity = step.velocity;
    refused = step.refused && agent_pieces.empty();  // held by an agent: wait, then replan
  }
  double remaining = (path_[next_waypoint_] - position).norm();
  for (std::size_t k = next_waypoint_; k + 1 < path_.size(); ++k) {
    remaining += (path_[k + 1] - path_[k]).norm();
  }
  // Progress means the remaining path shrank by at least 1 % of a full-speed step since the best
  // so far: slow spirals and limit cycles count as stalls.
  if (remaining < best_distance_ - 0.01 * params_.speed * dt) {
    best_distance_ = remaining;
    stalled_ = 0;
  } else {
    ++stalled_;
  }
  if (diffeo_leg_ && stalled_ > params_.stall_ticks) {  // stalled: try the fallback first
    diffeo_leg_ = false;
    count_fallback("diffeomorphic stall: fallback");
    stalled_ = 0;
  } else if (refused || stalled_ > params_.stall_ticks) {
    fall_back_to_grid(position);
    return {{0.0, 0.0}, false};
  }
  ScoutCommand cmd;
  cmd.velocity = velocity;
  const double moved = velocity.norm() * dt;
  if (params_.measurement == MeasurementMode::kFootstep) {
    since_footstep_ += moved;
    if (since_footstep_ >= params_.footstep_length) {
      since_footstep_ = 0.0;
      cmd.measure = true;
    }
  }
  const double arrive = diffeo_leg_ ? 1e-4 * grid_.resolution() : 1e-9;
  if ((position + velocity * dt - path_.back()).norm() <= arrive) {
    phase_ = Phase::kMeasure;
    cmd.measure = true;
  }
  return cmd;
}

ScoutCommand ScoutMission::tick(Vec2 position, double dt,
                                const std::vector<gp::Measurement>& readings,
                                bool fleet_time_step) {
  ScoutCommand cmd = period(position, dt, readings, fleet_time_step);
  cmd.closes = !done() && phase_ == Phase::kMeasure;
  return cmd;
}

ScoutCommand ScoutMission::period(Vec2 position, double dt,
                                  const std::vector<gp::Measurement>& readings,
                                  bool fleet_time_step) {
  if (done()) return {};
  batch_.insert(batch_.end(), readings.begin(), readings.end());
  if (phase_ == Phase::kMeasure) {  // the arrival reading came with `readings`
    ++iterations_;
    wait_rounds_ = 0;
    phase_ = Phase::kPlan;
  }
  if (phase_ != Phase::kPlan && fleet_time_step) {
    run_time_step();  // another scout's iteration ended: the same step as the whole fleet's
  }
  // Two scouts chose the same subgoal in one period: the one ranked first keeps it.
  if ((phase_ == Phase::kMove || phase_ == Phase::kWait) && !return_to_ && claim_clashes()) {
    ++retargets_;
    waited_ = 0;
    plan_or_wait(position);
    if (done()) return {};
  }
  if (phase_ == Phase::kPlan) {
    run_time_step();
    std::optional<Vec2> goal = current_goal();
    while (goal && (position - *goal).norm() <= params_.goal_tolerance &&
           goal_area_certified(*goal) && waypoint_ < params_.waypoints.size()) {
      ++waypoint_;  // a waypoint reached: on to the next one, or to the goal
      explorer_.set_goal(current_goal());
      goal = current_goal();
    }
    if (goal && (position - *goal).norm() <= params_.goal_tolerance && goal_area_certified(*goal)) {
      outcome_ = Outcome::kReachedGoal;
      return {};
    }
    if (iterations_ >= params_.max_iterations) {
      outcome_ = Outcome::kIterationLimit;
      return {};
    }
    waited_ = 0;
    plan_or_wait(position);
    if (done()) return {};
  }
  if (phase_ == Phase::kWait) {
    ++agent_waits_;
    if (++waited_ > params_.agent_wait_ticks) {  // they stay: measure as near as they allow
      waited_ = 0;
      // At most agent_wait_rounds detours per iteration: an agent that stays for good (a
      // finished scout parked beside the subgoal) would otherwise keep it detouring and waiting
      // again forever, each detour moving it a little (found by the fleet rejoin test).
      if (++wait_rounds_ <= params_.agent_wait_rounds && detour(position)) {
        phase_ = Phase::kMove;
        next_waypoint_ = 1;
        since_footstep_ = 0.0;
      } else {
        phase_ = Phase::kMeasure;
        ++in_place_;
        return {{0.0, 0.0}, true};
      }
    } else if (waited_ % 10 == 0) {
      plan_or_wait(position);
    }
    if (done() || phase_ == Phase::kWait) return {};
    if (reactive_leg_) return reactive_tick(position, dt);
  }
  if (give_way_if_held(position)) return waypoint_step(position, path_[next_waypoint_], dt);
  if (reactive_leg_) return reactive_tick(position, dt);
  // Held by its owner's yield (another agent in the way) for too long: replan around it.
  if (!others_.empty() && (position - last_position_).norm() <= 1e-12) {
    if (++held_ > params_.agent_wait_ticks) {
      held_ = 0;
      if (++held_replans_ > 1) {
        // Replanning did not free it (agents standing in each other's way, as two scouts
        // bound for each other's places do): a detour as a wait takes, and when that leaves it
        // held too, measure where it stands (a new iteration, a new subgoal).
        if (held_replans_ > 2 || !detour(position)) {
          held_replans_ = 0;
          phase_ = Phase::kMeasure;
          ++in_place_;
          return {{0.0, 0.0}, true};
        }
        next_waypoint_ = 1;
        since_footstep_ = 0.0;
      } else {
        plan_or_wait(position);
        if (done() || phase_ == Phase::kWait) return {};
        if (reactive_leg_) return reactive_tick(position, dt);
      }
    }
  } else {
    held_ = 0;
    held_replans_ = 0;
  }
  last_position_ = position;
  // Move along the path; a period never turns a corner, so the scout stays on the polyline.
  while (next_waypoint_ < path_.size() && (path_[next_waypoint_] - position).norm() <= 1e-12) {
    ++next_waypoint_;
  }
  if (next_waypoint_ >= path_.size()) {  // already there (e.g. the subgoal is where we stand)
    if (path_.size() <= 2 && (path_.front() - path_.back()).norm() <= 1e-12) ++in_place_;
    phase_ = Phase::kMeasure;
    return {{0.0, 0.0}, true};
  }
  return waypoint_step(position, path_[next_waypoint_], dt);
}

}  // namespace saegt::mission
