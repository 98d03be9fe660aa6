# The mission harness (World, judge, records) and its in-process endpoints. No DDS.
add_library(saegt_harness STATIC harness.cpp in_process.cpp judge.cpp)
target_include_directories(saegt_harness PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(saegt_harness PUBLIC saegt_record saegt_render saegt_scenario saegt_sim
                      saegt_mission nlohmann_json::nlohmann_json PRIVATE saegt_warnings)
