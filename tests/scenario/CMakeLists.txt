# End-to-end missions (in process) and the `saegt mission` command line.
add_executable(scenario_test mission_scenarios_test.cpp)
target_link_libraries(scenario_test PRIVATE saegt_cli_lib GTest::gtest GTest::gtest_main saegt_warnings)
target_compile_definitions(scenario_test PRIVATE SAEGT_CLI="$<TARGET_FILE:saegt>"
                           SAEGT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(scenario_test saegt)
gtest_discover_tests(scenario_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS scenario)
