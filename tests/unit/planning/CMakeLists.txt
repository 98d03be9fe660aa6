saegt_unit_test(planning_test footprint_region_test.cpp global_planner_test.cpp
                certified_path_test.cpp shortest_path_test.cpp)
target_link_libraries(planning_test PRIVATE saegt_planning)
add_executable(planning_pairs_slow_test pairs_default_test.cpp)
target_link_libraries(planning_pairs_slow_test PRIVATE saegt_planning GTest::gtest GTest::gtest_main
                      saegt_warnings)
add_test(NAME planning.HundredRandomPairsWithTheDefaultPlanner COMMAND planning_pairs_slow_test)
set_tests_properties(planning.HundredRandomPairsWithTheDefaultPlanner PROPERTIES LABELS "unit;slow"
                     TIMEOUT 600)
