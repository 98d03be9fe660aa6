saegt_unit_test(core_test )
