# MCAP files from the public specification (no DDS, no mission code): zstd chunks, zlib CRCs.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
find_package(ZLIB REQUIRED)
add_library(saegt_mcap STATIC mcap.cpp)
target_include_directories(saegt_mcap PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(saegt_mcap PRIVATE PkgConfig::ZSTD ZLIB::ZLIB saegt_warnings)
