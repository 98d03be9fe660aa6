add_subdirectory(scenario)
add_subdirectory(render)
add_subdirectory(cli)
