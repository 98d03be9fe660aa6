# The version line of every executable (project(VERSION) + git describe, refreshed every build).
set(version_header ${CMAKE_CURRENT_BINARY_DIR}/generated/saegt_version_info.hpp)
add_custom_target(saegt_version_info
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DSAEGT_VERSION=${PROJECT_VERSION}
          -DIN=${CMAKE_CURRENT_SOURCE_DIR}/version_info.hpp.in -DOUT=${version_header}
          -P ${PROJECT_SOURCE_DIR}/cmake/saegt_version.cmake
  BYPRODUCTS ${version_header}
  COMMENT "saegt version" VERBATIM)
add_library(saegt_version STATIC version.cpp)
add_dependencies(saegt_version saegt_version_info)
target_include_directories(saegt_version PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
                           PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(saegt_version PRIVATE saegt_warnings)
