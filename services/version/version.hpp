#pragma once
/// @file
/// The version every executable prints for `--version`: the project's version from CMake's
/// `project(VERSION)`, plus `git describe` when built from a git checkout.

#include <string>

namespace saegt::version {

/// "0.1.0", or "0.1.0 (git 3b20494-dirty)" when built from git.
std::string text();

/// "<program> <text()>", the `--version` line.
std::string line(const std::string& program);

}  // namespace saegt::version
