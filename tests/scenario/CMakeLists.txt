# End-to-end missions, in process (the command line as a process is in tests/integration).
add_executable(scenario_test mission_scenarios_test.cpp fleet_scenarios_test.cpp)
target_link_libraries(scenario_test PRIVATE saegt_cli_lib saegt_test_support GTest::gtest
                      GTest::gtest_main saegt_warnings)
gtest_discover_tests(scenario_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS scenario)
