# What every test shares: grids and polygons, temporary directories, child processes.
add_library(saegt_test_support INTERFACE)
target_include_directories(saegt_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(saegt_test_support INTERFACE saegt_core)
target_compile_definitions(saegt_test_support INTERFACE
                           SAEGT_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}"
                           SAEGT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
