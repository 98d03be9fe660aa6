saegt_unit_test(core_test grid_test.cpp)
