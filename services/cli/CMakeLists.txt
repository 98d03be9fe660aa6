# The `saegt` command. Its commands live in a small library so that the tests can exercise them
# (every bad-input class, whole missions) without a process per case.
add_library(saegt_cli_lib STATIC replay.cpp json_input.cpp mission_run.cpp mission_record.cpp render_record.cpp bench_safety.cpp
            launch.cpp)
target_include_directories(saegt_cli_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(saegt_cli_lib PUBLIC saegt_recording saegt_common saegt_sim saegt_scenario saegt_record saegt_render saegt_harness saegt_security saegt_transport
                      nlohmann_json::nlohmann_json PRIVATE saegt_paths saegt_warnings)

add_executable(saegt main.cpp)
target_link_libraries(saegt PRIVATE saegt_version saegt_cli_lib saegt_service_cli saegt_security saegt_warnings)
# `saegt launch` starts these from its own directory.
add_dependencies(saegt saegt-sim saegt-scout saegt-rover saegt-gs)
