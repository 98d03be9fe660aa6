# common/: the pure algorithm library (no DDS, no simulator, no I/O).
add_library(saegt_common STATIC
  src/core/grid.cpp
  src/core/error.cpp
  src/core/format.cpp
  src/gp/gp_map.cpp
  src/gp/exact_gp.cpp
  src/safety/safe_set.cpp
  src/safety/certificate.cpp
  src/explore/subgoal.cpp
  src/explore/explorer.cpp
  src/control/local_free_space.cpp
  src/control/diffeomorphism.cpp
  src/control/path_tracker.cpp
  src/geometry/cell_region.cpp
  src/geometry/certified_region.cpp
  src/geometry/polygon_check.cpp
  src/mission/certificate_acceptance.cpp
  src/mission/certified_path.cpp
  src/mission/scout_mission.cpp
  src/mission/scout_agent.cpp
  src/mission/agent_link.cpp
)
add_library(saegt::common ALIAS saegt_common)
target_include_directories(saegt_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
find_package(CGAL 5.5 REQUIRED)
target_link_libraries(saegt_common PRIVATE Eigen3::Eigen CGAL::CGAL saegt_warnings)

# common/planning: the rover's global planner. OMPL (in global_planner.cpp only) and CGAL's
# predicates (footprint_region.cpp), both private. Debian's OMPL CMake file lists
# libboost_filesystem.so, which only exists with libboost-filesystem-dev: wrap libompl.so (which
# carries its own Boost and ODE dependencies) in an imported target instead.
find_package(ompl REQUIRED)
find_library(SAEGT_OMPL_LIBRARY NAMES ompl PATHS /usr/lib/x86_64-linux-gnu REQUIRED)
find_path(SAEGT_OMPL_INCLUDE_DIR ompl/base/Planner.h PATHS ${OMPL_INCLUDE_DIRS}
          /usr/include/ompl-1.5 REQUIRED)
find_package(Boost REQUIRED)
add_library(saegt_ompl INTERFACE)
target_include_directories(saegt_ompl SYSTEM INTERFACE ${SAEGT_OMPL_INCLUDE_DIR})
target_link_libraries(saegt_ompl INTERFACE ${SAEGT_OMPL_LIBRARY} Eigen3::Eigen Boost::headers)
add_library(saegt_planning STATIC src/planning/footprint_region.cpp src/planning/global_planner.cpp
            src/mission/rover_mission.cpp src/mission/rover_agent.cpp)
target_include_directories(saegt_planning PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(saegt_planning PUBLIC saegt_common PRIVATE saegt_ompl CGAL::CGAL
                      saegt_warnings)
