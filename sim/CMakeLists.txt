# sim/: the simulated world (terrain fields, sensor, agents). Depends on common/core only (the
# build enforces it: the algorithm modules are not on its include path).
find_package(PNG REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(GDAL 3.6 REQUIRED)

# DEM terrain through GDAL, in a module of its own that load_terrain_dem opens on first use: GDAL
# brings about 90 shared libraries whose start-up would cost every process ~60 ms. It sits in
# <libdir>/saegt/ in the build tree as in an install, found relative to the executable.
set(SAEGT_DEM_MODULE_DIR ${CMAKE_INSTALL_LIBDIR}/saegt)
file(RELATIVE_PATH SAEGT_BIN_TO_DEM_MODULE /prefix/${CMAKE_INSTALL_BINDIR}
     /prefix/${SAEGT_DEM_MODULE_DIR})
# The full `saegt` tool set runs from SAEGT_TOOLS_DIR (libexec/saegt), not bin/.
file(RELATIVE_PATH SAEGT_TOOLS_TO_DEM_MODULE /prefix/${SAEGT_TOOLS_DIR} /prefix/${SAEGT_DEM_MODULE_DIR})
add_library(saegt_dem MODULE src/dem_module.cpp)
set_target_properties(saegt_dem PROPERTIES PREFIX "lib" OUTPUT_NAME saegt_dem
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/${SAEGT_DEM_MODULE_DIR})
target_include_directories(saegt_dem PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(saegt_dem PRIVATE saegt_core GDAL::GDAL saegt_warnings)
install(TARGETS saegt_dem LIBRARY DESTINATION ${SAEGT_DEM_MODULE_DIR})

add_library(saegt_sim STATIC src/terrain.cpp src/world.cpp src/dem_loader.cpp)
target_include_directories(saegt_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_definitions(saegt_sim PRIVATE SAEGT_BIN_TO_DEM_MODULE="${SAEGT_BIN_TO_DEM_MODULE}"
                           SAEGT_TOOLS_DIR="${SAEGT_TOOLS_DIR}"
                           SAEGT_TOOLS_TO_DEM_MODULE="${SAEGT_TOOLS_TO_DEM_MODULE}")
target_link_libraries(saegt_sim PUBLIC saegt_core PRIVATE PNG::PNG yaml-cpp ${CMAKE_DL_LIBS}
                      saegt_warnings)
add_dependencies(saegt_sim saegt_dem)  # whatever reads scenarios can read a DEM
