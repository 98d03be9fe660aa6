find_package(yaml-cpp REQUIRED)
add_library(saegt_scenario STATIC scenario.cpp setup.cpp)
target_include_directories(saegt_scenario PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(saegt_scenario PUBLIC saegt_mission saegt_sim PRIVATE yaml-cpp saegt_warnings)
