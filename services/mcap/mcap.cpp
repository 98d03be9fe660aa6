// MCAP writer and reader (see mcap.hpp).
#include "mcap.hpp"

#include <zlib.h>
#include <zstd.h>

#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace saegt::mcap {

namespace {

enum Op : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

const char* op_name(std::uint8_t op) {
  switch (op) {
    case kHeader:
      return "Header";
    case kFooter:
      return "Footer";
    case kSchema:
      return "Schema";
    case kChannel:
      return "Channel";
    case kMessage:
      return "Message";
    case kChunk:
      return "Chunk";
    case kMessageIndex:
      return "MessageIndex";
    case kChunkIndex:
      return "ChunkIndex";
    case kStatistics:
      return "Statistics";
    case kMetadata:
      return "Metadata";
    case kMetadataIndex:
      return "MetadataIndex";
    case kSummaryOffset:
      return "SummaryOffset";
    case kDataEnd:
      return "DataEnd";
    default:
      return "unknown";
  }
}

std::uint32_t crc(const std::string& s, std::uint32_t seed = 0) {
  return static_cast<std::uint32_t>(
      crc32(seed, reinterpret_cast<const Bytef*>(s.data()), static_cast<uInt>(s.size())));
}

// Little-endian record content.
struct Out {
  std::string b;
  void u8(std::uint8_t v) { b.push_back(static_cast<char>(v)); }
  template <typename T>
  void le(T v) {
    for (std::size_t i = 0; i < sizeof(T); ++i)
      b.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
  }
  void u16(std::uint16_t v) { le(v); }
  void u32(std::uint32_t v) { le(v); }
  void u64(std::uint64_t v) { le(v); }
  void str(const std::string& s) {
    u32(static_cast<std::uint32_t>(s.size()));
    b += s;
  }
  void map(const std::map<std::string, std::string>& m) {
    Out inner;
    for (const auto& [k, v] : m) {
      inner.str(k);
      inner.str(v);
    }
    str(inner.b);
  }
};

std::string record(std::uint8_t op, const std::string& content) {
  Out o;
  o.u8(op);
  o.u64(content.size());
  o.b += content;
  return o.b;
}

std::string schema_record(const Schema& s) {
  Out o;
  o.u16(s.id);
  o.str(s.name);
  o.str(s.encoding);
  o.str(s.data);
  return record(kSchema, o.b);
}

std::string channel_record(const Channel& c) {
  Out o;
  o.u16(c.id);
  o.u16(c.schema_id);
  o.str(c.topic);
  o.str(c.message_encoding);
  o.map(c.metadata);
  return record(kChannel, o.b);
}

// A bounds-checked cursor over record content.
struct Malformed : std::runtime_error {
  using std::runtime_error::runtime_error;
};
struct In {
  const std::string& s;
  std::size_t at, end;
  void need(std::size_t n) const {
    if (n > end - at) throw Malformed("field runs past the end of its record");
  }
  template <typename T>
  T le() {
    need(sizeof(T));
    T v = 0;
    for (std::size_t i = 0; i < sizeof(T); ++i) {
      v |= static_cast<T>(static_cast<T>(static_cast<unsigned char>(s[at + i])) << (8 * i));
    }
    at += sizeof(T);
    return v;
  }
  std::uint8_t u8() { return le<std::uint8_t>(); }
  std::uint16_t u16() { return le<std::uint16_t>(); }
  std::uint32_t u32() { return le<std::uint32_t>(); }
  std::uint64_t u64() { return le<std::uint64_t>(); }
  std::string bytes(std::size_t n) {
    need(n);
    std::string r = s.substr(at, n);
    at += n;
    return r;
  }
  std::string str() { return bytes(u32()); }
  std::map<std::string, std::string> map() {
    const std::uint32_t n = u32();
    need(n);
    In inner{s, at, at + n};
    std::map<std::string, std::string> m;
    while (inner.at < inner.end) {
      std::string k = inner.str();
      m[k] = inner.str();
    }
    at += n;
    return m;
  }
};

}  // namespace

// ---------------------------------------------------------------------------------------------
// Writer.

void WriterOptions::validate() const {
  if (compression != "zstd" && !compression.empty()) {
    throw std::invalid_argument("compression: got \"" + compression +
                                "\", expected \"zstd\" or \"\" (stored)");
  }
  if (chunk_size < 1024 || chunk_size > (std::size_t{1} << 30)) {
    throw std::invalid_argument("chunk_size: got " + std::to_string(chunk_size) +
                                ", expected 1024 to 1073741824 bytes");
  }
  if (zstd_level < 1 || zstd_level > ZSTD_maxCLevel()) {
    throw std::invalid_argument("zstd_level: got " + std::to_string(zstd_level) +
                                ", expected 1 to " + std::to_string(ZSTD_maxCLevel()));
  }
}

Writer::Writer(const std::string& path, WriterOptions options)
    : path_(path), options_(std::move(options)) {
  options_.validate();
  file_ = std::fopen(path.c_str(), "wb");
  if (file_ == nullptr) {
    throw std::runtime_error("cannot create " + path + ": " + std::strerror(errno));
  }
  put(std::string(reinterpret_cast<const char*>(kMagic), 8));
  Out h;
  h.str(options_.profile);
  h.str(options_.library);
  put(record(kHeader, h.b));
  std::fflush(file_);
}

Writer::~Writer() {
  try {
    close();
  } catch (...) {
    // A destructor must not throw; close() explicitly to see the error.
  }
}

void Writer::put(const std::string& bytes) {
  if (bytes.empty()) return;
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size()) {
    throw std::runtime_error("cannot write " + path_ + ": " + std::strerror(errno));
  }
  offset_ += bytes.size();
  data_crc_ = crc(bytes, data_crc_);
}

std::uint16_t Writer::add_schema(const std::string& name, const std::string& encoding,
                                 const std::string& data) {
  for (const Schema& s : schemas_) {
    if (s.name == name && s.encoding == encoding && s.data == data) return s.id;
  }
  if (schemas_.size() >= 65535) throw std::invalid_argument("more than 65535 schemas");
  schemas_.push_back({static_cast<std::uint16_t>(schemas_.size() + 1), name, encoding, data});
  schema_written_.push_back(false);
  return schemas_.back().id;
}

std::uint16_t Writer::add_channel(std::uint16_t schema_id, const std::string& topic,
                                  const std::string& message_encoding,
                                  const std::map<std::string, std::string>& metadata) {
  if (schema_id > schemas_.size()) {
    throw std::invalid_argument("schema_id: got " + std::to_string(schema_id) +
                                ", expected a registered schema id or 0");
  }
  if (channels_.size() >= 65535) throw std::invalid_argument("more than 65535 channels");
  channels_.push_back(
      {static_cast<std::uint16_t>(channels_.size()), schema_id, topic, message_encoding, metadata});
  channel_written_.push_back(false);
  return channels_.back().id;
}

void Writer::add_metadata(const Metadata& metadata) {
  if (closed_) throw std::runtime_error("add_metadata after close");
  close_chunk();
  Out o;
  o.str(metadata.name);
  o.map(metadata.entries);
  const std::string r = record(kMetadata, o.b);
  metadata_.push_back({metadata.name, offset_, r.size()});
  put(r);
  std::fflush(file_);
}

void Writer::write(const Message& m) {
  if (closed_) throw std::runtime_error("write after close");
  if (m.channel_id >= channels_.size()) {
    throw std::invalid_argument("channel_id: got " + std::to_string(m.channel_id) +
                                ", expected a registered channel id");
  }
  const Channel& c = channels_[m.channel_id];
  // Schema and channel records go into the chunk that first uses them, so a reader that reads
  // the file from the start (or up to a crash) meets them before their messages.
  if (c.schema_id != 0 && !schema_written_[c.schema_id - 1]) {
    chunk_ += schema_record(schemas_[c.schema_id - 1]);
    schema_written_[c.schema_id - 1] = true;
  }
  if (!channel_written_[c.id]) {
    chunk_ += channel_record(c);
    channel_written_[c.id] = true;
  }
  Out o;
  o.u16(m.channel_id);
  o.u32(m.sequence);
  o.u64(m.log_time);
  o.u64(m.publish_time);
  o.b += m.data;
  chunk_index_[m.channel_id].emplace_back(m.log_time, chunk_.size());
  chunk_ += record(kMessage, o.b);
  if (!chunk_has_messages_) {
    chunk_start_ = chunk_end_ = m.log_time;
    chunk_has_messages_ = true;
  }
  chunk_start_ = std::min(chunk_start_, m.log_time);
  chunk_end_ = std::max(chunk_end_, m.log_time);
  if (message_count_ == 0) first_time_ = last_time_ = m.log_time;
  first_time_ = std::min(first_time_, m.log_time);
  last_time_ = std::max(last_time_, m.log_time);
  ++message_count_;
  ++channel_counts_[m.channel_id];
  if (chunk_.size() >= options_.chunk_size) close_chunk();
}

void Writer::close_chunk() {
  if (chunk_.empty()) return;
  std::string stored;
  if (options_.compression == "zstd") {
    stored.resize(ZSTD_compressBound(chunk_.size()));
    const std::size_t n = ZSTD_compress(stored.data(), stored.size(), chunk_.data(), chunk_.size(),
                                        options_.zstd_level);
    if (ZSTD_isError(n)) throw std::runtime_error(std::string("zstd: ") + ZSTD_getErrorName(n));
    stored.resize(n);
  } else {
    stored = chunk_;
  }
  Out c;
  c.u64(chunk_has_messages_ ? chunk_start_ : 0);
  c.u64(chunk_has_messages_ ? chunk_end_ : 0);
  c.u64(chunk_.size());
  c.u32(crc(chunk_));
  c.str(options_.compression);
  c.u64(stored.size());
  c.b += stored;
  ChunkAt at{};
  at.start_time = chunk_has_messages_ ? chunk_start_ : 0;
  at.end_time = chunk_has_messages_ ? chunk_end_ : 0;
  at.offset = offset_;
  std::string all = record(kChunk, c.b);
  at.length = all.size();
  at.compressed = stored.size();
  at.uncompressed = chunk_.size();
  for (const auto& [channel, entries] : chunk_index_) {
    Out mi;
    mi.u16(channel);
    mi.u32(static_cast<std::uint32_t>(entries.size() * 16));
    for (const auto& [t, off] : entries) {
      mi.u64(t);
      mi.u64(off);
    }
    at.index_offsets[channel] = at.offset + all.size();
    all += record(kMessageIndex, mi.b);
  }
  at.index_length = all.size() - at.length;
  put(all);  // one write: a chunk and its indexes reach the file together
  std::fflush(file_);
  chunks_.push_back(std::move(at));
  chunk_.clear();
  chunk_index_.clear();
  chunk_has_messages_ = false;
}

void Writer::flush() {
  if (closed_) return;
  close_chunk();
  std::fflush(file_);
}

void Writer::close() {
  if (closed_) return;
  closed_ = true;
  close_chunk();
  {
    Out d;
    d.u32(data_crc_);
    put(record(kDataEnd, d.b));
  }
  // Summary, grouped by opcode, then the offsets of the groups.
  const std::uint64_t summary_start = offset_;
  std::string summary;
  struct Group {
    std::uint8_t op;
    std::uint64_t start, length;
  };
  std::vector<Group> groups;
  auto group = [&](std::uint8_t op, const std::string& records) {
    if (records.empty()) return;
    groups.push_back({op, summary_start + summary.size(), records.size()});
    summary += records;
  };
  std::string g;
  for (std::size_t i = 0; i < schemas_.size(); ++i) {
    if (schema_written_[i]) g += schema_record(schemas_[i]);
  }
  group(kSchema, g);
  g.clear();
  for (const Channel& c : channels_) {
    if (channel_written_[c.id]) g += channel_record(c);
  }
  group(kChannel, g);
  {
    Out s;
    s.u64(message_count_);
    std::uint16_t schema_count = 0;
    for (bool w : schema_written_) if (w) ++schema_count;
    std::uint32_t channel_count = 0;
    for (bool w : channel_written_) channel_count += w ? 1 : 0;
    s.u16(schema_count);
    s.u32(channel_count);
    s.u32(0);  // attachments
    s.u32(static_cast<std::uint32_t>(metadata_.size()));
    s.u32(static_cast<std::uint32_t>(chunks_.size()));
    s.u64(message_count_ ? first_time_ : 0);
    s.u64(message_count_ ? last_time_ : 0);
    Out counts;
    for (const auto& [id, n] : channel_counts_) {
      counts.u16(id);
      counts.u64(n);
    }
    s.str(counts.b);
    group(kStatistics, record(kStatistics, s.b));
  }
  g.clear();
  for (const ChunkAt& c : chunks_) {
    Out o;
    o.u64(c.start_time);
    o.u64(c.end_time);
    o.u64(c.offset);
    o.u64(c.length);
    Out offsets;
    for (const auto& [id, off] : c.index_offsets) {
      offsets.u16(id);
      offsets.u64(off);
    }
    o.str(offsets.b);
    o.u64(c.index_length);
    o.str(options_.compression);
    o.u64(c.compressed);
    o.u64(c.uncompressed);
    g += record(kChunkIndex, o.b);
  }
  group(kChunkIndex, g);
  g.clear();
  for (const MetadataAt& m : metadata_) {
    Out o;
    o.u64(m.offset);
    o.u64(m.length);
    o.str(m.name);
    g += record(kMetadataIndex, o.b);
  }
  group(kMetadataIndex, g);
  const std::uint64_t summary_offset_start = summary_start + summary.size();
  std::string offsets;
  for (const Group& gr : groups) {
    Out o;
    o.u8(gr.op);
    o.u64(gr.start);
    o.u64(gr.length);
    offsets += record(kSummaryOffset, o.b);
  }
  Out f;
  f.u8(kFooter);
  f.u64(20);
  f.u64(summary.empty() ? 0 : summary_start);
  f.u64(offsets.empty() ? 0 : summary_offset_start);
  std::string tail = summary + offsets + f.b;
  Out summary_crc;
  summary_crc.u32(crc(tail));
  tail += summary_crc.b;
  tail += std::string(reinterpret_cast<const char*>(kMagic), 8);
  put(tail);
  const bool ok = std::fflush(file_) == 0;
  std::fclose(file_);
  file_ = nullptr;
  if (!ok) throw std::runtime_error("cannot write " + path_ + ": " + std::strerror(errno));
}

// ---------------------------------------------------------------------------------------------
// Reader.

namespace {
std::string file_contents(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open " + path);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
}  // namespace

Reader::Reader(const std::string& path) : Reader(file_contents(path), path) {}

Reader::Reader(std::string bytes, const std::string& path) : bytes_(std::move(bytes)) {
  if (bytes_.size() < 8 + 9 || std::memcmp(bytes_.data(), kMagic, 8) != 0) {
    throw std::runtime_error(path + ": not an MCAP file (no magic)");
  }
  try {
    In r{bytes_, 8, bytes_.size()};
    if (r.u8() != kHeader) throw Malformed("the first record is not a Header");
    const std::uint64_t len = r.u64();
    r.need(len);
    In h{bytes_, r.at, r.at + len};
    profile_ = h.str();
    library_ = h.str();
    data_start_ = r.at + len;
  } catch (const Malformed& e) {
    throw std::runtime_error(path + ": not an MCAP file (" + e.what() + ")");
  }
}

bool Reader::records(const std::string& data, std::size_t begin, std::size_t end, bool in_chunk,
                     const OnMessage& on_message, ReadReport& report, bool& data_end) {
  std::size_t at = begin;
  while (at < end) {
    if (end - at < 9) {
      report.stopped_because = "truncated at byte " + std::to_string(at) + ": " +
                               std::to_string(end - at) + " bytes of a record header";
      return false;
    }
    In h{data, at, end};
    const std::uint8_t op = h.u8();
    const std::uint64_t len = h.u64();
    if (len > end - h.at) {
      report.stopped_because = "truncated at byte " + std::to_string(at) + " inside a " +
                               op_name(op) + " record (" + std::to_string(end - h.at) + " of " +
                               std::to_string(len) + " bytes present)";
      return false;
    }
    In r{data, h.at, h.at + len};
    try {
      switch (op) {
        case kSchema: {
          Schema s;
          s.id = r.u16();
          s.name = r.str();
          s.encoding = r.str();
          s.data = r.str();
          if (s.id != 0) schemas_[s.id] = std::move(s);
          break;
        }
        case kChannel: {
          Channel c;
          c.id = r.u16();
          c.schema_id = r.u16();
          c.topic = r.str();
          c.message_encoding = r.str();
          c.metadata = r.map();
          channels_[c.id] = std::move(c);
          break;
        }
        case kMessage: {
          Message m;
          m.channel_id = r.u16();
          m.sequence = r.u32();
          m.log_time = r.u64();
          m.publish_time = r.u64();
          m.data = r.bytes(r.end - r.at);
          const auto c = channels_.find(m.channel_id);
          if (c == channels_.end()) throw Malformed("message on an unknown channel");
          const auto s = schemas_.find(c->second.schema_id);
          ++report.messages;
          on_message(c->second, s == schemas_.end() ? nullptr : &s->second, m);
          break;
        }
        case kChunk: {
          if (in_chunk) throw Malformed("a Chunk inside a Chunk");
          r.u64();  // start time
          r.u64();  // end time
          const std::uint64_t size = r.u64();
          const std::uint32_t want_crc = r.u32();
          const std::string compression = r.str();
          const std::uint64_t stored = r.u64();
          r.need(stored);
          // Our chunks are 1 MiB; 512 MiB bounds what a forged size can make us allocate.
          if (size > (std::uint64_t{512} << 20)) throw Malformed("chunk larger than 512 MiB");
          std::string plain;
          if (compression.empty()) {
            if (size != stored) throw Malformed("stored chunk whose sizes differ");
            plain = data.substr(r.at, stored);
          } else if (compression == "zstd") {
            if (ZSTD_getFrameContentSize(data.data() + r.at, stored) != size) {
              throw Malformed("zstd frame size differs from the chunk's uncompressed_size");
            }
            plain.resize(size);
            const std::size_t n = ZSTD_decompress(plain.data(), size, data.data() + r.at, stored);
            if (ZSTD_isError(n) || n != size) throw Malformed("zstd chunk does not decompress");
          } else {
            throw Malformed("chunk compression \"" + compression + "\" (only zstd and stored)");
          }
          if (want_crc != 0 && crc(plain) != want_crc) throw Malformed("chunk CRC mismatch");
          if (!records(plain, 0, plain.size(), true, on_message, report, data_end)) {
            report.stopped_because =
                "inside the chunk at byte " + std::to_string(at) + ": " + report.stopped_because;
            return false;
          }
          ++report.chunks;
          break;
        }
        case kMetadata: {
          Metadata m;
          m.name = r.str();
          m.entries = r.map();
          metadata_.push_back(std::move(m));
          break;
        }
        case kDataEnd:
          if (in_chunk) throw Malformed("DataEnd inside a Chunk");
          data_end = true;
          return true;
        default:
          break;  // indexes and unknown records: not needed for a sequential read
      }
    } catch (const Malformed& e) {
      report.stopped_because =
          std::string(op_name(op)) + " record at byte " + std::to_string(at) + ": " + e.what();
      return false;
    }
    at = h.at + len;
  }
  return true;
}

ReadReport Reader::read(const OnMessage& on_message) {
  ReadReport report;
  schemas_.clear();
  channels_.clear();
  metadata_.clear();
  bool data_end = false;
  // The data section: find DataEnd by walking records.
  std::size_t end = bytes_.size();
  if (!records(bytes_, data_start_, end, false, on_message, report, data_end)) return report;
  if (!data_end) {
    report.stopped_because = "the file ends without a DataEnd record (recorder stopped early)";
    return report;
  }
  // The footer: the last 8 + 29 bytes.
  if (bytes_.size() < 8 + 29 + 8 ||
      std::memcmp(bytes_.data() + bytes_.size() - 8, kMagic, 8) != 0) {
    report.stopped_because = "no footer and closing magic after DataEnd";
    return report;
  }
  In f{bytes_, bytes_.size() - 8 - 29, bytes_.size() - 8};
  if (f.u8() != kFooter || f.u64() != 20) {
    report.stopped_because = "the record before the closing magic is not a Footer";
    return report;
  }
  const std::uint64_t summary_start = f.u64();
  const std::uint64_t summary_offset_start = f.u64();
  const std::uint32_t summary_crc = f.u32();
  (void)summary_offset_start;
  if (summary_start != 0 && summary_crc != 0) {
    const std::size_t footer_at = bytes_.size() - 8 - 29;
    if (summary_start > footer_at) {
      report.stopped_because = "footer summary_start past the footer";
      return report;
    }
    const std::string covered =
        bytes_.substr(summary_start, footer_at + 1 + 8 + 16 - summary_start);
    if (crc(covered) != summary_crc) {
      report.stopped_because = "summary CRC mismatch";
      return report;
    }
  }
  report.complete = true;
  return report;
}

}  // namespace saegt::mcap
