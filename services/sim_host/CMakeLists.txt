add_executable(saegt-sim main.cpp dds_agents.cpp)
target_link_libraries(saegt-sim PRIVATE saegt_version saegt_harness saegt_transport saegt_record saegt_render
                      saegt_scenario saegt_service_cli saegt_warnings)
