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
  # Third-party clients from npm (Foxglove WebSocket, MCAP, OMG IDL), pinned by
  # tests/js/package-lock.json and installed into the build tree by a test fixture.
  find_program(NPM_EXECUTABLE npm REQUIRED)
  set(SAEGT_JS_DIR ${CMAKE_BINARY_DIR}/js)
  configure_file(${SAEGT_TEST_ROOT}/js/package.json ${SAEGT_JS_DIR}/package.json COPYONLY)
  configure_file(${SAEGT_TEST_ROOT}/js/package-lock.json ${SAEGT_JS_DIR}/package-lock.json COPYONLY)
  add_test(NAME js.npm_ci COMMAND ${NPM_EXECUTABLE} ci --no-audit --no-fund --loglevel=error
           WORKING_DIRECTORY ${SAEGT_JS_DIR})
  set_tests_properties(js.npm_ci PROPERTIES FIXTURES_SETUP js_clients LABELS integration TIMEOUT 300)
  add_subdirectory(unit)
  add_subdirectory(scenario)
  add_subdirectory(integration)
  add_subdirectory(boundaries)
endif()
if(SAEGT_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
