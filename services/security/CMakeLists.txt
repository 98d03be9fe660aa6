# DDS Security credentials (OpenSSL 3): `saegt security`, `saegt launch` and every service's
# --security check. No DDS headers: the transport receives only file paths.
find_package(OpenSSL 3 REQUIRED)
add_library(saegt_security STATIC credentials.cpp)
target_include_directories(saegt_security PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(saegt_security PUBLIC saegt_core PRIVATE OpenSSL::Crypto
                      nlohmann_json::nlohmann_json saegt_warnings)
