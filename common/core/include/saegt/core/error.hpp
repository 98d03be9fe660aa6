#pragma once
/// @file
/// The three error channels of the project (Drake style):
///  - `SAEGT_DEMAND(cond)`: a broken internal invariant. Always on (also in Release); prints the
///    condition and location to stderr and aborts. Never used for user input.
///  - `SAEGT_THROW_UNLESS(cond, message)`: bad arguments or configuration, only in constructors,
///    setup and loaders. Throws saegt::core::ConfigError whose message names the key, the value and
///    the allowed range.
///  - Expected outcomes (no frontier, no path, off map) are values (`std::optional`, status enums).

#include <stdexcept>
#include <string>

namespace saegt::core {

/// Thrown for invalid parameters or input. `what()` is one line: "<key>: got <value>, expected
/// <expectation>". The key is a dotted/indexed path such as `kernel.lengthscale` or
/// `measurements[3][2]`.
class ConfigError : public std::runtime_error {
 public:
  /// @param key      the parameter or JSON path at fault
  /// @param value    the offending value, already rendered as text
  /// @param expected what would have been accepted
  ConfigError(const std::string& key, const std::string& value, const std::string& expected);

  /// A free-form one-line message (used when the message does not fit the key/value form).
  explicit ConfigError(const std::string& message);

  /// The key (JSON path) at fault; empty for free-form messages.
  const std::string& key() const { return key_; }
  /// The same error for `key` (a loader naming the parameter by its path in its file); a
  /// free-form message is returned unchanged.
  ConfigError with_key(const std::string& key) const {
    return key_.empty() ? *this : ConfigError(key, value_, expected_);
  }

 private:
  std::string key_, value_, expected_;
};

namespace internal {
/// Prints "SAEGT_DEMAND failed: <cond> at <file>:<line>" and aborts. Never returns.
[[noreturn]] void demand_failed(const char* condition, const char* file, int line);
}  // namespace internal

}  // namespace saegt::core

/// Aborts with a message when an internal invariant does not hold (always on).
#define SAEGT_DEMAND(condition)                                               \
  do {                                                                        \
    if (!(condition)) {                                                       \
      ::saegt::core::internal::demand_failed(#condition, __FILE__, __LINE__); \
    }                                                                         \
  } while (false)

/// Throws saegt::core::ConfigError(key, value, expected) unless `condition` holds.
#define SAEGT_THROW_UNLESS(condition, key, value, expected)         \
  do {                                                              \
    if (!(condition)) {                                             \
      throw ::saegt::core::ConfigError((key), (value), (expected)); \
    }                                                               \
  } while (false)
