# common/: the pure algorithm modules (no DDS, no simulator, no I/O). One library per module, each
# with its own include directory, linked only to the modules it may use: an include of a module
# outside those arrows does not compile (tests/boundaries shows one). The arrows:
#   core <- gp, safety;  gp, safety <- explore;  safety <- geometry <- control;
#   geometry, safety <- planning;  control, explore, planning <- mission.
# Heavy dependencies stay private to the translation units that need them (CGAL, Eigen, OMPL).
find_package(CGAL 5.5 REQUIRED)

# Debian's OMPL CMake file lists libboost_filesystem.so, which only exists with
# libboost-filesystem-dev: wrap libompl.so (which carries its own Boost and ODE dependencies) in
# an imported target instead.
find_package(ompl REQUIRED)
find_library(SAEGT_OMPL_LIBRARY NAMES ompl PATHS /usr/lib/x86_64-linux-gnu REQUIRED)
find_path(SAEGT_OMPL_INCLUDE_DIR ompl/base/Planner.h PATHS ${OMPL_INCLUDE_DIRS}
          /usr/include/ompl-1.5 REQUIRED)
find_package(Boost REQUIRED)
add_library(saegt_ompl INTERFACE)
target_include_directories(saegt_ompl SYSTEM INTERFACE ${SAEGT_OMPL_INCLUDE_DIR})
target_link_libraries(saegt_ompl INTERFACE ${SAEGT_OMPL_LIBRARY} Eigen3::Eigen Boost::headers)

# saegt_module(<name> SOURCES <files> [USES <modules>] [PRIVATE <libraries>])
function(saegt_module name)
  cmake_parse_arguments(M "" "" "SOURCES;USES;PRIVATE" ${ARGN})
  add_library(saegt_${name} STATIC ${M_SOURCES})
  add_library(saegt::${name} ALIAS saegt_${name})
  target_include_directories(saegt_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/${name}/include)
  list(TRANSFORM M_USES PREPEND saegt_)
  target_link_libraries(saegt_${name} PUBLIC ${M_USES} PRIVATE ${M_PRIVATE} saegt_warnings)
endfunction()

saegt_module(core SOURCES core/src/grid.cpp core/src/error.cpp core/src/format.cpp)
saegt_module(gp SOURCES gp/src/gp_map.cpp gp/src/exact_gp.cpp USES core PRIVATE Eigen3::Eigen)
saegt_module(safety SOURCES safety/src/safe_set.cpp safety/src/certificate.cpp USES core)
saegt_module(explore SOURCES explore/src/subgoal.cpp explore/src/explorer.cpp USES gp safety)
saegt_module(geometry
             SOURCES geometry/src/cell_region.cpp geometry/src/certified_region.cpp
                     geometry/src/polygon_check.cpp
             USES safety PRIVATE CGAL::CGAL)
saegt_module(control
             SOURCES control/src/local_free_space.cpp control/src/diffeomorphism.cpp
                     control/src/path_tracker.cpp
             USES geometry)
saegt_module(planning
             SOURCES planning/src/footprint_region.cpp planning/src/global_planner.cpp
                     planning/src/certified_path.cpp planning/src/shortest_path.cpp
             USES geometry safety PRIVATE saegt_ompl CGAL::CGAL)
saegt_module(mission
             SOURCES mission/src/certificate_acceptance.cpp mission/src/scout_mission.cpp
                     mission/src/scout_agent.cpp mission/src/agent_link.cpp
                     mission/src/rover_mission.cpp mission/src/rover_agent.cpp
             USES control explore planning)

# Everything of common/, for tools and tests that use several modules.
add_library(saegt_common INTERFACE)
add_library(saegt::common ALIAS saegt_common)
target_link_libraries(saegt_common INTERFACE saegt_mission)
