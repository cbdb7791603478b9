#include <lz4frame.h>
#include <zlib.h>
#include <zstd.h>

#include <algorithm>

#include "mcap_io.h"
#include "nadine/recording/mcap.h"

namespace nadine::recording::mcap {

using io::Out;
using io::record;

std::uint32_t crc32(std::string_view bytes, std::uint32_t previous) {
  // zlib's CRC-32 is the IEEE polynomial MCAP names; it is called in pieces below 4 GiB.
  uLong crc = previous;
  while (!bytes.empty()) {
    const std::size_t n = std::min<std::size_t>(bytes.size(), 1u << 30);
    crc = ::crc32(crc, reinterpret_cast<const Bytef*>(bytes.data()), static_cast<uInt>(n));
    bytes.remove_prefix(n);
  }
  return static_cast<std::uint32_t>(crc);
}

std::optional<Compression> parse_compression(std::string_view name) {
  if (name == "none") return Compression::kNone;
  if (name == "zstd") return Compression::kZstd;
  if (name == "lz4") return Compression::kLz4;
  return std::nullopt;
}

std::string_view compression_name(Compression c) {
  switch (c) {
    case Compression::kZstd: return "zstd";
    case Compression::kLz4: return "lz4";
    case Compression::kNone: break;
  }
  return "";
}

namespace {

std::string schema_content(const Schema& s) {
  std::string c;
  Out o(c);
  o.u16(s.id);
  o.str(s.name);
  o.str(s.encoding);
  o.str(s.data);
  return c;
}

std::string channel_content(const Channel& ch) {
  std::string c;
  Out o(c);
  o.u16(ch.id);
  o.u16(ch.schema_id);
  o.str(ch.topic);
  o.str(ch.message_encoding);
  o.map_ss(ch.metadata);
  return c;
}

}  // namespace

Result<std::unique_ptr<Writer>> Writer::open(const std::string& path, WriterOptions options) {
  std::unique_ptr<Writer> self(new Writer());
  self->options_ = std::move(options);
  self->file_ = std::fopen(path.c_str(), "wb");
  if (self->file_ == nullptr) return make_error(ErrorCode::kIo, "cannot write " + path);
  std::string header;
  Out o(header);
  o.str(self->options_.profile);
  o.str(self->options_.library);
  if (auto s = self->write_bytes(std::string_view(io::kMagic, 8)); !s) return s.error();
  if (auto s = self->write_bytes(record(io::kHeader, header)); !s) return s.error();
  return self;
}

Writer::~Writer() {
  (void)close();
}

Status Writer::write_bytes(std::string_view bytes, bool data_section) {
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size())
    return make_error(ErrorCode::kIo, "write failed at byte " + std::to_string(offset_));
  if (data_section) data_crc_ = crc32(bytes, data_crc_);
  offset_ += bytes.size();
  return {};
}

std::uint16_t Writer::add_schema(const std::string& name, const std::string& encoding,
                                 const std::string& data) {
  Schema s{static_cast<std::uint16_t>(schemas_.size() + 1), name, encoding, data};
  schemas_.push_back(s);
  stats_.schema_count = static_cast<std::uint16_t>(schemas_.size());
  // Into the open chunk, so a reader that streams from the start meets it before its messages.
  chunk_ += record(io::kSchema, schema_content(s));
  return s.id;
}

Result<std::uint16_t> Writer::add_channel(std::uint16_t schema_id, const std::string& topic,
                                          const std::string& message_encoding,
                                          std::map<std::string, std::string> metadata) {
  if (schema_id > schemas_.size())
    return make_error(ErrorCode::kInvalidArgument, "no schema " + std::to_string(schema_id));
  if (channels_.size() >= 0xFFFF) return make_error(ErrorCode::kInvalidArgument, "too many channels");
  Channel ch{static_cast<std::uint16_t>(channels_.size() + 1), schema_id, topic, message_encoding,
             std::move(metadata)};
  channels_.push_back(ch);
  stats_.channel_count = static_cast<std::uint32_t>(channels_.size());
  chunk_ += record(io::kChannel, channel_content(ch));
  return ch.id;
}

Status Writer::write(std::uint16_t channel_id, std::uint64_t log_time, std::uint64_t publish_time,
                     std::string_view data) {
  if (closed_) return make_error(ErrorCode::kInvalidArgument, "the recording is closed");
  if (channel_id == 0 || channel_id > channels_.size())
    return make_error(ErrorCode::kInvalidArgument, "no channel " + std::to_string(channel_id));
  // Straight into the open chunk (no temporary record): this runs once per received sample.
  chunk_index_[channel_id].emplace_back(log_time, chunk_.size());
  Out o(chunk_);
  o.u8(io::kMessage);
  o.u64(2 + 4 + 8 + 8 + data.size());
  o.u16(channel_id);
  o.u32(++sequences_[channel_id]);
  o.u64(log_time);
  o.u64(publish_time);
  o.raw(data);
  if (!chunk_has_messages_ || log_time < chunk_start_) chunk_start_ = log_time;
  if (!chunk_has_messages_ || log_time > chunk_end_) chunk_end_ = log_time;
  chunk_has_messages_ = true;
  if (stats_.message_count == 0 || log_time < stats_.message_start_time) stats_.message_start_time = log_time;
  if (stats_.message_count == 0 || log_time > stats_.message_end_time) stats_.message_end_time = log_time;
  ++stats_.message_count;
  ++stats_.channel_message_counts[channel_id];
  if (chunk_.size() >= options_.chunk_size) return flush_chunk();
  return {};
}

Status Writer::flush_chunk() {
  if (chunk_.empty()) return {};
  ChunkIndex index;
  index.message_start_time = chunk_has_messages_ ? chunk_start_ : 0;
  index.message_end_time = chunk_has_messages_ ? chunk_end_ : 0;
  index.uncompressed_size = chunk_.size();
  std::string_view records = chunk_;
  if (options_.compression == Compression::kZstd) {
    // The buffer is kept between chunks: a fresh megabyte per chunk costs page faults.
    compressed_.resize(ZSTD_compressBound(chunk_.size()));
    const std::size_t n = ZSTD_compress(compressed_.data(), compressed_.size(), chunk_.data(), chunk_.size(),
                                        options_.zstd_level);
    if (ZSTD_isError(n))
      return make_error(ErrorCode::kInternal, std::string("zstd: ") + ZSTD_getErrorName(n));
    records = std::string_view(compressed_).substr(0, n);
    index.compression = "zstd";
  } else if (options_.compression == Compression::kLz4) {
    // MCAP's lz4 is the LZ4 frame format (with its magic), not raw blocks.
    LZ4F_preferences_t preferences{};
    preferences.frameInfo.contentSize = chunk_.size();
    preferences.compressionLevel = options_.lz4_level;
    compressed_.resize(LZ4F_compressFrameBound(chunk_.size(), &preferences));
    const std::size_t n = LZ4F_compressFrame(compressed_.data(), compressed_.size(), chunk_.data(),
                                             chunk_.size(), &preferences);
    if (LZ4F_isError(n)) return make_error(ErrorCode::kInternal, std::string("lz4: ") + LZ4F_getErrorName(n));
    records = std::string_view(compressed_).substr(0, n);
    index.compression = "lz4";
  }
  index.compressed_size = records.size();
  std::string head;
  Out o(head);
  o.u8(io::kChunk);
  o.u64(8 + 8 + 8 + 4 + 4 + index.compression.size() + 8 + records.size());
  o.u64(index.message_start_time);
  o.u64(index.message_end_time);
  o.u64(chunk_.size());
  o.u32(crc32(chunk_));
  o.str(index.compression);
  o.u64(records.size());
  index.chunk_start_offset = offset_;
  index.chunk_length = head.size() + records.size();
  if (auto s = write_bytes(head); !s) return s;
  if (auto s = write_bytes(records); !s) return s;
  // One Message Index per channel, entries in log_time order (stable: file order among ties).
  std::string indexes;
  for (auto& [channel, entries] : chunk_index_) {
    std::stable_sort(entries.begin(), entries.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    std::string c;
    Out mo(c);
    mo.u16(channel);
    mo.u32(static_cast<std::uint32_t>(entries.size() * 16));
    for (const auto& [t, off] : entries) {
      mo.u64(t);
      mo.u64(off);
    }
    index.message_index_offsets[channel] = offset_ + indexes.size();
    indexes += record(io::kMessageIndex, c);
  }
  index.message_index_length = indexes.size();
  if (auto s = write_bytes(indexes); !s) return s;
  chunk_indexes_.push_back(std::move(index));
  ++stats_.chunk_count;
  chunk_.clear();
  chunk_index_.clear();
  chunk_has_messages_ = false;
  return {};
}

Status Writer::flush() {
  if (closed_) return {};
  if (auto s = flush_chunk(); !s) return s;
  if (std::fflush(file_) != 0)
    return make_error(ErrorCode::kIo, "flush failed at byte " + std::to_string(offset_));
  return {};
}

Status Writer::add_metadata(const std::string& name, const std::map<std::string, std::string>& values) {
  if (closed_) return make_error(ErrorCode::kInvalidArgument, "the recording is closed");
  std::string c;
  Out o(c);
  o.str(name);
  o.map_ss(values);
  const std::string r = record(io::kMetadata, c);
  metadata_indexes_.push_back({offset_, {r.size(), name}});
  ++stats_.metadata_count;
  return write_bytes(r);  // Metadata may not be inside a chunk: straight into the data section
}

Status Writer::close() {
  if (closed_ || file_ == nullptr) return {};
  closed_ = true;
  Status result = flush_chunk();
  if (result) {
    std::string c;
    Out(c).u32(data_crc_);
    result = write_bytes(record(io::kDataEnd, c));
  }
  if (result) {
    // The summary: each group of one opcode together, then a Summary Offset per group.
    const std::uint64_t summary_start = offset_;
    std::uint32_t summary_crc = 0;
    std::vector<std::tuple<std::uint8_t, std::uint64_t, std::uint64_t>> groups;
    auto put_group = [&](std::uint8_t opcode, const std::string& bytes) -> Status {
      if (bytes.empty()) return {};
      groups.emplace_back(opcode, offset_, bytes.size());
      summary_crc = crc32(bytes, summary_crc);
      return write_bytes(bytes, false);
    };
    std::string schemas, channels, chunks, metadata, stats;
    for (const auto& s : schemas_) schemas += record(io::kSchema, schema_content(s));
    for (const auto& ch : channels_) channels += record(io::kChannel, channel_content(ch));
    for (const auto& ci : chunk_indexes_) {
      std::string cc;
      Out o(cc);
      o.u64(ci.message_start_time);
      o.u64(ci.message_end_time);
      o.u64(ci.chunk_start_offset);
      o.u64(ci.chunk_length);
      o.map_u16_u64(ci.message_index_offsets);
      o.u64(ci.message_index_length);
      o.str(ci.compression);
      o.u64(ci.compressed_size);
      o.u64(ci.uncompressed_size);
      chunks += record(io::kChunkIndex, cc);
    }
    for (const auto& [off, rest] : metadata_indexes_) {
      std::string mc;
      Out o(mc);
      o.u64(off);
      o.u64(rest.first);
      o.str(rest.second);
      metadata += record(io::kMetadataIndex, mc);
    }
    {
      Out o(stats);
      o.u64(stats_.message_count);
      o.u16(stats_.schema_count);
      o.u32(stats_.channel_count);
      o.u32(stats_.attachment_count);
      o.u32(stats_.metadata_count);
      o.u32(stats_.chunk_count);
      o.u64(stats_.message_start_time);
      o.u64(stats_.message_end_time);
      o.map_u16_u64(stats_.channel_message_counts);
      stats = record(io::kStatistics, stats);
    }
    for (auto& [op, bytes] :
         std::initializer_list<std::pair<std::uint8_t, const std::string*>>{{io::kSchema, &schemas},
                                                                            {io::kChannel, &channels},
                                                                            {io::kChunkIndex, &chunks},
                                                                            {io::kMetadataIndex, &metadata},
                                                                            {io::kStatistics, &stats}}) {
      if (!result) break;
      result = put_group(op, *bytes);
    }
    const std::uint64_t summary_offset_start = offset_;
    std::string offsets;
    for (const auto& [op, start, length] : groups) {
      std::string oc;
      Out o(oc);
      o.u8(op);
      o.u64(start);
      o.u64(length);
      offsets += record(io::kSummaryOffset, oc);
    }
    if (result) {
      summary_crc = crc32(offsets, summary_crc);
      result = write_bytes(offsets, false);
    }
    if (result) {
      std::string footer;
      Out o(footer);
      o.u8(io::kFooter);
      o.u64(20);
      o.u64(summary_start);
      o.u64(summary_offset_start);
      summary_crc = crc32(footer, summary_crc);
      o.u32(summary_crc);
      o.raw(std::string_view(io::kMagic, 8));
      result = write_bytes(footer, false);
    }
  }
  if (std::fclose(file_) != 0 && result) result = make_error(ErrorCode::kIo, "close failed");
  file_ = nullptr;
  return result;
}

}  // namespace nadine::recording::mcap
