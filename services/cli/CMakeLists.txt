# The `saegt` command. The replay contract (JSON in, JSON out) lives in a small library so the
# tests can exercise every bad-input class without a process per case.
add_library(saegt_replay STATIC replay.cpp json_input.cpp)
target_include_directories(saegt_replay PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(saegt_replay PUBLIC saegt_common nlohmann_json::nlohmann_json
                      PRIVATE saegt_warnings)

add_executable(saegt main.cpp)
target_link_libraries(saegt PRIVATE saegt_replay CLI11::CLI11 saegt_warnings)
