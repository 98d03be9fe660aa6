# Writes OUT from IN with SAEGT_VERSION (the project's version) and SAEGT_GIT (git describe of
# SOURCE_DIR, or empty outside a git checkout). Runs at every build; configure_file leaves OUT
# untouched when nothing changed, so nothing recompiles.
set(SAEGT_GIT "")
find_package(Git QUIET)
if(GIT_FOUND AND EXISTS "${SOURCE_DIR}/.git")
  execute_process(COMMAND "${GIT_EXECUTABLE}" -C "${SOURCE_DIR}" describe --always --dirty
                  OUTPUT_VARIABLE SAEGT_GIT OUTPUT_STRIP_TRAILING_WHITESPACE
                  RESULT_VARIABLE git_status ERROR_QUIET)
  if(NOT git_status EQUAL 0)
    set(SAEGT_GIT "")
  endif()
endif()
configure_file("${IN}" "${OUT}" @ONLY)
