// Allowed: mission -> explore -> gp. Must compile (the control of the two forbidden cases).
#include "saegt/gp/gp_map.hpp"
#include "saegt/mission/scout_mission.hpp"
