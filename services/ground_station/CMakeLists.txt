# websocketpp (Boost.Asio) is compiled in gateway.cpp only.
find_package(Boost REQUIRED COMPONENTS system)
find_package(Threads REQUIRED)
add_executable(saegt-gs main.cpp commands.cpp recorder.cpp gateway.cpp foxglove_views.cpp)
target_link_libraries(saegt-gs PRIVATE saegt_version saegt_transport saegt_recording saegt_render
                      saegt_service_cli Boost::system Threads::Threads saegt_warnings)
