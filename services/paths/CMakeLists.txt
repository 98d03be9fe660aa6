# Run-time paths of the installed data (relative to the executable; SAEGT_DATA_DIR overrides) and
# of the full `saegt` tool set in libexec/saegt.
add_library(saegt_paths STATIC paths.cpp)
target_include_directories(saegt_paths PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(saegt_paths PRIVATE SAEGT_BIN_TO_DATA="${SAEGT_BIN_TO_DATA}"
                           SAEGT_TOOLS_DIR="${SAEGT_TOOLS_DIR}"
                           SAEGT_TOOLS_TO_BIN="${SAEGT_TOOLS_TO_BIN}"
                           SAEGT_BIN_TO_TOOLS="${SAEGT_BIN_TO_TOOLS}")
target_link_libraries(saegt_paths PRIVATE saegt_warnings)
