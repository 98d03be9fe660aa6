#pragma once
/// @file
/// Mission recordings as MCAP files: every saegt topic as raw CDR with its `omgidl` schema (the
/// project's IDL), chunked, zstd-compressed and indexed, with a `saegt.mission` metadata record
/// (mission id, scenario text, seed, version) and, at the end, `saegt.recording` (counts and
/// gaps per topic). `saegt-gs record`, `saegt mission --record` and `saegt launch --record` write
/// them; `saegt-gs info` and `play` and `saegt render --record` read them.
///
/// Gaps: most writers number their samples on a topic 1, 2, ... (`header.seq`), so a sample whose
/// seq is more than one past the previous one of its topic and agent means samples were lost
/// (seq_counts_samples() names the exceptions).
/// The MCAP `sequence` of a message is the low 32 bits of its header.seq.

#include <cstdint>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "mcap.hpp"
#include "raw.hpp"

namespace saegt::recording {

/// What a recording says about its mission (the `saegt.mission` metadata record).
struct MissionInfo {
  std::string mission_id;  ///< empty: taken from the first sample's header
  std::string scenario_text;
  std::string seed;
  std::string source;  ///< "dds domain 7" or "in-process"
};

/// Per topic: what was recorded and what is missing.
struct TopicStats {
  std::string type;
  std::uint64_t count = 0;
  std::uint64_t first_seq = 0, last_seq = 0;
  std::uint64_t gaps = 0;                             ///< places where seq jumped by more than one
  std::uint64_t missing = 0;                          ///< samples those jumps skipped
  std::uint64_t first_time_ns = 0, last_time_ns = 0;  ///< log times
  std::uint64_t bytes = 0;                            ///< CDR payload bytes
  bool seq_counts_samples = true;                     ///< see seq_counts_samples()
};

/// Whether header.seq of `type_name` goes up by exactly one per sample of a writer, so that a
/// jump is a lost sample. Not for Measurement (seq = the tick, only ticks with readings),
/// TraversabilityMap (seq = the time step, several tiles or none per step), ScoutHistory, and the
/// certificates: a keyframe (SafeRegion) and a delta (SafeRegionDelta) share one seq, so the two
/// topics of a scout are counted together (certificate_topic), from the first delta recorded on,
/// and their gaps are given on the keyframe topic.
bool seq_counts_samples(const std::string& type_name);
/// SafeRegion or SafeRegionDelta.
bool is_certificate_type(const std::string& type_name);
/// The keyframe topic of a certificate topic ("saegt/a/safe_region_delta" ->
/// "saegt/a/safe_region").
std::string certificate_topic(const std::string& topic);

/// The seqs of one scout's certificates in a recording, keyframes and deltas apart.
struct CertificateSeqs {
  std::set<std::uint64_t> keyframes, deltas;
};

/// Writes one recording. Not thread-safe.
class Recorder {
 public:
  /// Creates `path` and writes the header; the mission metadata follows at once when
  /// `info.mission_id` is set, else just before the first sample (whose header names it).
  /// @throws std::runtime_error naming the path when it cannot.
  Recorder(const std::string& path, const MissionInfo& info,
           const mcap::WriterOptions& options = {});
  /// Appends one sample of `topic` (type `type_name`), logged at `log_time_ns` (wall clock).
  /// Returns the number of samples this one shows missing before it (0 normally).
  std::uint64_t add(const std::string& topic, const std::string& type_name,
                    const transport::RawSample& sample, std::uint64_t log_time_ns);
  /// Makes everything added so far readable after a crash (closes the open chunk).
  void flush() { writer_.flush(); }
  /// Writes the `saegt.recording` metadata and the summary. Idempotent.
  void finish();
  const std::map<std::string, TopicStats>& topics() const { return topics_; }
  std::uint64_t messages() const { return writer_.message_count(); }

 private:
  mcap::Writer writer_;
  void write_mission();
  MissionInfo info_;
  bool finished_ = false, mission_written_ = false;
  std::map<std::string, std::uint16_t> schema_of_type_, channel_of_topic_;
  std::map<std::string, TopicStats> topics_;
  std::map<std::pair<std::string, std::string>, std::uint64_t> last_seq_;  // (topic, agent)
  std::map<std::string, CertificateSeqs> certificate_seqs_;                // by keyframe topic
};

/// What `saegt-gs info` prints and tests check: the file read from the start.
struct FileInfo {
  mcap::ReadReport report;
  std::map<std::string, TopicStats> topics;
  std::map<std::string, std::map<std::string, std::string>> metadata;  ///< by record name
  std::uint64_t start_ns = 0, end_ns = 0;
  std::uint64_t file_bytes = 0, payload_bytes = 0;
};
/// Reads `path` (gaps recomputed from the messages themselves).
/// @throws std::runtime_error when it is not an MCAP file.
FileInfo inspect(const std::string& path);
/// Human-readable text of `info` (topics, types, counts, seq ranges, gaps, duration).
std::string describe(const FileInfo& info);

/// One message of a recording, in file order.
struct Entry {
  std::string topic, type;
  std::uint64_t log_time_ns = 0;
  std::string cdr;
};
/// Every message of `path` up to the first damaged record (`report` says where reading stopped).
std::vector<Entry> read_entries(const std::string& path, mcap::ReadReport* report = nullptr);

}  // namespace saegt::recording
