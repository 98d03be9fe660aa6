#pragma once
/// @file
/// Where the installed data of SAEGT lives, found at run time relative to the executable, so
/// that an installed tree (or a package) can be moved: no source or build path is compiled in.
///
/// Layout under the data directory (the same in an install prefix, `PREFIX/share/saegt`, and in
/// a build tree, `BUILD/share/saegt`, which CMake makes as links into the source tree):
///
///     dds/loopback.xml, dds/multihost.xml    Fast DDS profiles
///     scenarios/*.yaml                       the shipped scenarios
///     examples/*.json                        replay examples

#include <string>

namespace saegt::paths {

/// The data directory: `SAEGT_DATA_DIR` when set and not empty, otherwise the directory of the
/// running executable joined with SAEGT_BIN_TO_DATA (`../share/saegt` for the GNU layout).
/// Not checked for existence: callers name the file they miss.
std::string data_dir();

/// data_dir() / `relative`.
std::string data_file(const std::string& relative);

/// The directory of the saegt executables: the running executable's (from /proc/self/exe), or,
/// for the full `saegt` tool set in SAEGT_TOOLS_DIR (`libexec/saegt`, in a prefix or a build
/// tree), the bin directory beside it.
std::string executable_dir();

/// The full `saegt` tool set, `libexec/saegt/saegt` beside executable_dir(), to which the light
/// `saegt` hands every command but replay.
std::string tools_executable();

}  // namespace saegt::paths
