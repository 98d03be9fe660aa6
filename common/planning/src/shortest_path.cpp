// Exact shortest path of a disc among polygonal obstacles: lazy A* over the tangent graph of the
// circles around the reflex vertices (see shortest_path.hpp).
#include "saegt/planning/shortest_path.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>

#include "saegt/core/error.hpp"
#include "saegt/core/format.hpp"

namespace saegt::planning {

using core::Vec2;

void ShortestPathParams::validate() const {
  SAEGT_THROW_UNLESS(std::isfinite(clearance) && clearance > 0.0 && clearance <= 0.01,
                     "rover.exact_clearance", core::format_number(clearance),
                     "metres in (0, 0.01]");
  SAEGT_THROW_UNLESS(std::isfinite(arc_step) && arc_step > 0.0 && arc_step <= 0.5,
                     "rover.exact_arc_step", core::format_number(arc_step), "radians in (0, 0.5]");
  SAEGT_THROW_UNLESS(std::isfinite(turning_radius) && turning_radius >= 0.0, "rover.turning_radius",
                     core::format_number(turning_radius), "finite metres >= 0 (0: turn in place)");
  SAEGT_THROW_UNLESS(std::isfinite(start_heading), "rover.heading",
                     core::format_number(start_heading), "finite radians");
}

namespace {

double cross(Vec2 a, Vec2 b) {
  return a.x * b.y - a.y * b.x;
}
double dot(Vec2 a, Vec2 b) {
  return a.x * b.x + a.y * b.y;
}
Vec2 left(Vec2 v) {
  return {-v.y, v.x};
}
Vec2 unit(Vec2 v) {
  const double n = v.norm();
  return v * (1.0 / n);
}

// A node: the start (0), the goal (1) or a circle around a reflex vertex. The normal cone is the
// set of directions from `c` between n_lo and n_hi counter-clockwise (span < pi).
struct Node {
  Vec2 c;
  double rho = 0.0;
  Vec2 n_lo, n_hi;
  double span = 0.0;  // angle from n_lo to n_hi, rad
  bool full = false;  // a start turning circle: positions in [0, 2 pi) from n_lo, no cone
  int only = 0;       // a start turning circle's one orientation
};

// Position of direction w (unit) in the cone of n: its angle from n_lo, or NaN when outside
// (with a tolerance of `kConeTol` rad at both ends, clamped into [0, span]).
constexpr double kConeTol = 1e-9;
double cone_position(const Node& n, Vec2 w) {
  double a = std::atan2(cross(n.n_lo, w), dot(n.n_lo, w));
  if (n.full) return a < 0.0 ? a + 2 * M_PI : a;  // a turning circle: the whole turn
  if (a < -kConeTol || a > n.span + kConeTol) return std::numeric_limits<double>::quiet_NaN();
  return std::clamp(a, 0.0, n.span);
}
// Quick rejection before the atan2: w must not lie behind n_lo or beyond n_hi.
bool maybe_in_cone(const Node& n, Vec2 w) {
  return n.full || (cross(n.n_lo, w) >= -1e-9 && cross(w, n.n_hi) >= -1e-9);
}
Vec2 cone_direction(const Node& n, double pos) {
  const double c = std::cos(pos), s = std::sin(pos);
  return {n.n_lo.x * c - n.n_lo.y * s, n.n_lo.x * s + n.n_lo.y * c};
}

struct State {
  int node = 0;
  int s = 0;          // +1: the circle on the path's left (counter-clockwise), -1: clockwise
  double pos = 0.0;   // arrival direction's position in the cone
  Vec2 p;             // arrival point
  double g = 0.0;     // length so far, to p
  int parent = -1;    // state we left from
  double depart = 0;  // position in the parent's cone at which we left it
  bool verified = false;
  bool dead = false;
};

// The circumscribed pieces of an arc of `n` from cone position a to b (in the orientation of
// the travel, either way): the corners strictly between the two tangent points.
void arc_corners(const Node& n, double a, double b, double step, std::vector<Vec2>& out) {
  const double sweep = std::abs(b - a);
  if (sweep <= 1e-12 || n.rho == 0.0) return;
  const int k = std::max(1, static_cast<int>(std::ceil(sweep / step)));
  const double piece = (b - a) / k;
  const double r = n.rho / std::cos(0.5 * std::abs(piece));
  for (int i = 0; i < k; ++i) {
    out.push_back(n.c + cone_direction(n, a + (i + 0.5) * piece) * r);
  }
}

}  // namespace

ShortestPath shortest_path(const FootprintRegion& region, Vec2 start, Vec2 goal,
                           const ShortestPathParams& params,
                           const std::vector<core::AgentDisc>& obstacles) {
  params.validate();
  ShortestPath out;
  if (!region.contains_disc(start) || !region.contains_disc(goal)) return out;
  const double fr = region.radius();
  if (!clear_of(obstacles, fr, start, start) || !clear_of(obstacles, fr, goal, goal)) return out;
  const int poly = region.polygon_of(start);
  if (poly < 0 || poly != region.polygon_of(goal)) return out;

  const bool turning = params.turning_radius > 0.0;
  const double rho = std::max(region.radius(), params.turning_radius) + params.clearance;
  std::vector<Node> nodes(2);
  nodes[0].c = start;
  nodes[1].c = goal;
  // With a turning radius the start is left along one of its two turning circles (positions
  // measured from the start's own direction, counter-clockwise; the clockwise circle starts at
  // 2 pi so that its sweep counts down).
  const Vec2 heading{std::cos(params.start_heading), std::sin(params.start_heading)};
  if (turning) {
    for (int side : {1, -1}) {
      Node n;
      n.c = start + left(heading) * (side * params.turning_radius);
      n.rho = params.turning_radius;
      n.n_lo = unit(start - n.c);
      n.n_hi = n.n_lo;
      n.span = 2 * M_PI;
      n.full = true;
      n.only = side;
      nodes.push_back(n);
    }
  }
  const int first_vertex = static_cast<int>(nodes.size());
  auto add_ring = [&](const geometry::Ring& ring) {
    const std::size_t m = ring.size();
    for (std::size_t i = 0; i < m; ++i) {
      const Vec2 prev = ring[(i + m - 1) % m], v = ring[i], next = ring[(i + 1) % m];
      if ((v - prev).norm() == 0.0 || (next - v).norm() == 0.0) continue;
      const Vec2 din = unit(v - prev), dout = unit(next - v);
      if (cross(din, dout) >= 0.0) continue;  // convex or straight for the free side (on the left)
      Node n;
      n.c = v;
      n.rho = rho;
      n.n_lo = left(dout);
      n.n_hi = left(din);
      n.span = std::atan2(cross(n.n_lo, n.n_hi), dot(n.n_lo, n.n_hi));
      nodes.push_back(n);
    }
  };
  const auto& pw = region.polygons()[static_cast<std::size_t>(poly)];
  add_ring(pw.outer);
  for (const auto& h : pw.holes) add_ring(h);
  for (const auto& o : obstacles) {  // whole circles, either orientation
    Node n;
    n.c = o.position;
    n.rho = fr + o.radius + params.clearance;
    n.n_lo = n.n_hi = {1.0, 0.0};
    n.span = 2 * M_PI;
    n.full = true;
    nodes.push_back(n);
  }
  const int n_nodes = static_cast<int>(nodes.size());

  std::vector<State> states;
  std::vector<std::vector<int>> at(static_cast<std::size_t>(2 * n_nodes));  // verified, alive
  auto slot = [](int node, int s) { return static_cast<std::size_t>(2 * node + (s > 0 ? 1 : 0)); };
  using Entry = std::pair<double, int>;  // f, state
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  double best_goal = std::numeric_limits<double>::infinity();

  // Whether (g, pos) at (node, s) is dominated by a verified state there.
  auto dominated = [&](int node, int s, double g, double pos) {
    const double r = nodes[static_cast<std::size_t>(node)].rho;
    for (int k : at[slot(node, s)]) {
      const State& y = states[static_cast<std::size_t>(k)];
      const double ahead = s > 0 ? pos - y.pos : y.pos - pos;  // how far y must still wrap
      if (ahead >= -1e-12 && y.g + r * std::max(0.0, ahead) <= g + 1e-12) return true;
    }
    return false;
  };
  // The points of the move of state `k`: the arc pieces on the parent's circle, then the segment.
  std::vector<Vec2> pts;
  auto move_points = [&](const State& st) {
    pts.clear();
    const State& from = states[static_cast<std::size_t>(st.parent)];
    const Node& n = nodes[static_cast<std::size_t>(from.node)];
    pts.push_back(from.p);
    if (from.node >= 2) {  // a circle (a vertex's or a start turning circle)
      arc_corners(n, from.pos, st.depart, params.arc_step, pts);
      const Vec2 leave = n.c + cone_direction(n, st.depart) * n.rho;
      pts.push_back(leave);
    }
    pts.push_back(st.p);
  };
  auto move_valid = [&](const State& st) {
    move_points(st);
    for (std::size_t i = 1; i < pts.size(); ++i) {
      ++out.checks;
      if (!region.contains_capsule(pts[i - 1], pts[i]) ||
          !clear_of(obstacles, fr, pts[i - 1], pts[i])) {
        return false;
      }
    }
    return true;
  };

  auto seed = [&](int node, int s, double pos) {
    State s0;
    s0.node = node;
    s0.s = s;
    s0.pos = pos;
    s0.p = start;
    s0.verified = true;
    states.push_back(s0);
    at[slot(node, s)].push_back(static_cast<int>(states.size() - 1));
    open.emplace((goal - start).norm(), static_cast<int>(states.size() - 1));
  };
  if (turning) {
    seed(2, 1, 0.0);
    seed(3, -1, 2 * M_PI);
  } else {
    seed(0, 1, 0.0);
  }

  int goal_state = -1;
  while (!open.empty()) {
    const auto [f, k] = open.top();
    open.pop();
    if (f >= best_goal) break;
    State& x = states[static_cast<std::size_t>(k)];
    if (x.dead) continue;
    if (!x.verified) {
      if (dominated(x.node, x.s, x.g, x.pos)) continue;
      if (!move_valid(x)) continue;
      x.verified = true;
      // Retire the verified states this one dominates.
      auto& list = at[slot(x.node, x.s)];
      const double r = nodes[static_cast<std::size_t>(x.node)].rho;
      list.erase(std::remove_if(list.begin(), list.end(),
                                [&](int j) {
                                  State& y = states[static_cast<std::size_t>(j)];
                                  const double ahead = x.s > 0 ? y.pos - x.pos : x.pos - y.pos;
                                  if (ahead >= -1e-12 && x.g + r * std::max(0.0, ahead) <= y.g) {
                                    y.dead = true;
                                    return true;
                                  }
                                  return false;
                                }),
                 list.end());
      list.push_back(k);
    }
    const State xs = x;  // `states` grows below
    if (xs.node == 1) {
      goal_state = k;
      break;
    }
    ++out.expanded;
    const Node& ni = nodes[static_cast<std::size_t>(xs.node)];
    const double si = xs.node >= 2 ? xs.s : 0.0;
    for (int j = 1; j < n_nodes; ++j) {
      if (j == xs.node || (j > 1 && j < first_vertex)) continue;  // never back onto the start
      const Node& nj = nodes[static_cast<std::size_t>(j)];
      const Vec2 D = nj.c - ni.c;
      const double d = D.norm();
      if (d <= 1e-12) continue;
      const Vec2 u = D * (1.0 / d);
      for (int sj : {1, -1}) {
        if (j == 1 && sj < 0) break;
        if (nj.only != 0 && sj != nj.only) continue;
        const double sjr = j >= 2 ? sj : 0.0;
        // Travel direction t with (c_j - c_i) . left(t) = s_j rho_j - s_i rho_i.
        const double kk = sjr * nj.rho - si * ni.rho;
        if (std::abs(kk) >= d) continue;
        const double sn = kk / d, cs = std::sqrt(1.0 - sn * sn);
        // t = u rotated by -asin(sn).
        const Vec2 t{u.x * cs + u.y * sn, -u.x * sn + u.y * cs};
        const Vec2 l = left(t);
        double depart = 0.0, g = xs.g;
        Vec2 a = ni.c;
        if (xs.node >= 2) {
          const Vec2 w = l * (-si);  // from the centre to the tangent point
          if (!maybe_in_cone(ni, w)) continue;
          depart = cone_position(ni, w);
          if (std::isnan(depart)) continue;
          double sweep = si > 0 ? depart - xs.pos : xs.pos - depart;
          if (ni.full && ni.only == 0 && sweep < 0.0) {  // round an agent's circle: wrap
            sweep += 2 * M_PI;
            depart = xs.pos + si * sweep;
          }
          if (sweep < -1e-12) continue;                              // would have to wrap backwards
          if (ni.full && ni.only != 0 && sweep > 2 * M_PI - 1e-9) {  // straight on from the start
            sweep = 0.0;
            depart = xs.pos;
          }
          g += ni.rho * std::max(0.0, sweep);
          a = ni.c + w * ni.rho;
        }
        double arrive = 0.0;
        Vec2 b = nj.c;
        if (j >= 2) {
          const Vec2 w = l * (-sjr);
          if (!maybe_in_cone(nj, w)) continue;
          arrive = cone_position(nj, w);
          if (std::isnan(arrive)) continue;
          b = nj.c + w * nj.rho;
        }
        g += (b - a).norm();
        const double fj = g + (goal - b).norm();
        if (fj >= best_goal) continue;
        const int sv = j >= 2 ? sj : 1;
        if (dominated(j, sv, g, arrive)) continue;
        State y;
        y.node = j;
        y.s = sv;
        y.pos = arrive;
        y.p = b;
        y.g = g;
        y.parent = k;
        y.depart = depart;
        if (j == 1) {
          // The goal ends the search as soon as it is popped; verify it now so that best_goal
          // is a real path's length.
          states.push_back(y);
          if (!move_valid(states.back())) {
            states.pop_back();
            continue;
          }
          states.back().verified = true;
          best_goal = g;
          at[slot(1, 1)].push_back(static_cast<int>(states.size() - 1));
          open.emplace(g, static_cast<int>(states.size() - 1));
          continue;
        }
        states.push_back(y);
        open.emplace(fj, static_cast<int>(states.size() - 1));
      }
    }
  }
  if (goal_state < 0) {
    // best_goal was set but the queue ran dry first (its entry is in the queue with f = g).
    for (int k : at[slot(1, 1)]) {
      if (goal_state < 0 ||
          states[static_cast<std::size_t>(k)].g < states[static_cast<std::size_t>(goal_state)].g) {
        goal_state = k;
      }
    }
  }
  if (goal_state < 0) return out;

  std::vector<int> chain;
  for (int k = goal_state; k >= 0; k = states[static_cast<std::size_t>(k)].parent) {
    chain.push_back(k);
  }
  std::reverse(chain.begin(), chain.end());
  out.path.push_back(start);
  for (std::size_t i = 1; i < chain.size(); ++i) {
    move_points(states[static_cast<std::size_t>(chain[i])]);
    for (std::size_t q = 1; q < pts.size(); ++q) {
      if ((pts[q] - out.path.back()).norm() > 1e-12) out.path.push_back(pts[q]);
    }
  }
  if (out.path.size() < 2) out.path.push_back(goal);
  out.length = core::polyline_length(out.path);
  out.found = true;
  return out;
}

}  // namespace saegt::planning
