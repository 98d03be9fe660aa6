#pragma once
/// @file
/// The mission as Foxglove's well-known JSON schemas, so that its stock 3D panel shows it without
/// configuration: a `foxglove.Grid` of the GP map (fields mean, lower, upper and certified, one
/// float32 each) and a `foxglove.SceneUpdate` of the certified polygons, the frontier, the agents'
/// footprints and the planned paths. Built from the wire messages by the gateway
/// (`saegt-gs serve`); only certificates that pass verification are drawn.
///
/// Complexity: ingesting a map tile is O(tile cells); a SafeRegion O(|D| + discs + vertices)
/// (decoding and verification); grid_json() O(|D|); scene_json() O(polygon vertices + frontier +
/// path points).

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "saegt/core/grid.hpp"
#include "saegt/geometry/cell_region.hpp"
#include "saegt_msgs.h"

namespace saegt::gs {

/// JSON Schemas (draft 2020-12 subset) of the foxglove types we publish, as Foxglove publishes
/// them in @foxglove/schemas (what `advertise` sends as `schema`).
const std::string& grid_json_schema();
const std::string& scene_update_json_schema();

/// What the gateway knows of one scout's mission, from the messages it received.
class MissionView {
 public:
  /// The largest grid drawn (cells); larger ones are refused before anything is allocated.
  static constexpr long long kMaxCells = 16'000'000;
  /// @param footprint_radius_m radius of the agent footprints drawn (m).
  explicit MissionView(double footprint_radius_m = 0.25) : footprint_(footprint_radius_m) {}

  /// Takes a map tile into the grid (a tile of another grid geometry starts a new grid).
  /// False when the tile is malformed (sizes or bounds) and was ignored.
  bool add(const msg::TraversabilityMap& tile);
  /// Takes a certificate when it decodes and verifies against itself; else false and `why`.
  bool add(const msg::SafeRegion& region, std::string& why);
  void add(const msg::Frontier& frontier) { frontier_ = frontier; }
  void add(const msg::AgentState& state) { agents_[state.agent_id()] = {state.x(), state.y()}; }
  void add(const msg::Subgoal& subgoal) { subgoal_ = subgoal; }
  void add(const msg::RoverPlan& plan) { plans_[plan.agent_id()] = plan; }

  /// A foxglove.Grid message, or none before the first tile. `stamp_ns` is its timestamp.
  std::optional<nlohmann::json> grid_json(std::uint64_t stamp_ns) const;
  /// A foxglove.SceneUpdate message (empty entities before anything arrived).
  nlohmann::json scene_json(std::uint64_t stamp_ns) const;

  /// Counters for the tests and `serve`'s final line.
  long tiles = 0, bad_tiles = 0, certificates = 0, refused_certificates = 0;

 private:
  double footprint_;
  std::optional<core::GridParams> grid_;
  std::vector<float> mean_, lower_, upper_;  // NaN until a tile sets them
  std::vector<std::uint8_t> safe_;
  std::vector<geometry::PolygonWithHoles> polygons_;
  std::optional<msg::Frontier> frontier_;
  std::optional<msg::Subgoal> subgoal_;
  std::map<std::string, std::pair<double, double>> agents_;
  std::map<std::string, msg::RoverPlan> plans_;
  std::uint64_t certificate_seq_ = 0;
};

}  // namespace saegt::gs
