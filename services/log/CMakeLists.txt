# The services' log (spdlog behind one translation unit).
find_package(spdlog REQUIRED)
add_library(saegt_log STATIC log.cpp)
target_include_directories(saegt_log PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(saegt_log PUBLIC saegt_core PRIVATE spdlog::spdlog saegt_warnings)
