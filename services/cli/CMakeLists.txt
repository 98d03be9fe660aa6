# The `saegt` command. Its commands live in small libraries so that the tests can exercise them
# (every bad-input class, whole missions) without a process per case.
#
# Two executables (replay_command.hpp): `saegt` in bin (front.cpp) links the replay and the SAEGT
# core only and runs `saegt replay` itself; it hands every other command line to the full tool set
# (main.cpp), built and installed as libexec/saegt/saegt.
add_library(saegt_replay_cli STATIC replay.cpp json_input.cpp replay_command.cpp)
target_include_directories(saegt_replay_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
                           ${PROJECT_SOURCE_DIR}/services/service_cli)
target_link_libraries(saegt_replay_cli PUBLIC saegt_explore saegt_files saegt_log saegt_version
                      CLI11::CLI11 nlohmann_json::nlohmann_json PRIVATE saegt_warnings)

add_library(saegt_cli_lib STATIC mission_run.cpp mission_record.cpp render_record.cpp bench_safety.cpp
            launch.cpp)
target_include_directories(saegt_cli_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(saegt_cli_lib PUBLIC saegt_replay_cli saegt_recording saegt_common saegt_sim saegt_scenario saegt_record saegt_render saegt_harness saegt_security saegt_transport
                      nlohmann_json::nlohmann_json PRIVATE saegt_paths saegt_warnings)

# The full tool set.
add_executable(saegt-tools main.cpp)
set_target_properties(saegt-tools PROPERTIES OUTPUT_NAME saegt
                      RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/${SAEGT_TOOLS_DIR})
target_link_libraries(saegt-tools PRIVATE saegt_version saegt_cli_lib saegt_service_cli saegt_security saegt_warnings)
# `saegt launch` starts these from the bin directory.
add_dependencies(saegt-tools saegt-sim saegt-scout saegt-rover saegt-gs)

# The light front. --as-needed: only the shared libraries it calls (libstdc++, libm, libc, and
# spdlog/fmt for the log) are loaded.
add_executable(saegt front.cpp)
target_link_libraries(saegt PRIVATE saegt_replay_cli saegt_paths saegt_warnings)
target_link_options(saegt PRIVATE -Wl,--as-needed)
add_dependencies(saegt saegt-tools)
