add_executable(saegt-gs main.cpp commands.cpp)
target_link_libraries(saegt-gs PRIVATE saegt_version saegt_transport saegt_render saegt_service_cli saegt_warnings)
