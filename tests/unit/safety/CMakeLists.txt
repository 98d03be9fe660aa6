saegt_unit_test(safety_test )
