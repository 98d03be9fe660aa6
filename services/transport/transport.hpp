#pragma once
/// @file
/// The project's only door to Fast DDS (2.9): participants built from the XML profiles in
/// `deploy/dds/`, typed writers and readers of the `saegt::msg` types (idl/saegt_msgs.idl) with
/// QoS named by role, and a wait set. No Fast DDS header leaks out of this interface: the heavy
/// headers are compiled once, in transport.cpp, which instantiates the templates for every message
/// type. Middleware threads only record discoveries; samples are taken by the application thread
/// (Reader::take after WaitSet::wait).

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "credentials.hpp"
#include "saegt_msgs.h"

/// Applies X(Name) to every saegt::msg topic type (the type supports, the raw readers and
/// writers, the explicit instantiations).
#define SAEGT_FOR_EACH_MSG(X)                                                              \
  X(AgentState)                                                                            \
  X(Measurement)                                                                           \
  X(VelocityCommand)                                                                       \
  X(SafeRegion)                                                                            \
  X(SafeRegionDelta)                                                                       \
  X(TraversabilityMap) X(Frontier) X(Subgoal) X(MissionGoal) X(RoverPlan) X(MissionStatus) \
      X(MissionEvent) X(ScoutHistory)

namespace saegt::transport {

/// The DDS domain id from `SAEGT_DDS_DOMAIN` (default 0).
/// @throws core::ConfigError "SAEGT_DDS_DOMAIN: got <v>, expected an integer in [0, 232]".
int domain_from_env();

/// The XML profile file: `SAEGT_DDS_PROFILE` when set, else `deploy/dds/loopback.xml` of the
/// source tree this binary was built from.
std::string default_profile_file();

/// Loads the Fast DDS XML profile file `file` (once per process and file: Fast DDS keeps what it
/// parsed) and checks that it holds every profile a participant needs: the participant profile
/// `participant_profile`, a data_writer and a data_reader profile for each role (certificate,
/// stream, event) and record_reader. Fast DDS's parser errors are not printed: the first
/// one, and the profile tag it was in, make the message.
/// @throws core::ConfigError "<key>: got '<file>' <what is wrong>, expected ...", `key` naming
/// where the file name came from.
/// Linear in the file's size.
void load_profile_file(const std::string& file,
                       const std::string& participant_profile = "saegt_participant",
                       const std::string& key = "SAEGT_DDS_PROFILE");

/// Forgets every profile Fast DDS loaded (for the fuzzer: each input starts from nothing). No
/// participant may exist.
void forget_profiles();

/// Monotonic clock of this host (CLOCK_MONOTONIC), ns: comparable between processes of one host.
std::uint64_t monotonic_ns();
/// Wall clock (CLOCK_REALTIME), ns since the Unix epoch.
std::uint64_t wall_ns();

/// Options of a participant.
struct ParticipantOptions {
  std::string name = "saegt";  ///< participant name seen in discovery (not secret: plaintext)
  std::string profile_file;    ///< XML profiles; empty: default_profile_file()
  std::string profile = "saegt_participant";  ///< participant profile in that file
  int domain = -1;                            ///< -1: domain_from_env()
  /// DDS Security (authentication PKI-DH, access control Access-Permissions, crypto AES-GCM-GMAC)
  /// with these credentials; none: the plain profile (third-party tools without credentials).
  /// The caller checks them first (security::verify) for one-line errors.
  std::optional<security::Credentials> security;

  /// Options with a participant name and everything else default.
  static ParticipantOptions named(std::string participant_name) {
    ParticipantOptions o;
    o.name = std::move(participant_name);
    return o;
  }
};

/// A topic seen in discovery.
struct TopicInfo {
  std::string topic;
  std::string type;
  bool operator<(const TopicInfo& o) const {
    return topic != o.topic ? topic < o.topic : type < o.type;
  }
};

/// A domain participant with one publisher and one subscriber.
class Participant {
 public:
  /// Loads the XML profiles (load_profile_file) and creates the participant.
  /// @throws core::ConfigError naming the file and the fault when Fast DDS refuses it.
  explicit Participant(const ParticipantOptions& options = {});
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  int domain() const;
  /// Whether this participant runs the DDS Security plugins.
  bool secure() const;
  /// This participant's GUID prefix as Fast DDS prints it ("xx.xx. ... .xx", 12 bytes). When
  /// secure, its first six bytes are security::guid_prefix_of(the identity certificate).
  std::string guid_prefix() const;
  /// Remote participants refused since the last call (authentication or join access control
  /// failed), one line each ("participant <guid> refused: not authenticated"). Reported by
  /// the services as SECURITY_DENIED events.
  std::vector<std::string> take_security_refusals();
  /// Topics of the remote writers discovered so far (and of this participant's own writers).
  std::vector<TopicInfo> discovered_topics() const;

  struct Impl;
  Impl& impl() { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

/// QoS of an endpoint, by role (profiles `<role>_writer` / `<role>_reader` in the XML).
enum class Role {
  kCertificate,  ///< RELIABLE, TRANSIENT_LOCAL, KEEP_LAST 1, liveliness lease 1 s
  kStream,       ///< RELIABLE, TRANSIENT_LOCAL, KEEP_LAST 8, liveliness lease 1 s
  kEvent,        ///< RELIABLE, TRANSIENT_LOCAL, KEEP_LAST 64
  /// Readers only (recorders, gateways): RELIABLE, TRANSIENT_LOCAL, KEEP_LAST 4096; matches
  /// every writer role.
  kRecord,
};

/// A typed data writer. T is one of the saegt::msg topic types.
template <typename T>
class Writer {
 public:
  /// @throws std::runtime_error when the topic or writer cannot be created; core::ConfigError
  ///         when a secure participant's permissions do not grant publishing on `topic`.
  Writer(Participant& participant, const std::string& topic, Role role);
  ~Writer();
  /// Publishes one sample; false when Fast DDS refused it.
  bool write(const T& sample);
  /// Matched remote readers.
  int matched() const;
  /// Blocks until every matched reliable reader acknowledged what was written, or `timeout`
  /// passed (false). For a last message before a process exits (a final zero command).
  bool wait_for_acknowledgments(std::chrono::milliseconds timeout);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// What a reader knows about its writers.
struct WriterStatus {
  int matched = 0;           ///< writers matched now
  int alive = 0;             ///< writers whose liveliness is asserted
  long not_alive_total = 0;  ///< liveliness losses seen since creation
};

/// Type-erased reader part, for WaitSet.
class ReaderBase {
 public:
  virtual ~ReaderBase() = default;
  virtual void* native_condition() = 0;  ///< the reader's StatusCondition (transport only)
};

/// A received sample with its local receive times.
template <typename T>
struct Sample {
  T data;
  std::uint64_t receive_wall_ns = 0;       ///< wall clock at take(), ns
  std::uint64_t receive_monotonic_ns = 0;  ///< CLOCK_MONOTONIC at take(), ns
};

/// A typed data reader.
template <typename T>
class Reader : public ReaderBase {
 public:
  /// @throws std::runtime_error when the topic or reader cannot be created; core::ConfigError
  ///         when a secure participant's permissions do not grant subscribing to `topic`.
  Reader(Participant& participant, const std::string& topic, Role role);
  ~Reader() override;
  /// Appends every valid sample available now to `out`; returns how many. Never blocks.
  std::size_t take(std::vector<Sample<T>>& out);
  WriterStatus writers() const;
  void* native_condition() override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Waits until one of the attached readers has data (or liveliness / matching changed).
class WaitSet {
 public:
  WaitSet();
  ~WaitSet();
  void attach(ReaderBase& reader);
  /// Blocks for at most `timeout`; true when something is ready.
  bool wait(std::chrono::nanoseconds timeout);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Serialized CDR size of a sample, bytes (what goes on the wire, encapsulation included).
template <typename T>
std::size_t serialized_size(const T& sample);

/// The CDR bytes of a sample exactly as Fast DDS puts them on the wire (the 4-byte encapsulation
/// header, e.g. 00 01 00 00 for little-endian CDR, then the XCDR1 body). O(sample size).
template <typename T>
std::string to_cdr(const T& sample);
/// Decodes wire bytes; false (and `sample` unspecified) when they do not decode as a T.
/// O(size). Never throws on bad bytes: a replayed or relayed buffer is untrusted input.
template <typename T>
bool from_cdr(const std::string& cdr, T& sample);

}  // namespace saegt::transport
