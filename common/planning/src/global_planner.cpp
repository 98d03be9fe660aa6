// The only translation unit that includes OMPL (about 3 s to compile).
#include "saegt/planning/global_planner.hpp"

#include <ompl/base/MotionValidator.h>
#include <ompl/base/StateValidityChecker.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/ReedsSheppStateSpace.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/prm/PRMstar.h>
#include <ompl/geometric/planners/rrt/InformedRRTstar.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>

#include "saegt/core/error.hpp"
#include "saegt/core/format.hpp"
#include "saegt/planning/shortest_path.hpp"

namespace saegt::planning {

namespace ob = ompl::base;
namespace og = ompl::geometric;
using core::Vec2;

const char* to_string(PlannerKind kind) {
  switch (kind) {
    case PlannerKind::kExact:
      return "exact";
    case PlannerKind::kRRTConnect:
      return "rrt_connect";
    case PlannerKind::kRRTstar:
      return "rrt_star";
    case PlannerKind::kInformedRRTstar:
      return "informed_rrt_star";
    case PlannerKind::kPRMstar:
      return "prm_star";
    case PlannerKind::kBITstar:
      return "bit_star";
  }
  return "?";
}

PlannerKind planner_from_string(const std::string& name, const char* key) {
  for (PlannerKind k :
       {PlannerKind::kExact, PlannerKind::kRRTConnect, PlannerKind::kRRTstar,
        PlannerKind::kInformedRRTstar, PlannerKind::kPRMstar, PlannerKind::kBITstar}) {
    if (name == to_string(k)) return k;
  }
  throw core::ConfigError(
      key, "\"" + name + "\"",
      "one of exact, rrt_connect, rrt_star, informed_rrt_star, prm_star, bit_star");
}

const char* to_string(PlanStatus status) {
  switch (status) {
    case PlanStatus::kSucceeded:
      return "SUCCEEDED";
    case PlanStatus::kStartOutsideCertified:
      return "START_OUTSIDE_CERTIFIED";
    case PlanStatus::kGoalOutsideCertified:
      return "GOAL_OUTSIDE_CERTIFIED";
    case PlanStatus::kNoValidPath:
      return "NO_VALID_PATH";
    case PlanStatus::kTimeout:
      return "TIMEOUT";
  }
  return "?";
}

void PlannerParams::validate() const {
  SAEGT_THROW_UNLESS(std::isfinite(time_budget_s) && time_budget_s > 0.0 && time_budget_s <= 60.0,
                     "rover.plan_time", core::format_number(time_budget_s), "seconds in (0, 60]");
  SAEGT_THROW_UNLESS(std::isfinite(turning_radius) && turning_radius >= 0.0, "rover.turning_radius",
                     core::format_number(turning_radius), "finite metres >= 0 (0: turn in place)");
  SAEGT_THROW_UNLESS(max_iterations >= 0, "rover.plan_iterations", std::to_string(max_iterations),
                     "an integer >= 0 (0: the time budget only)");
  SAEGT_THROW_UNLESS(std::isfinite(range) && range >= 0.0, "rover.range",
                     core::format_number(range), "finite metres >= 0 (0: OMPL's default)");
  SAEGT_THROW_UNLESS(std::isfinite(curve_chord) && curve_chord > 0.0 && curve_chord <= 0.2,
                     "rover.curve_chord", core::format_number(curve_chord), "metres in (0, 0.2]");
  SAEGT_THROW_UNLESS(!(planner == PlannerKind::kPRMstar && turning_radius > 0.0), "rover.planner",
                     "\"prm_star\"",
                     "a tree planner when turning_radius > 0 (PRM* roadmaps are "
                     "undirected, Reeds-Shepp motions are not)");
}

namespace {

void seed_once(std::uint64_t seed) {
  static std::once_flag once;
  std::call_once(once, [seed] {
    ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
    ompl::RNG::setSeed(static_cast<std::uint_fast32_t>(seed & 0xffffffffULL));
  });
}

Pose2 pose_of(const ob::State* s, bool se2) {
  if (se2) {
    const auto* q = s->as<ob::SE2StateSpace::StateType>();
    return {{q->getX(), q->getY()}, q->getYaw()};
  }
  const auto* q = s->as<ob::RealVectorStateSpace::StateType>();
  return {{q->values[0], q->values[1]}, 0.0};
}

class FootprintValidity : public ob::StateValidityChecker {
 public:
  FootprintValidity(const ob::SpaceInformationPtr& si, std::shared_ptr<const FootprintRegion> r,
                    bool se2)
      : ob::StateValidityChecker(si), region_(std::move(r)), se2_(se2) {}
  bool isValid(const ob::State* s) const override {
    return si_->satisfiesBounds(s) && region_->contains_disc(pose_of(s, se2_).p);
  }

 private:
  std::shared_ptr<const FootprintRegion> region_;
  bool se2_;
};

// Straight segments (R²) checked as swept discs; Reeds-Shepp curves chord by chord with the
// sagitta of each piece added to the radius.
class FootprintMotion : public ob::MotionValidator {
 public:
  FootprintMotion(const ob::SpaceInformationPtr& si, std::shared_ptr<const FootprintRegion> r,
                  double turning_radius, double chord)
      : ob::MotionValidator(si), region_(std::move(r)), rho_(turning_radius), chord_(chord) {}

  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    std::pair<ob::State*, double> unused(nullptr, 0.0);
    return check(s1, s2, unused);
  }
  bool checkMotion(const ob::State* s1, const ob::State* s2,
                   std::pair<ob::State*, double>& last_valid) const override {
    return check(s1, s2, last_valid);
  }

 private:
  bool check(const ob::State* s1, const ob::State* s2,
             std::pair<ob::State*, double>& last_valid) const {
    const bool se2 = rho_ > 0.0;
    const auto& space = si_->getStateSpace();
    if (!se2) {
      const Vec2 a = pose_of(s1, false).p, b = pose_of(s2, false).p;
      if (region_->contains_capsule(a, b) && clear_of(obstacles_, region_->radius(), a, b)) {
        ++valid_;
        return true;
      }
      ++invalid_;
      if (last_valid.first != nullptr) {
        // Largest valid prefix, by bisection (at 1 mm).
        double lo = 0.0, hi = 1.0;
        const double len = (b - a).norm();
        while ((hi - lo) * len > 1e-3) {
          const double mid = 0.5 * (lo + hi);
          const Vec2 m = a + (b - a) * mid;
          (region_->contains_capsule(a, m) && clear_of(obstacles_, region_->radius(), a, m) ? lo
                                                                                            : hi) =
              mid;
        }
        space->interpolate(s1, s2, lo, last_valid.first);
        last_valid.second = lo;
      }
      return false;
    }
    const double d = space->distance(s1, s2);
    const int n = std::max(1, static_cast<int>(std::ceil(d / chord_)));
    const double piece = d / n;
    const double sagitta = piece * piece / (8.0 * rho_);
    ob::State* tmp = space->allocState();
    Vec2 prev = pose_of(s1, true).p;
    bool ok = region_->contains_disc(prev);
    int i = 1;
    for (; ok && i <= n; ++i) {
      space->interpolate(s1, s2, static_cast<double>(i) / n, tmp);
      const Vec2 p = pose_of(tmp, true).p;
      ok = region_->contains_capsule(prev, p, sagitta) &&
           clear_of(obstacles_, region_->radius(), prev, p, sagitta);
      prev = p;
    }
    if (!ok && last_valid.first != nullptr) {
      const double t = std::max(0.0, static_cast<double>(i - 2) / n);
      space->interpolate(s1, s2, t, last_valid.first);
      last_valid.second = t;
    }
    space->freeState(tmp);
    (ok ? valid_ : invalid_)++;
    return ok;
  }

  std::shared_ptr<const FootprintRegion> region_;
  double rho_, chord_;

 public:
  std::vector<core::AgentDisc> obstacles_;
};

}  // namespace

GlobalPlanner::GlobalPlanner(const PlannerParams& params) : params_(params) {
  params_.validate();
}

PlanResult GlobalPlanner::plan(const std::shared_ptr<const FootprintRegion>& region,
                               const PlanRequest& request) {
  const auto t0 = std::chrono::steady_clock::now();
  PlanResult result;
  auto done = [&](PlanStatus s) {
    result.status = s;
    result.solve_time_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return result;
  };
  if (!region || !region->contains_disc(request.start.p)) {
    return done(PlanStatus::kStartOutsideCertified);
  }
  if (!region->contains_disc(request.goal.p)) return done(PlanStatus::kGoalOutsideCertified);
  if (region->polygon_of(request.start.p) != region->polygon_of(request.goal.p)) {
    return done(PlanStatus::kNoValidPath);
  }
  const bool se2 = params_.turning_radius > 0.0;
  PlannerKind kind = params_.planner;
  if (kind == PlannerKind::kExact) {
    ShortestPathParams sp_params;
    sp_params.turning_radius = params_.turning_radius;
    sp_params.start_heading = request.start.theta;
    const ShortestPath sp =
        shortest_path(*region, request.start.p, request.goal.p, sp_params, request.obstacles);
    if (sp.found) {
      for (std::size_t i = 0; i < sp.path.size(); ++i) {
        // Headings along the path (the direction of the piece that leaves each point).
        const Vec2 d =
            i + 1 < sp.path.size() ? sp.path[i + 1] - sp.path[i] : sp.path[i] - sp.path[i - 1];
        result.path.push_back({sp.path[i], se2 ? std::atan2(d.y, d.x) : 0.0});
      }
      if (se2) result.path.front().theta = request.start.theta;
      result.length = sp.length;
      result.used = PlannerKind::kExact;
      if (path_inside(*region, result.path)) return done(PlanStatus::kSucceeded);
      result.path.clear();
    } else if (!request.obstacles.empty() && !se2) {
      // The exact search is complete in R²: with agents in the way OMPL would find nothing.
      return done(PlanStatus::kNoValidPath);
    }
    // The fallback: a neck the tangent graph cannot pass, or (with a turning radius) a start
    // whose turning circles leave the region, or a goal the forward-only path cannot reach.
    kind = se2 ? PlannerKind::kBITstar : PlannerKind::kInformedRRTstar;
  }
  result.used = kind;
  seed_once(params_.seed);

  ob::RealVectorBounds bounds(2);
  bounds.setLow(0, region->lower().x);
  bounds.setLow(1, region->lower().y);
  bounds.setHigh(0, region->upper().x);
  bounds.setHigh(1, region->upper().y);
  ob::StateSpacePtr space;
  if (se2) {
    auto rs = std::make_shared<ob::ReedsSheppStateSpace>(params_.turning_radius);
    rs->setBounds(bounds);
    space = rs;
  } else {
    auto rv = std::make_shared<ob::RealVectorStateSpace>(2);
    rv->setBounds(bounds);
    space = rv;
  }
  og::SimpleSetup ss(space);
  const auto si = ss.getSpaceInformation();
  ss.setStateValidityChecker(std::make_shared<FootprintValidity>(si, region, se2));
  auto motion =
      std::make_shared<FootprintMotion>(si, region, params_.turning_radius, params_.curve_chord);
  motion->obstacles_ = request.obstacles;
  si->setMotionValidator(motion);
  ss.setOptimizationObjective(std::make_shared<ob::PathLengthOptimizationObjective>(si));

  ob::ScopedState<> start(space), goal(space);
  if (se2) {
    auto* s = start->as<ob::SE2StateSpace::StateType>();
    s->setXY(request.start.p.x, request.start.p.y);
    s->setYaw(request.start.theta);
    auto* g = goal->as<ob::SE2StateSpace::StateType>();
    g->setXY(request.goal.p.x, request.goal.p.y);
    g->setYaw(request.goal.theta);
  } else {
    start[0] = request.start.p.x;
    start[1] = request.start.p.y;
    goal[0] = request.goal.p.x;
    goal[1] = request.goal.p.y;
  }
  ss.setStartAndGoalStates(start, goal);

  ob::PlannerPtr planner;
  switch (kind) {
    case PlannerKind::kExact:  // replaced above
    case PlannerKind::kRRTConnect: {
      auto p = std::make_shared<og::RRTConnect>(si);
      if (params_.range > 0) p->setRange(params_.range);
      planner = p;
      break;
    }
    case PlannerKind::kRRTstar: {
      auto p = std::make_shared<og::RRTstar>(si);
      if (params_.range > 0) p->setRange(params_.range);
      planner = p;
      break;
    }
    case PlannerKind::kInformedRRTstar: {
      auto p = std::make_shared<og::InformedRRTstar>(si);
      if (params_.range > 0) p->setRange(params_.range);
      planner = p;
      break;
    }
    case PlannerKind::kPRMstar:
      planner = std::make_shared<og::PRMstar>(si);
      break;
    case PlannerKind::kBITstar:
      planner = std::make_shared<og::BITstar>(si);
      break;
  }
  ss.setPlanner(planner);
  ss.setup();
  ob::PlannerTerminationCondition ptc = ob::timedPlannerTerminationCondition(params_.time_budget_s);
  if (params_.max_iterations > 0) {
    auto checks = std::make_shared<std::atomic<long>>(0);
    const long limit = params_.max_iterations;
    ptc = ob::plannerOrTerminationCondition(
        ptc, ob::PlannerTerminationCondition([checks, limit] { return ++*checks > limit; }));
  }
  const ob::PlannerStatus st = ss.solve(ptc);
  if (st != ob::PlannerStatus::EXACT_SOLUTION || !ss.haveExactSolutionPath()) {
    return done(PlanStatus::kTimeout);  // approximate solutions are failures
  }
  og::PathGeometric path = ss.getSolutionPath();
  if (params_.simplify || kind == PlannerKind::kRRTConnect) {
    og::PathSimplifier simplifier(si);
    simplifier.simplifyMax(path);  // shortcuts, vertex reduction and B-spline smoothing, validated
  }
  if (se2) {
    // Dense curve: each piece between consecutive states cut into arcs of at most curve_chord
    // (so every chord is at most curve_chord long).
    ob::State* tmp = space->allocState();
    result.path.push_back(pose_of(path.getState(0), true));
    for (std::size_t i = 1; i < path.getStateCount(); ++i) {
      const ob::State* a = path.getState(static_cast<unsigned>(i - 1));
      const ob::State* b = path.getState(static_cast<unsigned>(i));
      const int n =
          std::max(1, static_cast<int>(std::ceil(space->distance(a, b) / params_.curve_chord)));
      for (int k = 1; k <= n; ++k) {
        space->interpolate(a, b, static_cast<double>(k) / n, tmp);
        result.path.push_back(pose_of(tmp, true));
      }
    }
    space->freeState(tmp);
  } else {
    for (std::size_t i = 0; i < path.getStateCount(); ++i) {
      result.path.push_back(pose_of(path.getState(static_cast<unsigned>(i)), false));
    }
  }
  result.length = se2 ? path.length() : core::polyline_length(result.path);
  // The path as returned must pass the region's own containment test piece by piece.
  if (!path_inside(*region, result.path)) return done(PlanStatus::kTimeout);
  return done(PlanStatus::kSucceeded);
}

bool clear_of(const std::vector<core::AgentDisc>& obstacles, double footprint_radius, Vec2 a,
              Vec2 b, double extra) {
  for (const auto& o : obstacles) {
    const Vec2 ab = b - a;
    const double l2 = ab.x * ab.x + ab.y * ab.y;
    const double t =
        l2 > 0 ? std::clamp(((o.position - a).x * ab.x + (o.position - a).y * ab.y) / l2, 0.0, 1.0)
               : 0.0;
    if ((o.position - (a + ab * t)).norm() < footprint_radius + o.radius + extra) return false;
  }
  return true;
}

bool path_inside(const FootprintRegion& region, const std::vector<Pose2>& path) {
  if (path.empty()) return false;
  if (!region.contains_disc(path.front().p)) return false;
  for (std::size_t i = 1; i < path.size(); ++i) {
    if (!region.contains_capsule(path[i - 1].p, path[i].p)) return false;
  }
  return true;
}

}  // namespace saegt::planning
