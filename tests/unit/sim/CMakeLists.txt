saegt_unit_test(sim_test terrain_test.cpp)
find_package(PNG REQUIRED)
target_link_libraries(sim_test PRIVATE saegt_sim PNG::PNG)
