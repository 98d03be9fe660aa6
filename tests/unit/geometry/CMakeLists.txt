saegt_unit_test(geometry_test region_test.cpp)
