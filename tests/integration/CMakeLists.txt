# Real processes over Fast DDS on loopback. Every test has its own domain id and runs inside a
# fixture that cleans Fast DDS shared-memory leftovers (`fastdds shm clean`) before and after.
find_program(FASTDDS_TOOL fastdds REQUIRED)
add_executable(dds_integration_test dds_test.cpp)
target_link_libraries(dds_integration_test PRIVATE saegt_transport saegt_record saegt_scenario
                      saegt_planning
                      GTest::gtest GTest::gtest_main saegt_warnings)
target_compile_definitions(dds_integration_test PRIVATE
                           SAEGT_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}"
                           SAEGT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(dds_integration_test saegt saegt-sim saegt-scout saegt-rover saegt-gs)

add_test(NAME dds.shm_clean_before COMMAND ${FASTDDS_TOOL} shm clean)
set_tests_properties(dds.shm_clean_before PROPERTIES FIXTURES_SETUP dds_shm LABELS integration)
add_test(NAME dds.shm_clean_after COMMAND ${FASTDDS_TOOL} shm clean)
set_tests_properties(dds.shm_clean_after PROPERTIES FIXTURES_CLEANUP dds_shm LABELS integration)

function(saegt_dds_test name domain timeout)
  add_test(NAME dds.${name} COMMAND dds_integration_test --gtest_filter=Dds.${name})
  set_tests_properties(dds.${name} PROPERTIES
    FIXTURES_REQUIRED dds_shm
    LABELS "${ARGN}"
    TIMEOUT ${timeout}
    ENVIRONMENT "SAEGT_DDS_DOMAIN=${domain};SAEGT_DDS_PROFILE=${PROJECT_SOURCE_DIR}/deploy/dds/loopback.xml;ROS_DISCOVERY_SERVER=;SKIP_DEFAULT_XML_FILE=1")
endfunction()
saegt_dds_test(LateJoinerGetsTheCurrentCertificate 101 120 integration)
saegt_dds_test(RoverRejectsMalformedCertificatesAndKeepsRunning 102 120 integration)
saegt_dds_test(RoverNoticesAKilledScoutWithinTheLivelinessLease 103 120 integration)
saegt_dds_test(MissionOverDdsEqualsInProcess 104 300 integration)
saegt_dds_test(MissionOverDdsEqualsInProcessNavigationA 105 900 integration slow)
saegt_dds_test(ProcessesBindOnlyLoopback 106 120 integration)
saegt_dds_test(LaunchStopsEverythingOnSigint 107 120 integration)
saegt_dds_test(LaunchRejectsABadScenarioBeforeStartingAnything 108 60 integration)
saegt_dds_test(RoverEscortOverDdsEqualsInProcess 109 400 integration)
saegt_dds_test(RoverHoldsWhenTheScoutIsKilledAndResumesWhenItRestarts 110 300 integration)
saegt_dds_test(ScoutKilledMidExplorationRejoinsWithTheSameDecisions 112 300 integration)
saegt_dds_test(RoverResumesWhenTheScoutReturns 111 120 integration)
saegt_dds_test(ForgedCertificatesChangeNothing 31 600 integration)
saegt_dds_test(RoverStopsSafelyOnAnInternalError 32 300 integration)
saegt_dds_test(ReceiversBoundWhatTheyBuffer 33 120 integration)
saegt_dds_test(GsRenderRefusesHugeAndForgedCertificates 34 120 integration)
