saegt_unit_test(sim_test terrain_test.cpp dem_test.cpp)
find_package(PNG REQUIRED)
find_package(GDAL REQUIRED)
target_link_libraries(sim_test PRIVATE saegt_sim PNG::PNG GDAL::GDAL)
