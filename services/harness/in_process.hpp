#pragma once
/// @file
/// The in-process endpoints: the agents run in the harness's process, called directly.
/// InProcessScout hands each new certificate to the in-process rover as the wire would (the
/// polygons built from the quantised discs, numbered like the SafeRegion seq).

#include <memory>
#include <vector>

#include "harness.hpp"

namespace saegt::harness {

class InProcessRover;

/// The rovers a fleet's in-process scouts hand their certificates to: each seq once (every
/// scout of the fleet holds the same certificate for a seq), by the first scout to answer with
/// it.
struct InProcessOffer {
  std::vector<InProcessRover*> rovers;
  std::uint64_t offered = 0;  ///< the newest seq handed over
};

class InProcessScout : public ScoutEndpoint {
 public:
  /// The one scout of a scenario (and its one rover, if any).
  InProcessScout(const scenario::Scenario& scenario, InProcessRover* rover = nullptr);
  /// Scout `index` of a fleet; its certificates go to `offer`'s rovers as polygons of the
  /// certified components holding any agent (mission::published_polygons).
  InProcessScout(const scenario::Scenario& scenario, std::size_t index, InProcessOffer* offer);

  ScoutReply step(const mission::ScoutTick& tick) override;
  record::ScoutSummary summary() override;
  void draw(render::MapPicture& picture, core::Vec2 scout_position) const override;
  std::vector<geometry::PolygonWithHoles> final_polygons(core::Vec2 position) const override;
  Progress progress() const override;

  const mission::ScoutAgent& agent() const { return agent_; }

 private:
  core::Grid grid_;
  mission::ScoutAgent agent_;
  InProcessRover* rover_ = nullptr;
  InProcessOffer* offer_ = nullptr;
  std::shared_ptr<const safety::Certificate> certificate_;
  int certificate_t_ = -1;
};

class InProcessRover : public RoverEndpoint {
 public:
  /// Rover `index` of the scenario (0: its first).
  explicit InProcessRover(const scenario::Scenario& scenario, std::size_t index = 0);

  RoverReply step(const mission::RoverTick& tick) override;
  RoverReport report() override;
  std::vector<core::Vec2> plan() const override { return agent_.mission().plan(); }
  const mission::RoverAgent& agent() const { return agent_; }

  /// A new certificate from the scout (ignored once the rover is done).
  void offer(const std::vector<geometry::PolygonWithHoles>& polygons, std::uint64_t seq,
             double now_s);

 private:
  mission::RoverAgent agent_;
};

/// Every agent of a scenario in process, wired as `saegt mission` runs them: one scout (and its
/// rover) as before fleets, or a fleet whose scouts hand the rovers the shared certificate.
class InProcessFleet {
 public:
  explicit InProcessFleet(const scenario::Scenario& scenario);
  InProcessFleet(const InProcessFleet&) = delete;
  InProcessFleet& operator=(const InProcessFleet&) = delete;

  /// The endpoints in fleet order, for MissionHarness::run.
  std::vector<ScoutEndpoint*> scout_endpoints() const;
  std::vector<RoverEndpoint*> rover_endpoints() const;
  const std::vector<std::unique_ptr<InProcessScout>>& scouts() const { return scouts_; }
  const std::vector<std::unique_ptr<InProcessRover>>& rovers() const { return rovers_; }

 private:
  std::vector<std::unique_ptr<InProcessRover>> rovers_;
  InProcessOffer offer_;
  std::vector<std::unique_ptr<InProcessScout>> scouts_;
};

/// The report of a RoverMission (shared by the in-process endpoint and the rover's status).
RoverReport rover_report(const mission::RoverMission& rover);

}  // namespace saegt::harness
