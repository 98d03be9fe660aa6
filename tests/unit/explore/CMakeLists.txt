saegt_unit_test(explore_test )
