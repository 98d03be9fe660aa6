add_executable(saegt-rover main.cpp)
target_link_libraries(saegt-rover PRIVATE saegt_version saegt_transport saegt_record saegt_scenario saegt_planning saegt_service_cli
                      saegt_warnings)
