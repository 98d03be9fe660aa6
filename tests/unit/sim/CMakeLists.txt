saegt_unit_test(sim_test terrain_test.cpp)
target_link_libraries(sim_test PRIVATE saegt_sim)
