saegt_unit_test(cli_test replay_test.cpp)
target_link_libraries(cli_test PRIVATE saegt_cli_lib)
target_compile_definitions(cli_test PRIVATE SAEGT_CLI="$<TARGET_FILE:saegt>"
                           SAEGT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(cli_test saegt)
