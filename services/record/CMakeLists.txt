# Files written atomically: light, for the `saegt replay` front as well.
add_library(saegt_files STATIC files.cpp)
target_include_directories(saegt_files PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(saegt_files PUBLIC saegt_core PRIVATE saegt_warnings)

# Recording: pass criteria and metrics.json, trace.csv, atomic files.
add_library(saegt_record STATIC record.cpp)
target_include_directories(saegt_record PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(saegt_record PUBLIC saegt_files saegt_scenario saegt_common nlohmann_json::nlohmann_json
                      PRIVATE saegt_warnings)
