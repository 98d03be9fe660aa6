saegt_unit_test(gp_test gp_map_test.cpp)
