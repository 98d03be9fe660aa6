# SAEGT rover-scout mission service. GPL-3.0-or-later.
cmake_minimum_required(VERSION 3.22)
project(saegt VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# No fused multiply-adds anywhere: the baseline x86-64 has none, and the AVX2 clones of the hot
# loops (saegt/core/target_clones.hpp) must compute the same bits, so that every machine certifies
# the same cells from the same measurements.
add_compile_options(-ffp-contract=off)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

# BUILD_TESTING (CTest's option, ON by default) builds the GoogleTest suite.
include(CTest)
option(SAEGT_BUILD_BENCHMARKS "Build the Google Benchmark executables" ON)
# Off for users (a newer compiler's new warnings must not break their build); on in CI
# (deploy/test.sh) and in the presets.
option(SAEGT_WERROR "Treat warnings in project code as errors" OFF)

# Warnings for the project's own targets only (third-party headers are system includes).
add_library(saegt_warnings INTERFACE)
target_compile_options(saegt_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                       -Wnon-virtual-dtor -Wconversion -Wno-sign-conversion)
if(SAEGT_WERROR)
  target_compile_options(saegt_warnings INTERFACE -Werror)
endif()

# Install layout (GNU): executables in bin/, data in share/saegt/, docs in share/doc/saegt/. The
# executables find the data relative to themselves (services/paths), so an installed tree can be
# moved; the build tree mirrors the layout with links into the source tree.
include(GNUInstallDirs)
set(SAEGT_DATA_INSTALL_DIR ${CMAKE_INSTALL_DATADIR}/saegt)
file(RELATIVE_PATH SAEGT_BIN_TO_DATA /prefix/${CMAKE_INSTALL_BINDIR}
     /prefix/${SAEGT_DATA_INSTALL_DIR})
# The full `saegt` tool set lives in libexec/saegt (the `saegt` in bin runs replay and hands it
# everything else: services/cli/replay_command.hpp), in a prefix and in the build tree alike.
set(SAEGT_TOOLS_DIR ${CMAKE_INSTALL_LIBEXECDIR}/saegt)
file(RELATIVE_PATH SAEGT_TOOLS_TO_BIN /prefix/${SAEGT_TOOLS_DIR} /prefix/${CMAKE_INSTALL_BINDIR})
file(RELATIVE_PATH SAEGT_BIN_TO_TOOLS /prefix/${CMAKE_INSTALL_BINDIR} /prefix/${SAEGT_TOOLS_DIR})
set(SAEGT_BUILD_DATA_DIR ${CMAKE_BINARY_DIR}/${SAEGT_DATA_INSTALL_DIR})
file(MAKE_DIRECTORY ${SAEGT_BUILD_DATA_DIR})
foreach(pair "dds=deploy/dds" "scenarios=config/scenarios" "examples=config/examples")
  string(REPLACE "=" ";" pair_list ${pair})
  list(GET pair_list 0 link_name)
  list(GET pair_list 1 source_dir)
  file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${source_dir} ${SAEGT_BUILD_DATA_DIR}/${link_name}
       SYMBOLIC)
endforeach()

# Source file names in messages (__FILE__) without the checkout's path: nothing in a binary points
# back to where it was built.
add_compile_options(-ffile-prefix-map=${PROJECT_SOURCE_DIR}/=)

# libFuzzer targets under ASan and UBSan (clang): every project file is instrumented for coverage.
option(SAEGT_FUZZ "Build the libFuzzer targets (tests/fuzz; needs clang)" OFF)
if(SAEGT_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SAEGT_FUZZ: got compiler ${CMAKE_CXX_COMPILER_ID}, expected Clang "
                        "(cmake --preset fuzz)")
  endif()
  # No vptr check: CGAL's arrangement DCEL downcasts face objects that are of its base type
  # (In_place_list), which UBSan reports on every Boolean operation (third-party code).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize=vptr
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)

add_subdirectory(common)
add_subdirectory(sim)
add_subdirectory(idl)
add_subdirectory(services)

install(DIRECTORY deploy/dds/ DESTINATION ${SAEGT_DATA_INSTALL_DIR}/dds)
install(DIRECTORY config/scenarios/ DESTINATION ${SAEGT_DATA_INSTALL_DIR}/scenarios)
install(DIRECTORY config/examples/ DESTINATION ${SAEGT_DATA_INSTALL_DIR}/examples)
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR}/docs)
install(FILES README.md LICENSE DESTINATION ${CMAKE_INSTALL_DOCDIR})
# systemd units, sysusers.d and tmpfiles.d entries and /etc/saegt/{saegt.env,scenario.yaml}, with
# the paths of the prefix installed to (known only at install time: cpack installs to /usr).
install(CODE "
  set(SAEGT_SYSTEMD_SOURCE \"${PROJECT_SOURCE_DIR}/deploy/systemd\")
  set(SAEGT_DEFAULT_SCENARIO \"${PROJECT_SOURCE_DIR}/config/scenarios/default.yaml\")
  set(SAEGT_STAGE \"${CMAKE_BINARY_DIR}/install-system\")
  set(SAEGT_REL_BINDIR \"${CMAKE_INSTALL_BINDIR}\")
  set(SAEGT_REL_DATADIR \"${SAEGT_DATA_INSTALL_DIR}\")
  set(SAEGT_REL_DOCDIR \"${CMAKE_INSTALL_DOCDIR}\")
  include(\"${PROJECT_SOURCE_DIR}/cmake/saegt_install_system.cmake\")
")
# Man pages: help2man from each executable's --help and --version (so they cannot drift from the
# options) plus the sections in deploy/man/<name>.h2m (commands, examples, exit status,
# environment, files).
find_program(SAEGT_HELP2MAN help2man REQUIRED)
set(saegt_man_pages)
foreach(exe saegt saegt-sim saegt-scout saegt-rover saegt-gs)
  set(page ${CMAKE_BINARY_DIR}/man/man1/${exe}.1)
  add_custom_command(
    OUTPUT ${page}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/man/man1
    COMMAND ${SAEGT_HELP2MAN} --no-info --no-discard-stderr
            --include=${PROJECT_SOURCE_DIR}/deploy/man/${exe}.h2m --output=${page} $<TARGET_FILE:${exe}>
    DEPENDS ${exe} ${PROJECT_SOURCE_DIR}/deploy/man/${exe}.h2m
    COMMENT "man page ${exe}(1)" VERBATIM)
  list(APPEND saegt_man_pages ${page})
endforeach()
add_custom_target(saegt_man ALL DEPENDS ${saegt_man_pages})
install(FILES ${saegt_man_pages} DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
install(FILES deploy/completion/saegt deploy/completion/saegt-gs
        DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions)

include(cmake/saegt_package.cmake)

if(BUILD_TESTING OR SAEGT_BUILD_BENCHMARKS)
  add_subdirectory(tests)
endif()
if(SAEGT_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
