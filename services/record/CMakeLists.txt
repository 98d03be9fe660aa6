# Recording: pass criteria and metrics.json, trace.csv, atomic files.
add_library(saegt_record STATIC record.cpp)
target_include_directories(saegt_record PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(saegt_record PUBLIC saegt_scenario saegt_common nlohmann_json::nlohmann_json
                      PRIVATE saegt_warnings)
