saegt_unit_test(cli_test replay_test.cpp)
target_link_libraries(cli_test PRIVATE saegt_cli_lib)
