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
  src/geometry/cell_region.cpp
  src/geometry/certified_region.cpp
  src/mission/certified_path.cpp
  src/mission/scout_mission.cpp
)
add_library(saegt::common ALIAS saegt_common)
target_include_directories(saegt_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
find_package(CGAL 5.5 REQUIRED)
target_link_libraries(saegt_common PRIVATE Eigen3::Eigen CGAL::CGAL saegt_warnings)
