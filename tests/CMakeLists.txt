set(SAEGT_TEST_ROOT ${CMAKE_CURRENT_SOURCE_DIR})
if(BUILD_TESTING)
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(support)
  # One executable per module, mirroring common/ (and later sim/).
  function(saegt_unit_test name)
    add_executable(${name} ${ARGN})
    target_link_libraries(${name} PRIVATE saegt_common saegt_test_support GTest::gtest
                          GTest::gtest_main saegt_warnings)
    target_include_directories(${name} PRIVATE ${SAEGT_TEST_ROOT}/unit)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                         PROPERTIES LABELS unit
                         ENVIRONMENT SAEGT_TEST_DATA=${SAEGT_TEST_ROOT}/data)
  endfunction()
  add_subdirectory(unit)
  add_subdirectory(scenario)
  add_subdirectory(integration)
  add_subdirectory(boundaries)
endif()
if(SAEGT_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
