#pragma once
/// @file
/// Mission pictures: the true field f as a colour map (dark: low, yellow: high) with its h contour
/// (the boundary of f >= h, black), and on top the certified set S_t (translucent light blue with
/// its outline), the frontier G_t (red), subgoal (purple), goal (dark blue), the outlines of the
/// certified polygon's obstacles, the local free space (green) and the paths, with a legend of
/// exactly what is drawn and a scale bar; drawn with cairo and written as PNG. Without the true
/// field (a ground station knows only the certificate) the background is white.

#include <optional>
#include <string>
#include <vector>

#include "saegt/core/grid.hpp"
#include "saegt/core/types.hpp"

namespace saegt::render {

/// Everything one picture shows. Per-cell vectors are row-major over `grid` (empty: not drawn).
struct MapPicture {
  std::string title;
  std::vector<std::uint8_t> truth_safe;  ///< 1 where the true f >= h (draws the h contour)
  std::vector<float> truth_field;        ///< the true f at cell centres (the colour map)
  std::vector<std::uint8_t> safe;        ///< S_t
  std::vector<std::uint8_t> frontier;    ///< G_t
  std::optional<core::Vec2> subgoal;
  std::optional<core::Vec2> goal;
  std::vector<core::Vec2> driven_path;   ///< where the scout walked
  std::vector<core::Vec2> planned_path;  ///< where it is heading
  std::optional<core::Vec2> scout;
  std::vector<core::Vec2> measurements;  ///< measurement positions (small dots)
  std::vector<std::vector<core::Vec2>>
      obstacles;  ///< workspace minus the certified polygon (outlined, not filled)
  std::vector<core::Vec2> local_free_space;  ///< the reactive controller's LF (green)
  std::string local_free_space_label = "local free space";  ///< legend text (physical or model)
  std::optional<core::Vec2> rover;       ///< the rover's position (drawn as its footprint)
  double rover_radius = 0.0;             ///< metres
  std::vector<core::Vec2> rover_plan;    ///< the rover's current global plan
  std::vector<core::Vec2> rover_driven;  ///< where the rover drove
  /// A fleet's further agents, drawn like the first scout and rover (docs/fleets.md).
  struct Agent {
    core::Vec2 position;
    std::vector<core::Vec2> driven;  ///< where it went
    std::vector<core::Vec2> plan;    ///< where it is heading
    std::optional<core::Vec2> subgoal;
    double radius = 0.0;             ///< rovers: the footprint, metres
    std::optional<core::Vec2> goal;  ///< scouts: its own goal
  };
  std::vector<Agent> more_scouts, more_rovers;
};

/// DIR/series.png: certified area (m^2) and distance to goal (m) against iteration, two panels
/// sharing the x axis. `distance_to_goal` may be empty (goal-free exploration: one panel).
/// @throws std::runtime_error naming the path when cairo cannot write it.
void write_series_png(const std::string& title, const std::vector<double>& iteration,
                      const std::vector<double>& certified_area,
                      const std::vector<double>& distance_to_goal, const std::string& png_path);

/// Writes `picture` to `png_path`. Cell side in whole pixels: floor(900 / max(nx, ny)), clamped to
/// [1, 24].
/// @throws std::runtime_error naming the path when cairo cannot write it.
void write_png(const core::Grid& grid, const MapPicture& picture, const std::string& png_path);

}  // namespace saegt::render
