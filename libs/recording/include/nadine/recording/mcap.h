#pragma once
// MCAP (https://mcap.dev/spec), written from the specification: the container ROS 2 and Foxglove
// use for recordings. The writer puts every Schema, Channel and Message record into zstd, lz4 (or
// uncompressed) chunks, writes one Message Index per channel after each chunk, and on close a
// summary (schemas, channels, chunk indexes, statistics, metadata indexes) with summary offsets
// and CRCs. The reader uses the summary when there is one (seek by chunk index) and otherwise
// scans the file record by record, so a recording cut short by a crash still gives every
// complete chunk.
#include <cstdint>
#include <cstdio>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "nadine/common/result.h"

namespace nadine::recording::mcap {

enum class Compression { kNone, kZstd, kLz4 };

// "none" | "zstd" | "lz4" (the spy's --compression), nullopt for anything else.
std::optional<Compression> parse_compression(std::string_view name);
// The name a Chunk record carries: "" (none), "zstd", "lz4" (the LZ4 frame format).
std::string_view compression_name(Compression c);

struct Schema {
  std::uint16_t id = 0;  // never 0
  std::string name;      // "nadine::Utterance"
  std::string encoding;  // "omgidl", "jsonschema", ...
  std::string data;      // the schema text
};

struct Channel {
  std::uint16_t id = 0;
  std::uint16_t schema_id = 0;  // 0: no schema
  std::string topic;
  std::string message_encoding;  // "cdr", "json"
  std::map<std::string, std::string> metadata;
};

struct Message {
  std::uint16_t channel_id = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_time = 0;      // when the recorder received it (unix ns)
  std::uint64_t publish_time = 0;  // the writer's source stamp (unix ns)
  std::string data;
};

struct Statistics {
  std::uint64_t message_count = 0;
  std::uint16_t schema_count = 0;
  std::uint32_t channel_count = 0;
  std::uint32_t attachment_count = 0;
  std::uint32_t metadata_count = 0;
  std::uint32_t chunk_count = 0;
  std::uint64_t message_start_time = 0;
  std::uint64_t message_end_time = 0;
  std::map<std::uint16_t, std::uint64_t> channel_message_counts;
};

struct ChunkIndex {
  std::uint64_t message_start_time = 0;
  std::uint64_t message_end_time = 0;
  std::uint64_t chunk_start_offset = 0;
  std::uint64_t chunk_length = 0;
  std::map<std::uint16_t, std::uint64_t> message_index_offsets;
  std::uint64_t message_index_length = 0;
  std::string compression;
  std::uint64_t compressed_size = 0;
  std::uint64_t uncompressed_size = 0;
};

struct WriterOptions {
  std::string profile;  // "" (the spec's well-known profiles are ros1/ros2)
  std::string library = "nadine-recording";
  Compression compression = Compression::kZstd;
  std::size_t chunk_size = 1 << 20;  // uncompressed bytes per chunk before it is closed
  int zstd_level = 3;
  int lz4_level = 0;  // 0: LZ4's fast default; higher is LZ4 HC (slower, smaller)
};

class Writer {
 public:
  static Result<std::unique_ptr<Writer>> open(const std::string& path, WriterOptions options = {});
  ~Writer();  // closes (writes the summary) if close() was not called
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  // Ids are assigned here (from 1). Not thread safe: callers serialise.
  std::uint16_t add_schema(const std::string& name, const std::string& encoding, const std::string& data);
  Result<std::uint16_t> add_channel(std::uint16_t schema_id, const std::string& topic,
                                    const std::string& message_encoding,
                                    std::map<std::string, std::string> metadata = {});
  // The record's sequence is the channel's own counter, counted here from 1.
  Status write(std::uint16_t channel_id, std::uint64_t log_time, std::uint64_t publish_time,
               std::string_view data);
  Status add_metadata(const std::string& name, const std::map<std::string, std::string>& values);
  // Closes the open chunk and hands it to the OS, so a crash loses nothing written before.
  Status flush();
  // Flushes the open chunk, writes Data End, the summary and the footer. Idempotent.
  Status close();

  const Statistics& statistics() const { return stats_; }
  std::uint64_t bytes_written() const { return offset_; }

 private:
  Writer() = default;
  Status write_bytes(std::string_view bytes, bool data_section = true);
  Status flush_chunk();

  std::FILE* file_ = nullptr;
  WriterOptions options_;
  std::uint64_t offset_ = 0;
  std::uint32_t data_crc_ = 0;
  bool closed_ = false;
  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  std::map<std::uint16_t, std::uint32_t> sequences_;
  // The open chunk: its records, uncompressed, and per channel (log_time, offset) pairs.
  std::string chunk_;
  std::string compressed_;
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_index_;
  std::uint64_t chunk_start_ = 0, chunk_end_ = 0;
  bool chunk_has_messages_ = false;
  std::vector<std::uint16_t> schemas_to_emit_, channels_to_emit_;
  std::vector<ChunkIndex> chunk_indexes_;
  std::vector<std::pair<std::uint64_t, std::pair<std::uint64_t, std::string>>>
      metadata_indexes_;  // offset, length, name
  Statistics stats_;
};

struct Summary {
  std::string profile, library;
  std::map<std::uint16_t, Schema> schemas;
  std::map<std::uint16_t, Channel> channels;
  std::optional<Statistics> statistics;  // absent when the file has no summary
  std::vector<ChunkIndex> chunk_indexes;
  std::map<std::string, std::map<std::string, std::string>> metadata;
  bool indexed = false;               // read through the summary (false: scanned, e.g. an unclosed file)
  std::vector<std::string> warnings;  // e.g. why the summary was not used, a truncated tail
  std::uint64_t file_size = 0;
};

struct ReadOptions {
  std::vector<std::string> topics;  // empty: all
  bool check_crcs = true;
};

class Reader {
 public:
  // Reads the header, then the footer and summary; a file without a usable summary (not closed)
  // is scanned to build one. Errors name the byte offset of what is wrong.
  static Result<std::unique_ptr<Reader>> open(const std::string& path);
  ~Reader();

  const Summary& summary() const { return summary_; }
  // Every message in log_time order (ties: file order). The callback returns false to stop.
  Status read_messages(const std::function<bool(const Channel&, const Message&)>& on_message,
                       const ReadOptions& options = {});
  // Checks the data section CRC (Data End) and every chunk's CRC.
  Status verify();

 private:
  Reader() = default;
  Status read_at(std::uint64_t offset, std::size_t size, std::string& out) const;
  Status load_summary();
  Status scan();
  Result<std::string> chunk_records(const ChunkIndex& index, bool check_crc) const;

  std::FILE* file_ = nullptr;
  std::string path_;
  Summary summary_;
  std::uint64_t data_end_offset_ = 0;  // the Data End record, 0 if none
  std::uint32_t data_crc_ = 0;
  // A scanned (unindexed) file also keeps messages outside chunks: their offsets.
  std::vector<std::uint64_t> loose_messages_;
};

std::uint32_t crc32(std::string_view bytes, std::uint32_t previous = 0);

}  // namespace nadine::recording::mcap
