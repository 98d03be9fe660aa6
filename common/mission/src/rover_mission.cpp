#include "saegt/mission/rover_mission.hpp"

#include <cmath>

#include "saegt/core/error.hpp"
#include "saegt/core/format.hpp"

namespace saegt::mission {

using core::Vec2;

void RoverParams::validate() const {
  auto finite_point = [](Vec2 p, const char* key) {
    SAEGT_THROW_UNLESS(std::isfinite(p.x) && std::isfinite(p.y), key,
                       "(" + core::format_number(p.x) + ", " + core::format_number(p.y) + ")",
                       "a finite point in metres");
  };
  finite_point(start, "rover.start");
  SAEGT_THROW_UNLESS(std::isfinite(agent_margin) && agent_margin >= 0.0, "rover.agent_margin",
                     core::format_number(agent_margin), "finite metres >= 0");
  finite_point(goal, "rover.goal");
  SAEGT_THROW_UNLESS(std::isfinite(start_heading), "rover.heading",
                     core::format_number(start_heading), "finite radians");
  SAEGT_THROW_UNLESS(std::isfinite(radius) && radius > 0.0, "rover.radius",
                     core::format_number(radius), "finite metres > 0");
  SAEGT_THROW_UNLESS(std::isfinite(margin) && margin >= 0.0, "rover.margin",
                     core::format_number(margin), "finite metres >= 0");
  SAEGT_THROW_UNLESS(std::isfinite(goal_tolerance) && goal_tolerance > 0.0, "rover.goal_tolerance",
                     core::format_number(goal_tolerance), "finite metres > 0");
  SAEGT_THROW_UNLESS(std::isfinite(replan_interval_s) && replan_interval_s >= 0.0,
                     "rover.replan_interval", core::format_number(replan_interval_s),
                     "finite seconds >= 0");
  SAEGT_THROW_UNLESS(replan_gain >= 0.0 && replan_gain < 1.0, "rover.replan_gain",
                     core::format_number(replan_gain), "a fraction in [0, 1)");
  SAEGT_THROW_UNLESS(std::isfinite(max_deviation) && max_deviation > 0.0, "rover.max_deviation",
                     core::format_number(max_deviation), "finite metres > 0");
  SAEGT_THROW_UNLESS(std::isfinite(stale_after_s) && stale_after_s > 0.0, "rover.stale_after",
                     core::format_number(stale_after_s), "finite seconds > 0");
  planner.validate();
  tracker.validate();
}

const char* to_string(RoverState s) {
  switch (s) {
    case RoverState::kWait:
      return "WAIT";
    case RoverState::kDrive:
      return "DRIVE";
    case RoverState::kHold:
      return "HOLD";
    case RoverState::kDone:
      return "DONE";
  }
  return "?";
}

std::shared_ptr<const RoverCertificate> rover_certificate(
    const RoverParams& params, std::vector<geometry::PolygonWithHoles> polygons, std::uint64_t seq,
    double received_s) {
  auto c = std::make_shared<RoverCertificate>();
  c->seq = seq;
  c->received_s = received_s;
  planning::FootprintParams fp;
  fp.raster_cell = 0.1;
  fp.radius = params.radius;
  c->shield = std::make_shared<const planning::FootprintRegion>(polygons, fp);
  fp.radius = params.radius + params.margin;
  c->region = std::make_shared<const planning::FootprintRegion>(std::move(polygons), fp);
  return c;
}

RoverMission::RoverMission(const RoverParams& params)
    : params_(params), planner_(params.planner), tracker_([&params] {
        // A rover with a turning radius follows curvature (its plans are curvature-bounded).
        control::TrackerParams t = params.tracker;
        t.turning_radius = params.planner.turning_radius;
        return t;
      }()) {
  params_.validate();
}

std::optional<Vec2> RoverMission::target() const {
  if (!cert_ || !cert_->region) return std::nullopt;
  const auto& region = *cert_->region;
  if (region.contains_disc(params_.goal)) return params_.goal;
  if (!params_.approach_nearest) return std::nullopt;
  // The certified footprint centre nearest to the goal, on a 0.1 m lattice of the region's box.
  std::optional<Vec2> best;
  double best_d = 1e300;
  const double s = 0.1;
  for (double y = region.lower().y + s / 2; y < region.upper().y; y += s) {
    for (double x = region.lower().x + s / 2; x < region.upper().x; x += s) {
      const double d = (Vec2{x, y} - params_.goal).norm();
      if (d < best_d && region.contains_disc({x, y})) {
        best_d = d;
        best = Vec2{x, y};
      }
    }
  }
  return best;
}

bool RoverMission::try_plan(const core::Pose2& pose, bool replan) {
  const auto goal = target();
  if (!goal) {
    reason_ = "goal not certified yet";
    return false;
  }
  planning::PlanRequest request{{pose.p, pose.theta}, {*goal, 0.0}, {}};
  for (auto o : others_) {
    // The agent grown by agent_margin; when the rover already stands closer than that (it came
    // close), only as large as leaves the rover's own footprint free, so that the plan starts.
    const double room = (o.position - pose.p).norm() - params_.radius - params_.margin - 1e-3;
    o.radius = std::max(0.0, std::min(o.radius + params_.agent_margin, room));
    request.obstacles.push_back(o);
  }
  const planning::PlanResult r = planner_.plan(cert_->region, request);
  last_status_ = r.status;
  ++plans_;
  waiting_for_agent_ = false;
  if (!r) {
    reason_ = std::string("planning failed: ") + planning::to_string(r.status);
    if (r.status == planning::PlanStatus::kNoValidPath && !request.obstacles.empty()) {
      // Is it the agents? (Then it waits for them, retrying every replan_interval_s.)
      request.obstacles.clear();
      if (planner_.plan(cert_->region, request)) {
        waiting_for_agent_ = true;
        reason_ = "waiting for an agent to clear the way";
      }
    }
    return false;
  }
  if (replan && tracker_.active() &&
      r.length >= tracker_.remaining(pose.p) * (1.0 - params_.replan_gain)) {
    return false;  // not worth switching
  }
  std::vector<Vec2> path;
  for (const auto& q : r.path) path.push_back(q.p);
  tracker_.set_path(std::move(path), r.used == planning::PlannerKind::kExact);
  if (trail_.empty()) trail_ = {pose.p};
  retreating_ = false;
  plan_seq_ = cert_->seq;
  if (replan) ++replans_;
  reason_.clear();
  return true;
}

// No way around an agent: back out along the way the rover came (driven, so certified then and
// still: certificates only grow), then wait and plan again from there. Rovers that cannot turn
// in place (turning_radius > 0) do not back out.
void RoverMission::give_way(Vec2 position) {
  if (params_.planner.turning_radius != 0.0 || trail_.size() < 2) return;
  std::vector<Vec2> back(trail_.rbegin(), trail_.rend());
  if ((back.front() - position).norm() > 1e-9) back.insert(back.begin(), position);
  tracker_.set_path(std::move(back), false);
  retreating_ = true;
  ++give_ways_;
  state_ = RoverState::kDrive;
  reason_ = "giving way to an agent: backing out";
}

RoverCommand RoverMission::tick(const RoverInputs& in, double dt) {
  if (state_ == RoverState::kDone) return {};
  others_ = in.others;
  if (in.certificate && (!cert_ || in.certificate->seq > cert_->seq)) cert_ = in.certificate;
  if ((in.pose.p - params_.goal).norm() <= params_.goal_tolerance) {
    state_ = RoverState::kDone;
    reason_.clear();
    return {};
  }
  // HOLD: stop inside the certificate while the scout is lost or its certificate is stale.
  const double confirmed =
      cert_ ? (std::isnan(in.confirmed_s) ? cert_->received_s
                                          : std::max(in.confirmed_s, cert_->received_s))
            : 0.0;
  const bool stale = !in.certificate_final && cert_ && in.now_s - confirmed > params_.stale_after_s;
  if (cert_ && (!in.scout_alive || stale)) {
    if (state_ != RoverState::kHold) ++holds_;
    state_ = RoverState::kHold;
    reason_ = !in.scout_alive ? "scout lost" : "certificate stale";
    return {};
  }
  if (!cert_) {
    state_ = RoverState::kWait;
    reason_ = "no certificate yet";
    return {};
  }
  if (state_ == RoverState::kHold)
    state_ = tracker_.active() ? RoverState::kDrive : RoverState::kWait;

  if (!tracker_.active()) {
    // Plan again on a new certificate, or (after a planner timeout: a randomised planner may
    // succeed on another try) every replan_interval_s.
    const bool retry = plans_ > 0 &&
                       (last_status_ == planning::PlanStatus::kTimeout ||
                        (last_status_ == planning::PlanStatus::kNoValidPath && !others_.empty())) &&
                       in.now_s - last_replan_s_ >= params_.replan_interval_s;
    if (considered_seq_ == cert_->seq && !retry) {
      if (waiting_for_agent_) ++agent_waits_;
      return {};
    }
    considered_seq_ = cert_->seq;
    last_replan_s_ = in.now_s;
    if (!try_plan(in.pose, false)) {
      state_ = RoverState::kWait;
      // Stopped on the way by an agent it cannot get past: give way.
      if (last_status_ == planning::PlanStatus::kNoValidPath && !others_.empty()) {
        give_way(in.pose.p);
      }
      if (!tracker_.active()) return {};
    } else {
      state_ = RoverState::kDrive;
    }
  } else if (tracker_.deviation(in.pose.p) > params_.max_deviation) {
    considered_seq_ = cert_->seq;
    last_replan_s_ = in.now_s;
    tracker_.clear();
    if (!try_plan(in.pose, false)) {
      state_ = RoverState::kWait;
      return {};
    }
    ++replans_;
  } else if (cert_->seq > plan_seq_ && cert_->seq != considered_seq_ &&
             in.now_s - last_replan_s_ >= params_.replan_interval_s) {
    considered_seq_ = cert_->seq;
    last_replan_s_ = in.now_s;
    try_plan(in.pose, true);
  }
  // The shield: inside the certificate, and clear of every agent grown by what it can move in
  // this period (plus 1 cm for the simulator's sampled contact test).
  const auto region = cert_->shield;
  std::vector<core::AgentDisc> grown = others_;
  for (auto& o : grown) o.radius += o.max_speed * dt + 0.01 + params_.agent_margin;
  bool agent_blocked = false;
  const control::TrackerCommand c = tracker_.step(in.pose, dt, [&](Vec2 a, Vec2 b, double extra) {
    if (!region->contains_capsule(a, b, extra)) return false;
    if (planning::clear_of(grown, params_.radius, a, b, extra)) return true;
    // Already within an agent's reach (it came close): only motions that do not approach it.
    for (const auto& o : grown) {
      if (planning::clear_of({o}, params_.radius, a, b, extra)) continue;
      const double now = (o.position - a).norm();
      if (!planning::clear_of({{o.position, 0.0, 0.0}}, 0.0, a, b, now - 1e-9)) {
        agent_blocked = true;
        return false;
      }
    }
    return true;
  });
  if (c.shielded) ++shielded_;
  if (agent_blocked && c.v == 0.0) {
    ++agent_waits_;
    reason_ = "waiting for an agent to clear the way";
    if (blocked_since_s_ < 0.0) blocked_since_s_ = in.now_s;
    if (in.now_s - blocked_since_s_ >= params_.replan_interval_s &&
        in.now_s - last_replan_s_ >= params_.replan_interval_s) {
      // Plan around the agent where it stands now.
      last_replan_s_ = in.now_s;
      blocked_since_s_ = -1.0;
      const bool was_retreating = retreating_;
      // Blocked again where the last plan around an agent started: that way past it is not
      // open either (the agent keeps standing in it), so it counts as no way around.
      const bool again = blocked_plan_at_ && (in.pose.p - *blocked_plan_at_).norm() < 0.05;
      blocked_plan_at_ = in.pose.p;
      tracker_.clear();
      if (again || !try_plan(in.pose, false)) {
        state_ = RoverState::kWait;
        if (!was_retreating) give_way(in.pose.p);
      }
      ++replans_;
    }
    return {};
  }
  blocked_since_s_ = -1.0;
  if (c.done) {
    tracker_.clear();
    state_ = RoverState::kWait;
    reason_ = retreating_ ? "gave way to an agent: waiting for a way past it"
                          : "at the certified point nearest to the goal";
    // Plan again once the certificate changes, or (after giving way) at once and then every
    // replan_interval_s while the agent still blocks.
    considered_seq_ = retreating_ ? 0 : cert_->seq;
    if (retreating_) trail_ = {in.pose.p};
    retreating_ = false;
    return {};
  }
  if (blocked_plan_at_ && (in.pose.p - *blocked_plan_at_).norm() >= 0.05) blocked_plan_at_.reset();
  if (!retreating_ && (trail_.empty() || (in.pose.p - trail_.back()).norm() >= 0.05)) {
    trail_.push_back(in.pose.p);
  }
  return {c.v, c.omega};
}

}  // namespace saegt::mission
