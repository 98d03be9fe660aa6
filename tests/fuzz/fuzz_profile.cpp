// libFuzzer target: the DDS profile path on arbitrary bytes, as a participant takes its
// SAEGT_DDS_PROFILE file: tinyxml2's check, Fast DDS's XML parser and the project's checks of
// what it parsed (transport::load_profile_file). Every input either loads or is refused with
// core::ConfigError; nothing else may escape. Fast DDS forgets each input's profiles before the
// next one.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <string>

#include "saegt/core/error.hpp"
#include "transport.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  ::setenv("SKIP_DEFAULT_XML_FILE", "1", 1);  // only the input's profiles
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = "/tmp/saegt_fuzz_profile_" + std::to_string(::getpid()) + ".xml";
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    saegt::transport::load_profile_file(path);
  } catch (const saegt::core::ConfigError&) {
  }
  saegt::transport::forget_profiles();
  return 0;
}
