# Real processes over Fast DDS on loopback. Every test has its own domain id and runs inside a
# fixture that cleans Fast DDS shared-memory leftovers (`fastdds shm clean`) before and after.
find_program(FASTDDS_TOOL fastdds REQUIRED)
# By capability: whole missions, certificates across the wire, faults.
add_executable(dds_integration_test dds_mission_test.cpp dds_certificate_test.cpp
               dds_fault_test.cpp dds_network_test.cpp dds_multihost_test.cpp dds_security_test.cpp
               install_test.cpp
               ground_station_test.cpp operations_test.cpp package_test.cpp)
target_compile_definitions(dds_integration_test PRIVATE SAEGT_CMAKE_COMMAND="${CMAKE_COMMAND}"
                           SAEGT_CPACK_COMMAND="${CMAKE_CPACK_COMMAND}"
                           SAEGT_BUILD_DIR="${CMAKE_BINARY_DIR}"
                           SAEGT_PROJECT_VERSION="${PROJECT_VERSION}"
                           SAEGT_NODE_MODULES="${SAEGT_JS_DIR}/node_modules")
target_link_libraries(dds_integration_test PRIVATE saegt_transport saegt_record saegt_recording saegt_scenario
                      saegt_test_support saegt_service_cli GTest::gtest GTest::gtest_main saegt_warnings)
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
    # A name that matches no test would run nothing and pass.
    FAIL_REGULAR_EXPRESSION "Running 0 tests from 0 test suites"
    ENVIRONMENT "SAEGT_DDS_DOMAIN=${domain};SAEGT_DDS_PROFILE=${PROJECT_SOURCE_DIR}/deploy/dds/loopback.xml;ROS_DISCOVERY_SERVER=;SKIP_DEFAULT_XML_FILE=1")
endfunction()
saegt_dds_test(LateJoinerGetsTheCurrentCertificate 35 120 integration)
saegt_dds_test(RoverRejectsMalformedCertificatesAndKeepsRunning 36 120 integration)
saegt_dds_test(RoverNoticesAKilledScoutWithinTheLivelinessLease 37 120 integration)
saegt_dds_test(MissionOverDdsEqualsInProcess 38 300 integration)
saegt_dds_test(MissionOverDdsEqualsInProcessNavigationA 39 900 integration slow)
saegt_dds_test(ProcessesBindOnlyLoopback 40 120 integration)
saegt_dds_test(LaunchStopsEverythingOnSigint 41 120 integration)
saegt_dds_test(LaunchRejectsABadScenarioBeforeStartingAnything 42 60 integration)
saegt_dds_test(RoverEscortOverDdsEqualsInProcess 43 400 integration)
saegt_dds_test(FleetOverDdsEqualsInProcess 81 300 integration)
saegt_dds_test(FleetOverThreeHostsWithADiscoveryServerEqualsInProcess 82 400 integration)
saegt_dds_test(SecureFleetOverThreeHostsEqualsInProcess 83 400 integration)
saegt_dds_test(CorridorYieldOverDdsEqualsInProcess 80 400 integration)
saegt_dds_test(RoverHoldsWhenTheScoutIsKilledAndResumesWhenItRestarts 44 300 integration)
saegt_dds_test(ScoutKilledMidExplorationRejoinsWithTheSameDecisions 45 300 integration)
saegt_dds_test(FleetScoutKilledMidMissionRejoinsAndTheFleetFinishesSafely 63 400 integration)
saegt_dds_test(RoverResumesWhenTheScoutReturns 46 120 integration)
saegt_dds_test(ForgedCertificatesChangeNothing 31 600 integration)
saegt_dds_test(RoverStopsSafelyOnAnInternalError 32 300 integration)
saegt_dds_test(ReceiversBoundWhatTheyBuffer 33 120 integration)
saegt_dds_test(GsRenderRefusesHugeAndForgedCertificates 34 120 integration)
# DDS Security (each on its own domain as well).
saegt_dds_test(SecureMissionShutsOutUnauthenticatedParticipants 47 180 integration)
saegt_dds_test(OnlyTheScoutsIdentityMayCertify 48 180 integration)
saegt_dds_test(BadCredentialsAreRefusedWithOneLine 49 180 integration)
saegt_dds_test(ParticipantsOfAnotherCaAreRefusedAtRuntime 50 180 integration)
saegt_dds_test(GroundStationIdentityReadsButCannotWrite 51 180 integration)
saegt_dds_test(SecureMissionEqualsInsecureMission 52 700 integration)
saegt_dds_test(SecureUdpTrafficCarriesNoPlaintext 53 300 integration)
saegt_dds_test(SecureIdentitiesSortGroundStationFirst 54 60 integration)
saegt_dds_test(SecureWriterOutlivesGroundStationsThatLeaveAtOnce 55 200 integration)
saegt_dds_test(InstalledTreeRunsAnywhere 56 180 integration)
# Foxglove's npm clients (tests/js, installed by the js_clients fixture). Domain 59 is the second
# domain of the play test.
saegt_dds_test(FoxgloveClientWatchesASecureMissionThatIsRecorded 57 300 integration)
saegt_dds_test(KilledRecorderFileReadsAndPlayReachesEchoOnAnotherDomain 58 300 integration)
saegt_dds_test(InProcessRecordingReadsWithMcapCoreAndRenders 60 300 integration)
saegt_dds_test(RecorderKeepsUpWithPaperNavigationB 61 600 integration slow)
saegt_dds_test(LaunchKilledWithSigkillTakesItsChildrenAlong 62 120 integration)
saegt_dds_test(ScoutFrozenForFiveSecondsRoverHoldsThenDrivesOn 64 300 integration)
saegt_dds_test(RoverKilledWhileDrivingRestartsFromItsPoseAndReachesTheGoal 65 300 integration)
saegt_dds_test(SimulatorKilledAgentsStopSafely 66 120 integration)
saegt_dds_test(WriterLivelinessNoticesAFrozenScoutBeforeTheParticipantLease 67 180 integration)
saegt_dds_test(AutomaticWriterLivelinessMissesAFrozenScout 68 180 integration)
# In a network namespace of the test's own, UDP only, nftables dropping 20 % of the datagrams.
saegt_dds_test(RoverEscortIsExactUnderTwentyPercentLoss 69 600 integration)
saegt_dds_test(PaperNavigationAIsExactUnderTwentyPercentLoss 70 1800 integration slow)
saegt_dds_test(SameSeedGivesTheSameMissionInProcessOverDdsAndUnderLoss 71 900 integration)
saegt_dds_test(HundredLaunchStopCyclesLeaveNoProcessBehind 72 1800 integration slow)
saegt_dds_test(RoverPartitionedFromTheScoutHoldsAndDrivesAgainAfterHealing 73 400 integration)
saegt_dds_test(SecureRoverPartitionedFromTheScoutHoldsAndDrivesAgainAfterHealing 74 400 integration)
saegt_dds_test(InsecureRoverEscortIsExactUnderTwentyPercentLoss 75 600 integration)
saegt_dds_test(InsecurePaperNavigationAIsExactUnderTwentyPercentLoss 76 1800 integration slow)
foreach(t FoxgloveClientWatchesASecureMissionThatIsRecorded
          KilledRecorderFileReadsAndPlayReachesEchoOnAnotherDomain
          InProcessRecordingReadsWithMcapCoreAndRenders)
  set_property(TEST dds.${t} APPEND PROPERTY FIXTURES_REQUIRED js_clients)
endforeach()

# The command line as a process (exit status, one-line errors, nothing half-written).
add_executable(cli_process_test cli_test.cpp)
target_link_libraries(cli_process_test PRIVATE saegt_test_support nlohmann_json::nlohmann_json
                      GTest::gtest GTest::gtest_main saegt_warnings)
target_compile_definitions(cli_process_test PRIVATE
                           SAEGT_TOOLS="${CMAKE_BINARY_DIR}/${SAEGT_TOOLS_DIR}/saegt")
add_dependencies(cli_process_test saegt)
gtest_discover_tests(cli_process_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS integration)

# The bad-input corpus (malformed scenarios and files): exit 2, one line, nothing written.
add_executable(bad_input_test bad_input_test.cpp)
target_link_libraries(bad_input_test PRIVATE saegt_test_support GTest::gtest GTest::gtest_main
                      saegt_warnings)
add_dependencies(bad_input_test saegt saegt-gs)
gtest_discover_tests(bad_input_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS integration)
saegt_dds_test(ServicesNotifySystemdAndLogToTheJournal 77 180 integration)
saegt_dds_test(EveryExecutableRefusesABadLogLevel 78 120 integration)
# Installs the Debian package into /usr and removes it (root; skipped where saegt is installed).
add_test(NAME package.DebInstallsRunsAndRemovesCleanly
         COMMAND dds_integration_test --gtest_filter=Package.DebInstallsRunsAndRemovesCleanly)
set_tests_properties(package.DebInstallsRunsAndRemovesCleanly PROPERTIES
  LABELS "integration;package" TIMEOUT 300 FIXTURES_REQUIRED dds_shm
  FAIL_REGULAR_EXPRESSION "Running 0 tests from 0 test suites"
  ENVIRONMENT "SAEGT_DDS_DOMAIN=79;ROS_DISCOVERY_SERVER=;SKIP_DEFAULT_XML_FILE=1")
add_test(NAME cli.CompletionOffersEveryOptionTheHelpLists
         COMMAND dds_integration_test --gtest_filter=Completion.OffersEveryOptionTheHelpLists)
set_tests_properties(cli.CompletionOffersEveryOptionTheHelpLists PROPERTIES
  LABELS integration TIMEOUT 120
  FAIL_REGULAR_EXPRESSION "Running 0 tests from 0 test suites")
