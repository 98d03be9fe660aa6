#pragma once
/// @file
/// The canonical little-endian byte string that the certificate CRCs are defined over
/// (safe_region_crc in codec.hpp, safe_region_delta_crc in region_delta.hpp), then one zlib call.
/// Internal to saegt_transport.

#include <zlib.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "saegt_msgs.h"

namespace saegt::transport {

/// Integers little-endian at their width, doubles as their IEEE-754 bits, strings and sequences
/// as a uint64 LE count then their elements. O(bytes) to build and to hash.
class CanonicalCrc {
 public:
  void u8(std::uint8_t v) { bytes_.push_back(v); }
  void u16(std::uint16_t v) { le(v, 2); }
  void u32(std::uint32_t v) { le(v, 4); }
  void u64(std::uint64_t v) { le(v, 8); }
  void f64(double v) {
    std::uint64_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    le(bits, 8);
  }
  void str(const std::string& s) {
    u64(s.size());
    bytes_.insert(bytes_.end(), s.begin(), s.end());
  }
  void u8s(const std::vector<std::uint8_t>& v) {
    u64(v.size());
    bytes_.insert(bytes_.end(), v.begin(), v.end());
  }
  void u16s(const std::vector<std::uint16_t>& v) {
    u64(v.size());
    for (std::uint16_t x : v) u16(x);
  }
  void u32s(const std::vector<std::uint32_t>& v) {
    u64(v.size());
    for (std::uint32_t x : v) u32(x);
  }
  /// The key and header fields every certificate CRC starts with: agent_id, header.mission_id,
  /// header.frame_id, header.seq, header.sim_time_ns (the two stamps are left out).
  void key_and_header(const std::string& agent_id, const msg::MsgHeader& h) {
    str(agent_id);
    str(h.mission_id());
    str(h.frame_id());
    u64(h.seq());
    u64(h.sim_time_ns());
  }
  void ring(const msg::Ring& r) {
    u64(r.points().size());
    for (const auto& p : r.points()) {
      f64(p.x());
      f64(p.y());
    }
  }
  std::uint32_t value() const {
    uLong crc = crc32(0L, Z_NULL, 0);
    // zlib takes uInt lengths: feed large strings in pieces.
    std::size_t at = 0;
    while (at < bytes_.size()) {
      const std::size_t n = std::min<std::size_t>(bytes_.size() - at, 1u << 30);
      crc = crc32(crc, bytes_.data() + at, static_cast<uInt>(n));
      at += n;
    }
    return static_cast<std::uint32_t>(crc);
  }

 private:
  void le(std::uint64_t v, int n) {
    for (int i = 0; i < n; ++i) bytes_.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  std::vector<std::uint8_t> bytes_;
};

}  // namespace saegt::transport
