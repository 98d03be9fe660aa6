# systemd readiness, status and watchdog (sd_notify through libsystemd).
find_package(PkgConfig REQUIRED)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
add_library(saegt_notify STATIC notify.cpp)
target_include_directories(saegt_notify PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(saegt_notify PRIVATE PkgConfig::SYSTEMD saegt_warnings)
