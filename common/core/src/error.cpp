#include "saegt/core/error.hpp"

#include <cstdio>
#include <cstdlib>

namespace saegt::core {

ConfigError::ConfigError(const std::string& key, const std::string& value,
                         const std::string& expected)
    : std::runtime_error(key + ": got " + value + ", expected " + expected),
      key_(key),
      value_(value),
      expected_(expected) {}

ConfigError::ConfigError(const std::string& message) : std::runtime_error(message) {}

namespace internal {
void demand_failed(const char* condition, const char* file, int line) {
  std::fprintf(stderr, "SAEGT_DEMAND failed: %s at %s:%d\n", condition, file, line);
  std::fflush(stderr);
  std::abort();
}
}  // namespace internal

}  // namespace saegt::core
