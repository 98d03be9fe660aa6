# The only library that includes Fast DDS headers (transport.cpp). codec, msg_json and service
# use the generated message structs (Fast CDR only) and transport.hpp.
find_package(ZLIB REQUIRED)
find_package(tinyxml2 REQUIRED)  # the XML profile checked before Fast DDS reads it
add_library(saegt_transport STATIC transport.cpp shared_memory.cpp codec.cpp codec_agents.cpp region_delta.cpp protocol.cpp msg_json.cpp raw.cpp
            service.cpp fatal_signal.cpp)
target_include_directories(saegt_transport PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(saegt_transport PUBLIC saegt_notify saegt_msgs saegt_idl_text saegt_mission saegt_security nlohmann_json::nlohmann_json
                      PRIVATE saegt_paths saegt_log ZLIB::ZLIB tinyxml2::tinyxml2 saegt_warnings)
