add_subdirectory(core)
add_subdirectory(gp)
add_subdirectory(explore)
