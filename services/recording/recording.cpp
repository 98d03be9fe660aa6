// MCAP mission recordings (see recording.hpp).
#include "recording.hpp"

#include <algorithm>
#include <iomanip>
#include <set>
#include <sstream>

#include "idl_text.hpp"
#include "version.hpp"

namespace saegt::recording {

namespace {

void count(TopicStats& t, std::uint64_t seq, std::uint64_t previous, bool first,
           std::uint64_t log_time, std::size_t bytes, std::uint64_t& missing) {
  missing = 0;
  if (!first && t.seq_counts_samples && seq > previous + 1) {
    ++t.gaps;
    missing = seq - previous - 1;
    t.missing += missing;
  }
  if (t.count == 0) {
    t.first_seq = t.last_seq = seq;
    t.first_time_ns = t.last_time_ns = log_time;
  }
  t.first_seq = std::min(t.first_seq, seq);
  t.last_seq = std::max(t.last_seq, seq);
  t.first_time_ns = std::min(t.first_time_ns, log_time);
  t.last_time_ns = std::max(t.last_time_ns, log_time);
  t.bytes += bytes;
  ++t.count;
}

}  // namespace

bool seq_counts_samples(const std::string& type_name) {
  return type_name != "saegt::msg::Measurement" && type_name != "saegt::msg::TraversabilityMap" &&
         type_name != "saegt::msg::ScoutHistory" && !is_certificate_type(type_name);
}

bool is_certificate_type(const std::string& type_name) {
  return type_name == "saegt::msg::SafeRegion" || type_name == "saegt::msg::SafeRegionDelta";
}

std::string certificate_topic(const std::string& topic) {
  static const std::string delta = "_delta";
  if (topic.size() > delta.size() &&
      topic.compare(topic.size() - delta.size(), delta.size(), delta) == 0) {
    return topic.substr(0, topic.size() - delta.size());
  }
  return topic;
}

namespace {

// The gaps of each scout's certificate sequence (keyframes and deltas together), added to its
// keyframe topic's stats. The sequence starts at the first delta recorded, as a topic's starts at
// its first sample: a keyframe recorded before it may be one a late-matching recorder got from
// the writer's history, from long before (and the deltas between the two were never offered).
void add_certificate_gaps(std::map<std::string, TopicStats>& topics,
                          const std::map<std::string, CertificateSeqs>& seqs) {
  for (const auto& [topic, c] : seqs) {
    const std::uint64_t start = c.deltas.empty() ? 0 : *c.deltas.begin();
    std::set<std::uint64_t> all(c.deltas);
    for (std::uint64_t k : c.keyframes) {
      if (k >= start) all.insert(k);
    }
    std::uint64_t gaps = 0, missing = 0, previous = 0;
    bool first = true;
    for (std::uint64_t seq : all) {
      if (!first && seq > previous + 1) {
        ++gaps;
        missing += seq - previous - 1;
      }
      previous = seq;
      first = false;
    }
    TopicStats& t = topics[topic];  // the keyframe topic carries the pair's gaps
    t.gaps += gaps;
    t.missing += missing;
  }
}

}  // namespace

Recorder::Recorder(const std::string& path, const MissionInfo& info,
                   const mcap::WriterOptions& options)
    : writer_(path,
              [&] {
                mcap::WriterOptions o = options;
                o.library = version::line("saegt");
                return o;
              }()),
      info_(info) {
  if (!info_.mission_id.empty()) write_mission();
}

void Recorder::write_mission() {
  if (info_.seed.empty()) {
    // Mission ids are "<scenario>/seed=<n>".
    const auto at = info_.mission_id.rfind("seed=");
    if (at != std::string::npos) info_.seed = info_.mission_id.substr(at + 5);
  }
  writer_.add_metadata({"saegt.mission",
                        {{"mission_id", info_.mission_id},
                         {"scenario", info_.scenario_text},
                         {"seed", info_.seed},
                         {"source", info_.source},
                         {"version", version::line("saegt")}}});
  mission_written_ = true;
}

std::uint64_t Recorder::add(const std::string& topic, const std::string& type_name,
                            const transport::RawSample& sample, std::uint64_t log_time_ns) {
  if (!mission_written_) {
    info_.mission_id = sample.mission_id;
    write_mission();
  }
  auto ch = channel_of_topic_.find(topic);
  if (ch == channel_of_topic_.end()) {
    auto sc = schema_of_type_.find(type_name);
    if (sc == schema_of_type_.end()) {
      sc = schema_of_type_
               .emplace(type_name, writer_.add_schema(type_name, "omgidl", msg::idl_text()))
               .first;
    }
    ch = channel_of_topic_.emplace(topic, writer_.add_channel(sc->second, topic, "cdr")).first;
  }
  mcap::Message m;
  m.channel_id = ch->second;
  m.sequence = static_cast<std::uint32_t>(sample.seq);
  m.log_time = log_time_ns;
  m.publish_time = sample.stamp_utc_ns != 0 ? sample.stamp_utc_ns : log_time_ns;
  m.data = sample.cdr;
  writer_.write(m);
  TopicStats& t = topics_[topic];
  t.type = type_name;
  t.seq_counts_samples = seq_counts_samples(type_name);
  auto& last = last_seq_[{topic, sample.agent_id}];
  std::uint64_t missing = 0;
  count(t, sample.seq, last, last == 0, log_time_ns, sample.cdr.size(), missing);
  last = std::max(last, sample.seq);
  if (is_certificate_type(type_name)) {
    // Keyframes and deltas share one seq: a jump is counted at finish(), over both topics.
    auto& c = certificate_seqs_[certificate_topic(topic)];
    (type_name == "saegt::msg::SafeRegion" ? c.keyframes : c.deltas).insert(sample.seq);
  }
  return missing;
}

void Recorder::finish() {
  if (finished_) return;
  finished_ = true;
  if (!mission_written_) write_mission();
  add_certificate_gaps(topics_, certificate_seqs_);
  std::map<std::string, std::string> entries;
  std::uint64_t gaps = 0, missing = 0;
  for (const auto& [topic, t] : topics_) {
    entries["count:" + topic] = std::to_string(t.count);
    entries["missing:" + topic] = std::to_string(t.missing);
    gaps += t.gaps;
    missing += t.missing;
  }
  entries["gaps"] = std::to_string(gaps);
  entries["missing"] = std::to_string(missing);
  entries["messages"] = std::to_string(writer_.message_count());
  writer_.add_metadata({"saegt.recording", entries});
  writer_.close();
}

FileInfo inspect(const std::string& path) {
  FileInfo info;
  mcap::Reader reader(path);
  std::map<std::pair<std::string, std::string>, std::uint64_t> last;
  std::map<std::string, CertificateSeqs> certificate_seqs;
  info.report =
      reader.read([&](const mcap::Channel& c, const mcap::Schema* s, const mcap::Message& m) {
        TopicStats& t = info.topics[c.topic];
        if (s) t.type = s->name;
        t.seq_counts_samples = seq_counts_samples(t.type);
        const std::uint64_t seq = m.sequence;  // header.seq (low 32 bits)
        auto& prev = last[{c.topic, std::string()}];
        std::uint64_t missing = 0;
        count(t, seq, prev, prev == 0, m.log_time, m.data.size(), missing);
        prev = std::max(prev, seq);
        if (is_certificate_type(t.type)) {
          auto& cs = certificate_seqs[certificate_topic(c.topic)];
          (t.type == "saegt::msg::SafeRegion" ? cs.keyframes : cs.deltas).insert(seq);
        }
        info.payload_bytes += m.data.size();
        if (info.start_ns == 0 || m.log_time < info.start_ns) info.start_ns = m.log_time;
        info.end_ns = std::max(info.end_ns, m.log_time);
      });
  add_certificate_gaps(info.topics, certificate_seqs);
  for (const auto& md : reader.metadata()) info.metadata[md.name] = md.entries;
  info.file_bytes = reader.file_size();
  return info;
}

std::string describe(const FileInfo& info) {
  std::ostringstream o;
  std::uint64_t messages = 0, gaps = 0, missing = 0;
  for (const auto& [topic, t] : info.topics) {
    messages += t.count;
    gaps += t.gaps;
    missing += t.missing;
  }
  const auto mission = info.metadata.find("saegt.mission");
  auto field = [&](const char* key) {
    if (mission == info.metadata.end()) return std::string("?");
    const auto it = mission->second.find(key);
    return it == mission->second.end() || it->second.empty() ? std::string("?") : it->second;
  };
  o << "mission:   " << field("mission_id") << "  (seed " << field("seed") << ", "
    << field("source") << ")\n";
  o << "recorded:  " << field("version") << "\n";
  o << std::fixed << std::setprecision(3);
  o << "duration:  "
    << (info.end_ns > info.start_ns ? static_cast<double>(info.end_ns - info.start_ns) * 1e-9 : 0.0)
    << " s\n";
  o << "messages:  " << messages << " on " << info.topics.size() << " topics, " << gaps << " gaps ("
    << missing << " samples missing)\n";
  o << std::setprecision(2);
  o << "size:      " << info.file_bytes << " bytes for " << info.payload_bytes
    << " bytes of CDR payload ("
    << (info.payload_bytes
            ? static_cast<double>(info.file_bytes) / static_cast<double>(info.payload_bytes)
            : 0.0)
    << "x)\n";
  o << "file:      "
    << (info.report.complete ? std::string("complete (summary and CRCs verified)")
                             : "incomplete: " + info.report.stopped_because)
    << "\n";
  std::size_t width = 5;
  for (const auto& [topic, t] : info.topics) width = std::max(width, topic.size());
  o << "\n"
    << std::left << std::setw(static_cast<int>(width)) << "topic"
    << "  " << std::setw(30) << "type" << std::right << std::setw(8) << "count" << std::setw(16)
    << "seq" << std::setw(7) << "gaps" << std::setw(14) << "bytes"
    << "\n";
  for (const auto& [topic, t] : info.topics) {
    o << std::left << std::setw(static_cast<int>(width)) << topic << "  " << std::setw(30) << t.type
      << std::right << std::setw(8) << t.count << std::setw(16)
      << (std::to_string(t.first_seq) + "-" + std::to_string(t.last_seq)) << std::setw(7) << t.gaps
      << std::setw(14) << t.bytes << "\n";
  }
  return o.str();
}

std::vector<Entry> read_entries(const std::string& path, mcap::ReadReport* report) {
  mcap::Reader reader(path);
  std::vector<Entry> out;
  const mcap::ReadReport r =
      reader.read([&](const mcap::Channel& c, const mcap::Schema* s, const mcap::Message& m) {
        out.push_back({c.topic, s ? s->name : std::string(), m.log_time, m.data});
      });
  if (report) *report = r;
  return out;
}

}  // namespace saegt::recording
