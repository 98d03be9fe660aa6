# sim/: the simulated world (terrain fields, sensor, agents). Depends on common/core only (the
# build enforces it: the algorithm modules are not on its include path).
find_package(PNG REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(GDAL 3.6 REQUIRED)  # DEM terrain (src/dem.cpp only)
add_library(saegt_sim STATIC src/terrain.cpp src/world.cpp src/dem.cpp)
target_include_directories(saegt_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(saegt_sim PUBLIC saegt_core PRIVATE PNG::PNG yaml-cpp GDAL::GDAL saegt_warnings)
