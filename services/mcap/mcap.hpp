#pragma once
/// @file
/// MCAP files (https://mcap.dev/spec, major version 0), written and read from the public
/// specification: the official C++ library is not packaged in Debian 12.
///
/// Writer layout (what `saegt-gs record` and `saegt mission --record` produce):
///
///     Magic Header Metadata* (Chunk MessageIndex*)* Metadata* DataEnd
///     Schema* Channel* Statistics ChunkIndex* MetadataIndex* SummaryOffset* Footer Magic
///
/// Schemas and channels are written into the chunk where they are first used (and repeated in
/// the summary), so every complete chunk can be read on its own. Chunks are zstd-compressed (or
/// stored) and are closed when they reach the size bound or when the caller flushes; each one
/// reaches the file in one write, so a process killed with SIGKILL leaves a file whose complete
/// chunks still read (Reader::read stops at the first incomplete record and says so).
///
/// Complexity: Writer::write is O(size of the message) amortised (a chunk is compressed once,
/// O(chunk bytes)); close is O(channels + chunks + metadata). Reader::read is O(file size).

#include <cstdint>
#include <cstdio>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace saegt::mcap {

/// The 8 magic bytes that begin and end an MCAP file.
inline constexpr unsigned char kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};

struct Schema {
  std::uint16_t id = 0;
  std::string name;      ///< e.g. "saegt::msg::SafeRegion"
  std::string encoding;  ///< e.g. "omgidl"
  std::string data;      ///< e.g. the IDL text
};

struct Channel {
  std::uint16_t id = 0;
  std::uint16_t schema_id = 0;
  std::string topic;
  std::string message_encoding;  ///< e.g. "cdr"
  std::map<std::string, std::string> metadata;
};

struct Message {
  std::uint16_t channel_id = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_time = 0;      ///< ns
  std::uint64_t publish_time = 0;  ///< ns
  std::string data;
};

/// A Metadata record: a name and string pairs.
struct Metadata {
  std::string name;
  std::map<std::string, std::string> entries;
};

/// Options of a Writer.
struct WriterOptions {
  std::string profile;            ///< the Header's profile (empty: none of the well-known ones)
  std::string library = "saegt";  ///< the Header's library
  /// "zstd" (default) or "" (stored). lz4 is not offered: Debian's liblz4 frame API would do, but
  /// one codec is enough for our readers and Foxglove's.
  std::string compression = "zstd";
  std::size_t chunk_size = 1 << 20;  ///< uncompressed bytes after which a chunk is closed
  int zstd_level = 3;

  /// @throws std::invalid_argument naming the field when a value is out of range.
  void validate() const;
};

/// Writes one MCAP file, append-only. Not thread-safe.
class Writer {
 public:
  /// Creates (truncates) `path` and writes the magic and the Header.
  /// @throws std::runtime_error naming the path when it cannot be opened.
  Writer(const std::string& path, WriterOptions options = {});
  /// Closes the file (close()) if the caller did not; errors are swallowed here.
  ~Writer();
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  /// Registers a schema; returns its id (1, 2, ...). Same name and data twice: the same id.
  std::uint16_t add_schema(const std::string& name, const std::string& encoding,
                           const std::string& data);
  /// Registers a channel; returns its id (0, 1, ...).
  std::uint16_t add_channel(std::uint16_t schema_id, const std::string& topic,
                            const std::string& message_encoding,
                            const std::map<std::string, std::string>& metadata = {});
  /// A Metadata record in the data section (between chunks; indexed in the summary).
  void add_metadata(const Metadata& metadata);
  /// Appends one message to the open chunk (closing it first when it is full).
  /// @throws std::invalid_argument for an unknown channel id.
  void write(const Message& message);
  /// Closes the open chunk (if it holds anything) and flushes the file to the OS.
  void flush();
  /// Writes the last chunk, DataEnd, the summary and the footer. Idempotent.
  /// @throws std::runtime_error when the file cannot be written.
  void close();

  std::uint64_t message_count() const { return message_count_; }
  std::uint64_t bytes_written() const { return offset_; }

 private:
  void put(const std::string& bytes);  // to the file: offset, data CRC
  void close_chunk();

  std::FILE* file_ = nullptr;
  std::string path_;
  WriterOptions options_;
  std::uint64_t offset_ = 0;
  std::uint32_t data_crc_ = 0;
  bool closed_ = false;

  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  std::vector<bool> schema_in_chunk_, channel_in_chunk_;  // by id (schema: id - 1)
  std::vector<bool> schema_written_, channel_written_;    // written into some chunk already
  struct MetadataAt {
    std::string name;
    std::uint64_t offset, length;
  };
  std::vector<MetadataAt> metadata_;

  // The open chunk.
  std::string chunk_;
  std::uint64_t chunk_start_ = 0, chunk_end_ = 0;
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_index_;
  bool chunk_has_messages_ = false;

  struct ChunkAt {
    std::uint64_t start_time, end_time, offset, length, index_length, compressed, uncompressed;
    std::map<std::uint16_t, std::uint64_t> index_offsets;
  };
  std::vector<ChunkAt> chunks_;
  std::uint64_t message_count_ = 0, first_time_ = 0, last_time_ = 0;
  std::map<std::uint16_t, std::uint64_t> channel_counts_;
};

/// What Reader::read found.
struct ReadReport {
  bool complete = false;  ///< DataEnd, summary and footer read, CRCs matched
  std::uint64_t messages = 0;
  std::uint64_t chunks = 0;  ///< complete chunks read
  /// Why reading stopped before the end (empty when complete), e.g. "truncated at byte 81920
  /// inside a Chunk record (file ends 3 bytes in)".
  std::string stopped_because;
};

/// Reads an MCAP file from the start (no index needed, so a crashed recorder's file reads up
/// to its last complete chunk).
class Reader {
 public:
  /// Reads the whole file into memory. @throws std::runtime_error when it cannot be opened or
  /// does not begin with the MCAP magic and a Header.
  explicit Reader(const std::string& path);
  /// The same for a file already in memory (`name` appears in errors).
  Reader(std::string bytes, const std::string& name);

  using OnMessage = std::function<void(const Channel&, const Schema*, const Message&)>;
  /// Calls `on_message` for every message in file order. Never throws on a damaged file: it
  /// stops at the first record it cannot read and reports why.
  ReadReport read(const OnMessage& on_message);

  const std::string& profile() const { return profile_; }
  const std::string& library() const { return library_; }
  const std::map<std::uint16_t, Schema>& schemas() const { return schemas_; }
  const std::map<std::uint16_t, Channel>& channels() const { return channels_; }
  const std::vector<Metadata>& metadata() const { return metadata_; }
  std::uint64_t file_size() const { return bytes_.size(); }

 private:
  bool records(const std::string& data, std::size_t begin, std::size_t end, bool in_chunk,
               const OnMessage& on_message, ReadReport& report, bool& data_end);

  std::string bytes_;
  std::string profile_, library_;
  std::size_t data_start_ = 0;
  std::map<std::uint16_t, Schema> schemas_;
  std::map<std::uint16_t, Channel> channels_;
  std::vector<Metadata> metadata_;
};

}  // namespace saegt::mcap
