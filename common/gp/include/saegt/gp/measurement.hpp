#pragma once
/// @file
/// A proprioceptive traversability measurement y = f(x) + eps (paper Eq. 1).

#include "saegt/core/types.hpp"

namespace saegt::gp {

/// One observation at an exact position (never snapped to a cell).
struct Measurement {
  core::Vec2 position;  ///< where the foot touched the terrain, metres
  double value = 0.0;   ///< observed traversability y (units of f)
};

}  // namespace saegt::gp
