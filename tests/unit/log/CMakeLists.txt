saegt_unit_test(log_test log_test.cpp)
target_link_libraries(log_test PRIVATE saegt_log)
