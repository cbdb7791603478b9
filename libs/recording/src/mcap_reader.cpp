#include <lz4frame.h>
#include <zstd.h>

#include <algorithm>
#include <queue>
#include <set>

#include "mcap_io.h"
#include "nadine/recording/mcap.h"

namespace nadine::recording::mcap {

using io::FormatError;
using io::In;

namespace {

constexpr std::uint64_t kFooterRecord = 1 + 8 + 20;

Schema parse_schema(std::string_view content, const std::string& where) {
  In in(content, where);
  Schema s;
  s.id = in.u16();
  s.name = in.str();
  s.encoding = in.str();
  s.data = std::string(in.bytes(in.u32()));
  return s;
}

Channel parse_channel(std::string_view content, const std::string& where) {
  In in(content, where);
  Channel c;
  c.id = in.u16();
  c.schema_id = in.u16();
  c.topic = in.str();
  c.message_encoding = in.str();
  c.metadata = in.map_ss();
  return c;
}

Message parse_message(std::string_view content, const std::string& where) {
  In in(content, where);
  Message m;
  m.channel_id = in.u16();
  m.sequence = in.u32();
  m.log_time = in.u64();
  m.publish_time = in.u64();
  m.data = std::string(in.rest());
  return m;
}

ChunkIndex parse_chunk_index(std::string_view content, const std::string& where) {
  In in(content, where);
  ChunkIndex c;
  c.message_start_time = in.u64();
  c.message_end_time = in.u64();
  c.chunk_start_offset = in.u64();
  c.chunk_length = in.u64();
  c.message_index_offsets = in.map_u16_u64();
  c.message_index_length = in.u64();
  c.compression = in.str();
  c.compressed_size = in.u64();
  c.uncompressed_size = in.u64();
  return c;
}

Statistics parse_statistics(std::string_view content, const std::string& where) {
  In in(content, where);
  Statistics s;
  s.message_count = in.u64();
  s.schema_count = in.u16();
  s.channel_count = in.u32();
  s.attachment_count = in.u32();
  s.metadata_count = in.u32();
  s.chunk_count = in.u32();
  s.message_start_time = in.u64();
  s.message_end_time = in.u64();
  s.channel_message_counts = in.map_u16_u64();
  return s;
}

// One LZ4 frame into exactly `out.size()` bytes; an error names what is wrong with the frame.
std::optional<std::string> lz4_frame_decompress(std::string_view frame, std::string& out) {
  LZ4F_dctx* context = nullptr;
  if (LZ4F_isError(LZ4F_createDecompressionContext(&context, LZ4F_VERSION))) return "cannot create a context";
  std::optional<std::string> error;
  std::size_t in_at = 0, out_at = 0;
  while (true) {
    std::size_t in_size = frame.size() - in_at, out_size = out.size() - out_at;
    const std::size_t hint =
        LZ4F_decompress(context, out.data() + out_at, &out_size, frame.data() + in_at, &in_size, nullptr);
    if (LZ4F_isError(hint)) {
      error = LZ4F_getErrorName(hint);
      break;
    }
    in_at += in_size;
    out_at += out_size;
    if (hint == 0) break;  // the frame is complete
    if (in_size == 0 && out_size == 0) {
      error = in_at >= frame.size() ? "the frame is cut short"
                                    : "the frame decompresses to more than the record says";
      break;
    }
  }
  LZ4F_freeDecompressionContext(context);
  if (!error && in_at != frame.size()) error = "bytes after the end of the frame";
  if (!error && out_at != out.size()) error = "decompressed size differs from the record's";
  return error;
}

// Calls `on_record(opcode, content, offset_in_buffer)` for each record of a buffer of records.
template <class F>
void for_each_record(std::string_view records, const std::string& where, F&& on_record) {
  In in(records, where);
  while (!in.done()) {
    const std::size_t at = in.pos();
    const std::uint8_t op = in.u8();
    const std::uint64_t length = in.u64();
    on_record(op, in.bytes(length), at);
  }
}

}  // namespace

Reader::~Reader() {
  if (file_ != nullptr) std::fclose(file_);
}

Status Reader::read_at(std::uint64_t offset, std::size_t size, std::string& out) const {
  if (offset > summary_.file_size || size > summary_.file_size - offset)
    return make_error(ErrorCode::kMalformed, path_ + ": " + std::to_string(size) + " bytes at " +
                                                 std::to_string(offset) + " run past the end of the file (" +
                                                 std::to_string(summary_.file_size) + ")");
  out.resize(size);
  if (fseeko(file_, static_cast<off_t>(offset), SEEK_SET) != 0 ||
      std::fread(out.data(), 1, size, file_) != size)
    return make_error(ErrorCode::kIo, path_ + ": cannot read " + std::to_string(size) + " bytes at " +
                                          std::to_string(offset));
  return {};
}

Result<std::unique_ptr<Reader>> Reader::open(const std::string& path) {
  std::unique_ptr<Reader> self(new Reader());
  self->path_ = path;
  self->file_ = std::fopen(path.c_str(), "rb");
  if (self->file_ == nullptr) return make_error(ErrorCode::kIo, "cannot open " + path);
  fseeko(self->file_, 0, SEEK_END);
  self->summary_.file_size = static_cast<std::uint64_t>(ftello(self->file_));
  std::string head;
  if (self->summary_.file_size < 8 + 9 || !self->read_at(0, 8, head) ||
      head != std::string_view(io::kMagic, 8))
    return make_error(ErrorCode::kMalformed, path + ": not an MCAP file (no magic at the start)");
  try {
    std::string header_head;
    if (auto s = self->read_at(8, 9, header_head); !s) return s.error();
    In h(header_head, path);
    if (h.u8() != io::kHeader)
      return make_error(ErrorCode::kMalformed, path + ": the first record is not a Header");
    std::string content;
    if (auto s = self->read_at(17, h.u64(), content); !s) return s.error();
    In hc(content, path + ": Header");
    self->summary_.profile = hc.str();
    self->summary_.library = hc.str();
  } catch (const FormatError& e) {
    return make_error(ErrorCode::kMalformed, e.what());
  }
  Status summary = self->load_summary();
  if (!summary) {
    // No usable summary (a recording that was not closed, or a damaged one): scan instead.
    self->summary_.warnings.push_back(summary.error().message + "; scanned the data section instead");
    self->summary_.schemas.clear();
    self->summary_.channels.clear();
    self->summary_.chunk_indexes.clear();
    self->summary_.metadata.clear();
    self->summary_.statistics.reset();
    if (auto s = self->scan(); !s) return s.error();
  }
  return self;
}

Status Reader::load_summary() {
  const std::uint64_t size = summary_.file_size;
  if (size < 8 + kFooterRecord + 8) return make_error(ErrorCode::kMalformed, "no footer");
  std::string tail;
  if (auto s = read_at(size - 8 - kFooterRecord, kFooterRecord + 8, tail); !s) return s;
  if (tail.substr(kFooterRecord) != std::string_view(io::kMagic, 8))
    return make_error(ErrorCode::kMalformed, "no magic at the end");
  try {
    In f(tail, path_ + ": Footer");
    if (f.u8() != io::kFooter || f.u64() != 20) return make_error(ErrorCode::kMalformed, "no footer record");
    const std::uint64_t summary_start = f.u64();
    const std::uint64_t summary_offset_start = f.u64();
    const std::uint32_t summary_crc = f.u32();
    const std::uint64_t footer_at = size - 8 - kFooterRecord;
    if (summary_start == 0) return make_error(ErrorCode::kMalformed, "the footer names no summary");
    if (summary_start < 17 || summary_start > footer_at ||
        (summary_offset_start != 0 && summary_offset_start < summary_start) ||
        summary_offset_start > footer_at)
      return make_error(ErrorCode::kMalformed, "the footer's summary offsets are outside the file");
    std::string summary;
    if (auto s = read_at(summary_start, footer_at - summary_start, summary); !s) return s;
    if (summary_crc != 0) {
      const std::uint32_t crc = crc32(std::string_view(tail).substr(0, 1 + 8 + 16), crc32(summary));
      if (crc != summary_crc) return make_error(ErrorCode::kMalformed, "the summary CRC does not match");
    }
    // The Data End record sits just before the summary.
    std::string data_end;
    if (auto s = read_at(summary_start - 13, 13, data_end); !s) return s;
    In de(data_end, path_ + ": Data End");
    if (de.u8() == io::kDataEnd && de.u64() == 4) {
      data_end_offset_ = summary_start - 13;
      data_crc_ = de.u32();
    }
    const std::string_view records = std::string_view(summary).substr(
        0, (summary_offset_start ? summary_offset_start : footer_at) - summary_start);
    bool have_stats = false;
    for_each_record(records, path_ + ": summary", [&](std::uint8_t op, std::string_view c, std::size_t at) {
      const std::string where = path_ + ": summary record at " + std::to_string(summary_start + at);
      switch (op) {
        case io::kSchema: {
          Schema s = parse_schema(c, where);
          if (s.id != 0) summary_.schemas[s.id] = std::move(s);
          break;
        }
        case io::kChannel: {
          Channel ch = parse_channel(c, where);
          summary_.channels[ch.id] = std::move(ch);
          break;
        }
        case io::kChunkIndex: summary_.chunk_indexes.push_back(parse_chunk_index(c, where)); break;
        case io::kStatistics:
          summary_.statistics = parse_statistics(c, where);
          have_stats = true;
          break;
        case io::kMetadataIndex: {
          In mi(c, where);
          const std::uint64_t off = mi.u64(), length = mi.u64();
          std::string m;
          if (length < 9 || !read_at(off, length, m))
            throw FormatError(where + ": metadata index points outside the file");
          In mr(m, where);
          if (mr.u8() != io::kMetadata)
            throw FormatError(where + ": metadata index does not point at a Metadata record");
          mr.u64();
          std::string name = mr.str();
          summary_.metadata[name] = mr.map_ss();
          break;
        }
        default: break;  // attachment indexes and future records: not needed here
      }
    });
    if (!have_stats) return make_error(ErrorCode::kMalformed, "the summary has no statistics");
    std::stable_sort(
        summary_.chunk_indexes.begin(), summary_.chunk_indexes.end(),
        [](const auto& a, const auto& b) { return a.message_start_time < b.message_start_time; });
  } catch (const FormatError& e) {
    return make_error(ErrorCode::kMalformed, e.what());
  }
  summary_.indexed = true;
  return {};
}

Status Reader::scan() {
  Statistics stats;
  std::uint64_t at = 17;
  {
    std::string h;
    if (auto s = read_at(9, 8, h); !s) return s;
    at = 17 + In(h, path_).u64();
  }
  auto count_message = [&](const Message& m) {
    if (stats.message_count == 0 || m.log_time < stats.message_start_time)
      stats.message_start_time = m.log_time;
    if (stats.message_count == 0 || m.log_time > stats.message_end_time) stats.message_end_time = m.log_time;
    ++stats.message_count;
    ++stats.channel_message_counts[m.channel_id];
  };
  try {
    while (at < summary_.file_size) {
      std::string head;
      if (summary_.file_size - at < 9 || !read_at(at, 9, head)) {
        summary_.warnings.push_back("a truncated record at byte " + std::to_string(at) + " was ignored");
        break;
      }
      In h(head, path_);
      const std::uint8_t op = h.u8();
      const std::uint64_t length = h.u64();
      if (length > summary_.file_size - at - 9) {
        summary_.warnings.push_back("a truncated record at byte " + std::to_string(at) + " was ignored");
        break;
      }
      const std::string where = path_ + ": record at " + std::to_string(at);
      if (op == io::kFooter) break;
      if (op == io::kDataEnd) {
        std::string c;
        if (auto s = read_at(at + 9, length, c); !s) return s;
        data_end_offset_ = at;
        data_crc_ = In(c, where).u32();
        break;
      }
      if (op == io::kChunk || op == io::kSchema || op == io::kChannel || op == io::kMessage ||
          op == io::kMetadata) {
        std::string c;
        if (auto s = read_at(at + 9, length, c); !s) return s;
        if (op == io::kSchema) {
          Schema s = parse_schema(c, where);
          if (s.id != 0) summary_.schemas[s.id] = std::move(s);
        } else if (op == io::kChannel) {
          Channel ch = parse_channel(c, where);
          summary_.channels[ch.id] = std::move(ch);
        } else if (op == io::kMessage) {
          loose_messages_.push_back(at);
          count_message(parse_message(c, where));
        } else if (op == io::kMetadata) {
          In m(c, where);
          std::string name = m.str();
          summary_.metadata[name] = m.map_ss();
        } else {
          In in(c, where);
          ChunkIndex ci;
          ci.message_start_time = in.u64();
          ci.message_end_time = in.u64();
          ci.uncompressed_size = in.u64();
          in.u32();
          ci.compression = in.str();
          ci.compressed_size = in.u64();
          ci.chunk_start_offset = at;
          ci.chunk_length = 9 + length;
          auto records = chunk_records(ci, true);
          if (!records) return records.error();
          for_each_record(*records, where, [&](std::uint8_t rop, std::string_view rc, std::size_t) {
            if (rop == io::kSchema) {
              Schema s = parse_schema(rc, where);
              if (s.id != 0) summary_.schemas[s.id] = std::move(s);
            } else if (rop == io::kChannel) {
              Channel ch = parse_channel(rc, where);
              summary_.channels[ch.id] = std::move(ch);
            } else if (rop == io::kMessage) {
              count_message(parse_message(rc, where));
            }
          });
          summary_.chunk_indexes.push_back(ci);
          ++stats.chunk_count;
        }
      }
      at += 9 + length;
    }
  } catch (const FormatError& e) {
    return make_error(ErrorCode::kMalformed, e.what());
  }
  stats.schema_count = static_cast<std::uint16_t>(summary_.schemas.size());
  stats.channel_count = static_cast<std::uint32_t>(summary_.channels.size());
  stats.metadata_count = static_cast<std::uint32_t>(summary_.metadata.size());
  summary_.statistics = stats;
  std::stable_sort(summary_.chunk_indexes.begin(), summary_.chunk_indexes.end(),
                   [](const auto& a, const auto& b) { return a.message_start_time < b.message_start_time; });
  return {};
}

namespace {

// Decompresses one zstd chunk into `out`, refusing more than `expected` bytes or a cut frame.
Status zstd_decompress_bounded(std::string_view compressed, std::uint64_t expected, const std::string& where,
                               std::string& out) {
  std::unique_ptr<ZSTD_DCtx, decltype(&ZSTD_freeDCtx)> ctx(ZSTD_createDCtx(), &ZSTD_freeDCtx);
  if (!ctx) return make_error(ErrorCode::kInternal, where + ": zstd: out of memory");
  std::string block(ZSTD_DStreamOutSize(), '\0');
  ZSTD_inBuffer in{compressed.data(), compressed.size(), 0};
  std::size_t last = 1;
  while (in.pos < in.size || last != 0) {
    ZSTD_outBuffer o{block.data(), block.size(), 0};
    last = ZSTD_decompressStream(ctx.get(), &o, &in);
    if (ZSTD_isError(last)) return make_error(ErrorCode::kMalformed, where + ": zstd: " + ZSTD_getErrorName(last));
    if (out.size() + o.pos > expected)
      return make_error(ErrorCode::kMalformed, where + ": decompresses to more than the record's " +
                                                   std::to_string(expected) + " bytes");
    out.append(block.data(), o.pos);
    if (in.pos == in.size && o.pos < o.size && last != 0)
      return make_error(ErrorCode::kMalformed, where + ": zstd: the compressed data is cut short");
  }
  if (out.size() != expected)
    return make_error(ErrorCode::kMalformed, where + ": decompressed size differs from the record's");
  return {};
}

}  // namespace

Result<std::string> Reader::chunk_records(const ChunkIndex& index, bool check_crc) const {
  std::string chunk;
  if (auto s = read_at(index.chunk_start_offset, index.chunk_length, chunk); !s) return s.error();
  const std::string where = path_ + ": chunk at " + std::to_string(index.chunk_start_offset);
  try {
    In in(chunk, where);
    if (in.u8() != io::kChunk) return make_error(ErrorCode::kMalformed, where + ": not a Chunk record");
    In c(in.bytes(in.u64()), where);
    c.u64();
    c.u64();
    const std::uint64_t uncompressed_size = c.u64();
    const std::uint32_t crc = c.u32();
    const std::string compression = c.str();
    const std::string_view records = c.bytes(c.u64());
    std::string out;
    if (compression.empty()) {
      out = std::string(records);
    } else if (compression == "zstd") {
      if (uncompressed_size > (std::uint64_t{1} << 34))
        return make_error(ErrorCode::kMalformed, where + ": implausible size");
      // Streamed, so memory follows what the data really decompresses to, never what the record
      // claims (a 100-byte file claiming 700 MB was found by tests/fuzz, fuzz_mcap).
      auto s = zstd_decompress_bounded(records, uncompressed_size, where, out);
      if (!s) return s.error();
    } else if (compression == "lz4") {
      // LZ4 cannot expand more than 255-fold: a larger claim is a lie, refused before any memory
      // is taken for it (the zstd case above streams for the same reason).
      if (uncompressed_size > records.size() * 255 + 64)
        return make_error(ErrorCode::kMalformed, where + ": implausible size");
      out.resize(uncompressed_size);
      if (auto error = lz4_frame_decompress(records, out))
        return make_error(ErrorCode::kMalformed, where + ": lz4: " + *error);
    } else {
      return make_error(ErrorCode::kInvalidArgument,
                        where + ": compression '" + compression + "' is not supported (zstd, lz4 or none)");
    }
    if (out.size() != uncompressed_size)
      return make_error(ErrorCode::kMalformed, where + ": size differs from the record's");
    if (check_crc && crc != 0 && crc32(out) != crc)
      return make_error(ErrorCode::kMalformed, where + ": CRC does not match");
    return out;
  } catch (const FormatError& e) {
    return make_error(ErrorCode::kMalformed, e.what());
  }
}

Status Reader::read_messages(const std::function<bool(const Channel&, const Message&)>& on_message,
                             const ReadOptions& options) {
  std::set<std::uint16_t> wanted;
  for (const auto& [id, ch] : summary_.channels) {
    if (options.topics.empty() ||
        std::find(options.topics.begin(), options.topics.end(), ch.topic) != options.topics.end())
      wanted.insert(id);
  }
  // A merge over chunks in start-time order: a message is handed out once no later chunk can
  // hold an earlier one (chunks of a live recording overlap little, so few wait).
  struct Pending {
    Message message;
    std::uint64_t order;
  };
  auto later = [](const Pending& a, const Pending& b) {
    return a.message.log_time != b.message.log_time ? a.message.log_time > b.message.log_time
                                                    : a.order > b.order;
  };
  std::priority_queue<Pending, std::vector<Pending>, decltype(later)> pending(later);
  std::uint64_t order = 0;
  bool stopped = false;
  auto emit_until = [&](std::uint64_t bound, bool all) {
    while (!stopped && !pending.empty() && (all || pending.top().message.log_time < bound)) {
      const Pending& p = pending.top();
      const auto ch = summary_.channels.find(p.message.channel_id);
      if (ch != summary_.channels.end() && !on_message(ch->second, p.message)) stopped = true;
      pending.pop();
    }
  };
  try {
    for (const std::uint64_t at : loose_messages_) {
      std::string head, c;
      if (auto s = read_at(at, 9, head); !s) return s;
      In h(head, path_);
      h.u8();
      if (auto s = read_at(at + 9, h.u64(), c); !s) return s;
      Message m = parse_message(c, path_ + ": message at " + std::to_string(at));
      if (wanted.count(m.channel_id)) pending.push({std::move(m), order++});
    }
    const auto& chunks = summary_.chunk_indexes;
    for (std::size_t i = 0; i < chunks.size() && !stopped; ++i) {
      const ChunkIndex& ci = chunks[i];
      bool relevant = ci.message_index_offsets.empty();
      for (const auto& [channel, off] : ci.message_index_offsets)
        relevant = relevant || wanted.count(channel) > 0;
      if (relevant) {
        auto records = chunk_records(ci, options.check_crcs);
        if (!records) return records.error();
        const std::string where = path_ + ": chunk at " + std::to_string(ci.chunk_start_offset);
        for_each_record(*records, where, [&](std::uint8_t op, std::string_view c, std::size_t) {
          if (op == io::kMessage) {
            Message m = parse_message(c, where);
            // The merge trusts each chunk's declared time range; a message outside it would come
            // out of order, so such a file is refused (found by tests/fuzz, fuzz_mcap).
            if (m.log_time < ci.message_start_time || m.log_time > ci.message_end_time) {
              throw FormatError(where + ": a message at log_time " + std::to_string(m.log_time) +
                                " lies outside the chunk's range [" + std::to_string(ci.message_start_time) +
                                ", " + std::to_string(ci.message_end_time) + "]");
            }
            if (wanted.count(m.channel_id)) pending.push({std::move(m), order++});
          }
        });
      }
      if (i + 1 < chunks.size()) emit_until(chunks[i + 1].message_start_time, false);
    }
    emit_until(0, true);
  } catch (const FormatError& e) {
    return make_error(ErrorCode::kMalformed, e.what());
  }
  return {};
}

Status Reader::verify() {
  if (data_end_offset_ != 0 && data_crc_ != 0) {
    std::uint32_t crc = 0;
    std::string block;
    for (std::uint64_t at = 0; at < data_end_offset_; at += block.size()) {
      const std::size_t n = static_cast<std::size_t>(std::min<std::uint64_t>(data_end_offset_ - at, 1 << 20));
      if (auto s = read_at(at, n, block); !s) return s;
      crc = crc32(block, crc);
    }
    if (crc != data_crc_)
      return make_error(ErrorCode::kMalformed, path_ + ": the data section CRC does not match");
  }
  for (const auto& ci : summary_.chunk_indexes) {
    auto records = chunk_records(ci, true);
    if (!records) return records.error();
  }
  return {};
}

}  // namespace nadine::recording::mcap
