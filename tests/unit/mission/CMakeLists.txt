saegt_unit_test(mission_test scout_mission_test.cpp certificate_acceptance_test.cpp
                scout_agent_test.cpp agent_link_test.cpp)
saegt_unit_test(rover_mission_test rover_mission_test.cpp)
target_link_libraries(rover_mission_test PRIVATE saegt_planning)
