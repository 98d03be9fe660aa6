#pragma once
/// @file
/// Typed, path-aware reading of JSON values: every failure is a core::ConfigError naming the
/// JSON path (e.g. `kernel.lengthscale`, `measurements[3][2]`), the value and what was expected.

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

namespace saegt::cli {

/// Parses JSON text. Bare `NaN`, `Infinity` and `-Infinity` tokens (Python's json writes them)
/// are accepted and become values that the typed readers reject with their path.
/// @throws core::ConfigError "<source>: malformed JSON at byte N: <reason>".
nlohmann::json parse_json_text(const std::string& text, const std::string& source);

/// Renders a JSON value for an error message (shortened to 60 characters).
std::string describe(const nlohmann::json& value);

/// A view of one JSON value together with its path.
class JsonNode {
 public:
  JsonNode(const nlohmann::json& value, std::string path) : v_(&value), path_(std::move(path)) {}

  const nlohmann::json& value() const { return *v_; }
  const std::string& path() const { return path_; }

  /// Required member of an object. @throws when this is not an object or the key is missing.
  JsonNode at(const std::string& key) const;
  /// Optional member (nullopt when absent). @throws when this is not an object.
  std::optional<JsonNode> find(const std::string& key) const;
  /// Element i of an array. @pre is_array() and i < size().
  JsonNode operator[](std::size_t i) const;

  bool is_null() const { return v_->is_null(); }
  bool is_array() const { return v_->is_array(); }
  bool is_number() const;
  std::size_t size() const { return v_->size(); }

  /// @throws unless an object; also when `allowed` is non-empty and a key is not in it.
  void expect_object(std::initializer_list<const char*> allowed = {}) const;
  /// @throws unless an array (of exactly `n` elements when n >= 0).
  void expect_array(long n = -1) const;

  /// A finite number. @throws otherwise.
  double finite_number() const;
  /// An integer (an integral number such as 20 or 20.0). @throws otherwise.
  long long integer() const;
  /// A boolean. @throws otherwise.
  bool boolean() const;
  /// A string, one of `choices`. @throws otherwise.
  std::string choice(std::initializer_list<const char*> choices) const;

  /// @throws core::ConfigError(path, describe(value), expected).
  [[noreturn]] void fail(const std::string& expected) const;

 private:
  const nlohmann::json* v_;
  std::string path_;
};

}  // namespace saegt::cli
