#pragma once
/// @file
/// Samples as wire bytes: readers that hand out each sample's CDR (what a recorder stores and a
/// Foxglove client decodes) and writers that publish CDR bytes (what `saegt-gs play` replays),
/// for any saegt::msg type chosen by its DDS type name.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "transport.hpp"

namespace saegt::transport {

/// One received sample as wire bytes, with what the recorder and gateway need from its header.
struct RawSample {
  std::string cdr;                 ///< encapsulation header + XCDR1 body
  std::string agent_id;            ///< the sample's key
  std::uint64_t seq = 0;           ///< header.seq (per writer and topic, +1 per sample)
  std::uint64_t sim_time_ns = 0;   ///< header.sim_time_ns
  std::uint64_t stamp_utc_ns = 0;  ///< header.stamp_utc_ns: the writer's wall clock
  std::string mission_id;          ///< header.mission_id
  std::uint64_t receive_wall_ns = 0;
  std::uint64_t receive_monotonic_ns = 0;
};

/// A reader of one topic that yields wire bytes.
class RawReader {
 public:
  virtual ~RawReader() = default;
  /// Appends every sample available now; returns how many. Never blocks.
  virtual std::size_t take(std::vector<RawSample>& out) = 0;
  virtual ReaderBase& base() = 0;
  virtual const std::string& type_name() const = 0;
  virtual const std::string& topic() const = 0;
};

/// A writer of one topic that publishes wire bytes.
class RawWriter {
 public:
  virtual ~RawWriter() = default;
  /// Decodes `cdr` as the writer's type and publishes it; false when it does not decode or
  /// Fast DDS refuses it.
  virtual bool write(const std::string& cdr) = 0;
  virtual int matched() const = 0;
};

/// A byte reader of `topic` (type `type_name`) with QoS `role`; nullptr when the type is not a
/// saegt::msg type.
std::unique_ptr<RawReader> make_raw_reader(Participant& participant, const std::string& topic,
                                           const std::string& type_name, Role role = Role::kRecord);
/// A byte writer of `topic` with the QoS role its type has (role_for_type); nullptr when the
/// type is not a saegt::msg type.
/// @throws core::ConfigError when a secure participant may not publish on `topic`.
std::unique_ptr<RawWriter> make_raw_writer(Participant& participant, const std::string& topic,
                                           const std::string& type_name);

}  // namespace saegt::transport
