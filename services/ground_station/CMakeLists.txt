# The Foxglove views are a library of their own (unit-tested); websocketpp's server (Boost.Asio)
# is compiled in gateway.cpp only.
find_package(Boost REQUIRED COMPONENTS system)
find_package(Threads REQUIRED)
add_library(saegt_gs_views STATIC foxglove_views.cpp)
target_include_directories(saegt_gs_views PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(saegt_gs_views PUBLIC saegt_transport PRIVATE saegt_warnings)
add_executable(saegt-gs main.cpp commands.cpp recorder.cpp gateway.cpp)
target_link_libraries(saegt-gs PRIVATE saegt_gs_views saegt_version saegt_transport saegt_recording
                      saegt_render saegt_service_cli Boost::system Threads::Threads saegt_warnings)
