saegt_unit_test(gp_test )
