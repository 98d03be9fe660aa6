#include "version.hpp"

#include "saegt_version_info.hpp"

namespace saegt::version {

std::string text() {
  const std::string git = SAEGT_GIT_DESCRIBE;
  return git.empty() ? std::string(SAEGT_VERSION_STRING)
                     : std::string(SAEGT_VERSION_STRING) + " (git " + git + ")";
}

std::string line(const std::string& program) {
  return program + " " + text();
}

}  // namespace saegt::version
