# Run-time paths of the installed data (relative to the executable; SAEGT_DATA_DIR overrides).
add_library(saegt_paths STATIC paths.cpp)
target_include_directories(saegt_paths PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(saegt_paths PRIVATE SAEGT_BIN_TO_DATA="${SAEGT_BIN_TO_DATA}")
target_link_libraries(saegt_paths PRIVATE saegt_warnings)
