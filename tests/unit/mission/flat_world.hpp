#pragma once
// A flat, safe 6 m x 3 m world (f = 1500 everywhere, h = 1000) with a goal 4 m from the start:
// the scout's tests drive ScoutMission and ScoutAgent on it.
#include "saegt/mission/scout_mission.hpp"
#include "saegt_test/grids.hpp"

namespace saegt::test {

struct FlatWorld {
  core::Grid grid = grid_of(24, 12, 0.25);
  core::CellIndex start_cell = grid.index(2, 6);
  core::Vec2 start = grid.centre(start_cell);
  mission::ScoutParams params = [] {
    mission::ScoutParams q;
    q.explorer.gp.kernel = {300.0, 0.8, 10.0, 1500.0, 0.0};
    q.explorer.safety.beta = 9.0;
    q.explorer.safety.lipschitz = 100.0;
    q.explorer.safety.h = 1000.0;
    q.explorer.goal = core::Vec2{5.1, 1.6};
    q.speed = 0.5;
    q.max_iterations = 200;
    return q;
  }();
};

}  // namespace saegt::test
