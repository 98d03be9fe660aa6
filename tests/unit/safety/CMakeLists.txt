saegt_unit_test(safety_test safe_set_test.cpp certificate_test.cpp)
