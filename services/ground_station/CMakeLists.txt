add_executable(saegt-gs main.cpp commands.cpp recorder.cpp)
target_link_libraries(saegt-gs PRIVATE saegt_version saegt_transport saegt_recording saegt_render saegt_service_cli saegt_warnings)
