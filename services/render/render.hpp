#pragma once
/// @file
/// Mission pictures in the paper's legend (white: true f >= h; gray: f < h; light blue: S_t;
/// red: G_t; purple: current subgoal; dark blue: goal; black: obstacles; green: local free space),
/// with the scout's path, a legend box and a scale bar, drawn with cairo and written as PNG by
/// cairo.

#include <optional>
#include <string>
#include <vector>

#include "saegt/core/grid.hpp"
#include "saegt/core/types.hpp"

namespace saegt::render {

/// Everything one picture shows. Per-cell vectors are row-major over `grid` (empty: not drawn).
struct MapPicture {
  std::string title;
  std::vector<std::uint8_t> truth_safe;  ///< 1 where the true f >= h
  std::vector<std::uint8_t> safe;        ///< S_t
  std::vector<std::uint8_t> frontier;    ///< G_t
  std::optional<core::Vec2> subgoal;
  std::optional<core::Vec2> goal;
  std::vector<core::Vec2> driven_path;   ///< where the scout walked
  std::vector<core::Vec2> planned_path;  ///< where it is heading
  std::optional<core::Vec2> scout;
  std::vector<core::Vec2> measurements;  ///< measurement positions (small dots)
  std::vector<std::vector<core::Vec2>>
      obstacles;                             ///< workspace minus the certified polygon (black)
  std::vector<core::Vec2> local_free_space;  ///< the reactive controller's LF (green)
  std::string local_free_space_label = "local free space";  ///< legend text (physical or model)
  std::optional<core::Vec2> rover;       ///< the rover's position (drawn as its footprint)
  double rover_radius = 0.0;             ///< metres
  std::vector<core::Vec2> rover_plan;    ///< the rover's current global plan
  std::vector<core::Vec2> rover_driven;  ///< where the rover drove
};

/// Writes `picture` to `png_path`. Cell side in whole pixels: floor(900 / max(nx, ny)), clamped to
/// [1, 24].
/// @throws std::runtime_error naming the path when cairo cannot write it.
void write_png(const core::Grid& grid, const MapPicture& picture, const std::string& png_path);

}  // namespace saegt::render
