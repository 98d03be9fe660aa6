// libFuzzer target: the MCAP reader on arbitrary bytes (what `saegt-gs info`, `play` and
// `saegt render --record` read). It must report, never crash, hang or allocate without bound.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "mcap.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    saegt::mcap::Reader r(std::string(reinterpret_cast<const char*>(data), size), "fuzz");
    std::size_t bytes = 0;
    r.read([&](const saegt::mcap::Channel& c, const saegt::mcap::Schema*,
               const saegt::mcap::Message& m) { bytes += c.topic.size() + m.data.size(); });
  } catch (const std::runtime_error&) {
    // Not an MCAP file: the one error the reader may throw.
  }
  return 0;
}
