add_executable(saegt-scout main.cpp)
target_link_libraries(saegt-scout PRIVATE saegt_version saegt_transport saegt_record saegt_scenario saegt_service_cli
                      saegt_warnings)
