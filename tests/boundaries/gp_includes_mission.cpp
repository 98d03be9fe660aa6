// Forbidden: gp may use core only. Must not compile (boundaries.GpCannotIncludeMission).
#include "saegt/gp/gp_map.hpp"
#include "saegt/mission/scout_mission.hpp"
