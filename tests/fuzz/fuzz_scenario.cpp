// libFuzzer target: the scenario loader on arbitrary bytes. Every input either loads or is
// refused with core::ConfigError; nothing else may escape (no crash, no other exception).
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <fstream>
#include <string>

#include "saegt/core/error.hpp"
#include "scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = "/tmp/saegt_fuzz_scenario_" + std::to_string(::getpid()) + ".yaml";
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    (void)saegt::scenario::load_scenario(path);
  } catch (const saegt::core::ConfigError&) {
  }
  return 0;
}
