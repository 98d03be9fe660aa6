// Forbidden: the simulator may use common/core only, never the algorithm. Must not compile.
#include "saegt/safety/safe_set.hpp"
#include "saegt/sim/world.hpp"
