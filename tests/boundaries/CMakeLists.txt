# The dependency rules are the build's: a module that includes a header of a module outside its
# arrows does not compile. Each case is a target outside `all`, built by its test: the forbidden
# ones must fail with the header not found (gcc's or clang's words), the allowed control must build.
function(saegt_boundary_case name source links)
  add_library(${name} OBJECT EXCLUDE_FROM_ALL ${source})
  target_link_libraries(${name} PRIVATE ${links})
endfunction()

saegt_boundary_case(boundary_gp_includes_mission gp_includes_mission.cpp saegt_gp)
saegt_boundary_case(boundary_sim_includes_safety sim_includes_safety.cpp saegt_sim)
saegt_boundary_case(boundary_mission_includes_gp mission_includes_gp.cpp saegt_mission)

add_test(NAME boundaries.GpCannotIncludeMission
         COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target boundary_gp_includes_mission)
set_tests_properties(boundaries.GpCannotIncludeMission PROPERTIES LABELS unit
                     RESOURCE_LOCK saegt_build_tree
                     PASS_REGULAR_EXPRESSION "saegt/mission/scout_mission.hpp(: No such file|. file not found)")
add_test(NAME boundaries.SimCannotIncludeTheAlgorithm
         COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target boundary_sim_includes_safety)
set_tests_properties(boundaries.SimCannotIncludeTheAlgorithm PROPERTIES LABELS unit
                     RESOURCE_LOCK saegt_build_tree
                     PASS_REGULAR_EXPRESSION "saegt/safety/safe_set.hpp(: No such file|. file not found)")
# The positive control: the same mechanism lets an allowed arrow build.
add_test(NAME boundaries.MissionMayIncludeGp
         COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target boundary_mission_includes_gp)
set_tests_properties(boundaries.MissionMayIncludeGp PROPERTIES LABELS unit
                     RESOURCE_LOCK saegt_build_tree)
