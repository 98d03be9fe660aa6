#pragma once
/// @file
/// Files written whole or not at all, and output directories, with the project's one-line
/// ConfigError naming the option that chose the path. Light on purpose (the standard library and
/// saegt_core only): the `saegt replay` front links it.

#include <string>

namespace saegt::record {

/// Creates directory `dir` (and its parents).
/// @throws core::ConfigError naming `key` when it cannot ("a directory that can be created").
void make_directory(const std::string& dir, const std::string& key);

/// Writes `text` to `path` through a temporary file in the same directory and a rename, so that
/// `path` is either untouched or complete.
/// @throws core::ConfigError naming `key` (the option that chose the path) when it cannot.
void write_file_atomically(const std::string& path, const std::string& text,
                           const std::string& key = "-o");

}  // namespace saegt::record
