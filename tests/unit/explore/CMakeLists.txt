saegt_unit_test(explore_test explorer_test.cpp)
target_link_libraries(explore_test PRIVATE Eigen3::Eigen)
