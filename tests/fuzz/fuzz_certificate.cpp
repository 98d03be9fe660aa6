// libFuzzer target: a certificate from raw CDR bytes, as a receiver gets it from the wire or a
// recording: Fast CDR decoding, the codec's decoder (bounded grid) and verification.
#include <cstddef>
#include <cstdint>
#include <string>

#include "codec.hpp"
#include "saegt/mission/certificate_acceptance.hpp"
#include "transport.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  saegt::msg::SafeRegion m;
  if (!saegt::transport::from_cdr(std::string(reinterpret_cast<const char*>(data), size), m)) {
    return 0;
  }
  std::string why;
  auto claim = saegt::transport::decode_safe_region(m, nullptr, why, 1 << 20);
  if (!claim) return 0;
  saegt::mission::AcceptanceParams self;
  self.mission_id = claim->mission_id;
  self.grid = claim->grid;
  (void)saegt::mission::verify_certificate(*claim, self, nullptr, nullptr);
  return 0;
}
