// The MCAP writer and reader against each other and against the byte layout of the spec; the
// official TypeScript reader checks the same files in tools/spy/test (mcap_npm_*).
#include "nadine/recording/mcap.h"

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <random>

using namespace nadine;
namespace mcap = nadine::recording::mcap;

namespace {

std::string scratch(const std::string& name) {
  const auto dir = std::filesystem::path(NADINE_BINARY_DIR) / "recording_test";
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void spit(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

struct Written {
  std::uint16_t channel;
  std::uint64_t log_time, publish_time;
  std::string data;
};

// Two channels interleaved, with log times slightly out of order (as a recorder's threads deliver).
std::vector<Written> write_sample(const std::string& path, mcap::Compression compression,
                                  std::size_t chunk_size, int count) {
  mcap::WriterOptions options;
  options.compression = compression;
  options.chunk_size = chunk_size;
  auto writer = mcap::Writer::open(path, options).value();
  const auto schema = writer->add_schema("nadine::Utterance", "omgidl",
                                         "module nadine { struct Utterance { string text; }; };");
  const auto talk = writer->add_channel(schema, "perception/utterance", "cdr", {{"qos", "reliable"}}).value();
  const auto beat = writer->add_channel(0, "system/heartbeat", "json").value();
  std::mt19937 random(7);
  std::vector<Written> written;
  for (int i = 0; i < count; ++i) {
    const std::uint16_t ch = i % 3 == 0 ? beat : talk;
    const std::uint64_t t = 1'700'000'000'000'000'000ULL + i * 1000 + (random() % 1500);
    std::string data = "message " + std::to_string(i) + std::string(random() % 200, 'x');
    REQUIRE(writer->write(ch, t, t - 5000, data));
    written.push_back({ch, t, t - 5000, data});
  }
  REQUIRE(writer->add_metadata("nadine", {{"domain", "0"}, {"robot", "nadine"}}));
  REQUIRE(writer->close());
  std::stable_sort(written.begin(), written.end(),
                   [](const auto& a, const auto& b) { return a.log_time < b.log_time; });
  return written;
}

std::vector<mcap::Message> read_all(mcap::Reader& reader, mcap::ReadOptions options = {}) {
  std::vector<mcap::Message> got;
  const auto status = reader.read_messages(
      [&](const mcap::Channel&, const mcap::Message& m) {
        got.push_back(m);
        return true;
      },
      options);
  REQUIRE(status.ok());
  return got;
}

}  // namespace

TEST_CASE("an MCAP recording reads back whole, in log time order, through its summary") {
  for (const auto compression :
       {mcap::Compression::kZstd, mcap::Compression::kLz4, mcap::Compression::kNone}) {
    const std::string name(mcap::compression_name(compression));
    INFO("compression '" << name << "'");
    const std::string path = scratch((name.empty() ? "plain" : name) + ".mcap");
    const auto written = write_sample(path, compression, 4096, 600);
    auto reader = mcap::Reader::open(path).value();
    const auto& summary = reader->summary();
    CHECK(summary.indexed);
    CHECK(summary.warnings.empty());
    CHECK(summary.library == "nadine-recording");
    REQUIRE(summary.statistics.has_value());
    CHECK(summary.statistics->message_count == 600);
    CHECK(summary.statistics->channel_message_counts.at(2) == 200);
    CHECK(summary.statistics->channel_message_counts.at(1) == 400);
    CHECK(summary.statistics->chunk_count == summary.chunk_indexes.size());
    CHECK(summary.chunk_indexes.size() > 10);  // 4 KiB chunks
    CHECK(summary.statistics->message_start_time == written.front().log_time);
    CHECK(summary.statistics->message_end_time == written.back().log_time);
    REQUIRE(summary.schemas.size() == 1);
    CHECK(summary.schemas.at(1).encoding == "omgidl");
    CHECK(summary.channels.at(1).topic == "perception/utterance");
    CHECK(summary.channels.at(1).metadata.at("qos") == "reliable");
    CHECK(summary.channels.at(2).schema_id == 0);
    CHECK(summary.metadata.at("nadine").at("robot") == "nadine");
    for (const auto& ci : summary.chunk_indexes) {
      CHECK(ci.compression == name);
      if (compression != mcap::Compression::kNone) CHECK(ci.compressed_size < ci.uncompressed_size);
      CHECK_FALSE(ci.message_index_offsets.empty());
    }
    CHECK(reader->verify().ok());
    const auto got = read_all(*reader);
    REQUIRE(got.size() == written.size());
    for (std::size_t i = 0; i < got.size(); ++i) {
      CHECK(got[i].log_time == written[i].log_time);
      CHECK(got[i].publish_time == written[i].publish_time);
      CHECK(got[i].channel_id == written[i].channel);
      CHECK(got[i].data == written[i].data);
      CHECK(got[i].sequence != 0);
    }
  }
}

TEST_CASE("the file has the spec's frame: magic, header, data end, summary offsets, footer") {
  const std::string path = scratch("layout.mcap");
  write_sample(path, mcap::Compression::kZstd, 1 << 20, 10);
  const std::string bytes = slurp(path);
  const std::string magic("\x89MCAP0\r\n", 8);
  CHECK(bytes.substr(0, 8) == magic);
  CHECK(bytes.substr(bytes.size() - 8) == magic);
  CHECK(bytes[8] == 0x01);  // Header
  const std::size_t footer = bytes.size() - 8 - 29;
  CHECK(bytes[footer] == 0x02);
  auto u64 = [&](std::size_t at) {
    std::uint64_t v = 0;
    for (int i = 0; i < 8; ++i)
      v |= static_cast<std::uint64_t>(static_cast<unsigned char>(bytes[at + i])) << (8 * i);
    return v;
  };
  CHECK(u64(footer + 1) == 20);
  const std::uint64_t summary_start = u64(footer + 9);
  const std::uint64_t summary_offset_start = u64(footer + 17);
  CHECK(bytes[summary_start - 13] == 0x0F);  // Data End just before the summary
  CHECK(bytes[summary_offset_start] == 0x0E);
  // Data End holds the CRC of everything before it; the footer that of the summary.
  std::uint32_t data_crc = 0;
  for (int i = 0; i < 4; ++i)
    data_crc |= static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[summary_start - 4 + i]))
                << (8 * i);
  CHECK(data_crc == mcap::crc32(std::string_view(bytes).substr(0, summary_start - 13)));
  std::uint32_t summary_crc = 0;
  for (int i = 0; i < 4; ++i)
    summary_crc |= static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[footer + 25 + i])) << (8 * i);
  CHECK(summary_crc ==
        mcap::crc32(std::string_view(bytes).substr(summary_start, footer + 25 - summary_start)));
  CHECK(mcap::crc32("123456789") == 0xCBF43926u);  // the CRC-32 check value
}

TEST_CASE("lz4 chunks are LZ4 frames; a damaged frame is refused with where it is") {
  CHECK(mcap::parse_compression("lz4") == mcap::Compression::kLz4);
  CHECK(mcap::parse_compression("zstd") == mcap::Compression::kZstd);
  CHECK(mcap::parse_compression("none") == mcap::Compression::kNone);
  CHECK_FALSE(mcap::parse_compression("gzip").has_value());
  const std::string path = scratch("lz4_frames.mcap");
  write_sample(path, mcap::Compression::kLz4, 4096, 200);
  std::string bytes = slurp(path);
  auto reader0 = mcap::Reader::open(path).value();
  const auto chunks = reader0->summary().chunk_indexes;
  REQUIRE(chunks.size() > 2);
  for (const auto& ci : chunks) {
    // The records start after opcode, length, start/end time, size, CRC, "lz4" and its length.
    const std::size_t records = ci.chunk_start_offset + 1 + 8 + 8 + 8 + 8 + 4 + 4 + 3 + 8;
    CHECK(bytes.substr(records, 4) == std::string("\x04\x22\x4d\x18", 4));  // the LZ4 frame magic
  }
  // A byte inside the second chunk's compressed blocks: LZ4 or the CRC finds it, never silently.
  const auto& second = chunks.at(1);
  bytes[second.chunk_start_offset + second.chunk_length / 2] ^= 0x5A;
  spit(path, bytes);
  auto reader = mcap::Reader::open(path).value();
  const auto verified = reader->verify();
  REQUIRE_FALSE(verified.ok());
  CHECK(verified.error().code == ErrorCode::kMalformed);
  CHECK(verified.error().message.find("chunk at " + std::to_string(second.chunk_start_offset)) !=
        std::string::npos);
}

TEST_CASE("a recording cut short in an lz4 chunk gives every complete chunk") {
  const std::string path = scratch("lz4_whole.mcap");
  write_sample(path, mcap::Compression::kLz4, 4096, 400);
  auto whole = mcap::Reader::open(path).value();
  const auto& chunks = whole->summary().chunk_indexes;
  REQUIRE(chunks.size() > 3);
  const auto& third = chunks.at(2);
  const std::string cut_path = scratch("lz4_cut.mcap");
  spit(cut_path, slurp(path).substr(0, third.chunk_start_offset + third.chunk_length - 3));
  auto reader = mcap::Reader::open(cut_path).value();
  CHECK_FALSE(reader->summary().indexed);
  CHECK(reader->summary().chunk_indexes.size() == 2);
  const auto got = read_all(*reader);
  CHECK(got.size() == reader->summary().statistics->message_count);
  CHECK_FALSE(got.empty());
}

TEST_CASE("a topic filter reads only that channel's chunks and messages") {
  const std::string path = scratch("filter.mcap");
  write_sample(path, mcap::Compression::kZstd, 2048, 300);
  auto reader = mcap::Reader::open(path).value();
  mcap::ReadOptions only;
  only.topics = {"system/heartbeat"};
  const auto got = read_all(*reader, only);
  CHECK(got.size() == 100);
  for (const auto& m : got) CHECK(m.channel_id == 2);
}

TEST_CASE("a damaged chunk is found by its CRC, and the error says where") {
  const std::string path = scratch("damaged.mcap");
  write_sample(path, mcap::Compression::kNone, 4096, 200);
  std::string bytes = slurp(path);
  auto reader0 = mcap::Reader::open(path).value();
  const auto& ci = reader0->summary().chunk_indexes.at(1);
  bytes[ci.chunk_start_offset + ci.chunk_length - 10] ^= 0x40;  // a message byte inside the second chunk
  spit(path, bytes);
  auto reader = mcap::Reader::open(path).value();
  const auto verified = reader->verify();
  REQUIRE_FALSE(verified.ok());
  CHECK(verified.error().code == ErrorCode::kMalformed);
  CHECK(verified.error().message.find("CRC") != std::string::npos);
  const auto read = reader->read_messages([](const auto&, const auto&) { return true; });
  REQUIRE_FALSE(read.ok());
  CHECK(read.error().message.find("chunk at " + std::to_string(ci.chunk_start_offset)) != std::string::npos);
}

TEST_CASE("a recording cut short (never closed) still gives every complete chunk") {
  const std::string path = scratch("whole.mcap");
  const auto written = write_sample(path, mcap::Compression::kZstd, 4096, 400);
  auto whole = mcap::Reader::open(path).value();
  const auto& chunks = whole->summary().chunk_indexes;
  REQUIRE(chunks.size() > 3);
  // Cut in the middle of the fourth chunk: what a crash or a full disk leaves.
  const auto& fourth = chunks.at(3);
  std::uint64_t expected = 0;
  const std::string cut = slurp(path).substr(0, fourth.chunk_start_offset + fourth.chunk_length / 2);
  const std::string cut_path = scratch("cut.mcap");
  spit(cut_path, cut);
  auto reader = mcap::Reader::open(cut_path).value();
  CHECK_FALSE(reader->summary().indexed);
  REQUIRE_FALSE(reader->summary().warnings.empty());
  CHECK(reader->summary().chunk_indexes.size() == 3);
  CHECK(reader->summary().channels.size() == 2);
  REQUIRE(reader->summary().statistics.has_value());
  expected = reader->summary().statistics->message_count;
  CHECK(expected > 0);
  CHECK(expected < 400);
  const auto got = read_all(*reader);
  CHECK(got.size() == expected);
  for (std::size_t i = 1; i < got.size(); ++i) CHECK(got[i - 1].log_time <= got[i].log_time);
}

TEST_CASE("what is not MCAP is refused with a clear error") {
  const std::string path = scratch("not.mcap");
  spit(path, "{\"nadine_recording\":1}\n");
  auto r = mcap::Reader::open(path);
  REQUIRE_FALSE(r.ok());
  CHECK(r.error().code == ErrorCode::kMalformed);
  CHECK(r.error().message.find("not an MCAP file") != std::string::npos);
  CHECK(mcap::Reader::open(scratch("nowhere.mcap")).error().code == ErrorCode::kIo);
  auto writer = mcap::Writer::open(scratch("ids.mcap")).value();
  CHECK_FALSE(writer->write(3, 1, 1, "x").ok());         // no such channel
  CHECK_FALSE(writer->add_channel(9, "t", "cdr").ok());  // no such schema
}

TEST_CASE("an empty recording is valid: header, summary, footer") {
  const std::string path = scratch("empty.mcap");
  REQUIRE(mcap::Writer::open(path).value()->close());
  auto reader = mcap::Reader::open(path).value();
  CHECK(reader->summary().indexed);
  CHECK(reader->summary().statistics->message_count == 0);
  CHECK(read_all(*reader).empty());
  CHECK(reader->verify().ok());
}

namespace {
void put_u64_at(std::string& bytes, std::uint64_t at, std::uint64_t value) {
  for (int i = 0; i < 8; ++i) bytes[at + i] = static_cast<char>((value >> (8 * i)) & 0xFF);
}
}  // namespace

TEST_CASE("a chunk whose messages lie outside its declared time range is refused, not read out of order") {
  // Found by tests/fuzz (fuzz_mcap): the merge trusted the range and handed messages out of order.
  const std::string path = scratch("lying_range.mcap");
  write_sample(path, mcap::Compression::kNone, 4096, 200);
  auto whole = mcap::Reader::open(path).value();
  const auto chunks = whole->summary().chunk_indexes;
  REQUIRE(chunks.size() > 4);
  // Unclosed (no summary), so the reader scans the Chunk records; the second one claims a range
  // after every message of the file.
  std::string bytes = slurp(path).substr(0, chunks[3].chunk_start_offset + chunks[3].chunk_length);
  const std::uint64_t late = chunks[3].message_end_time + 1000;
  put_u64_at(bytes, chunks[1].chunk_start_offset + 9, late);        // message_start_time
  put_u64_at(bytes, chunks[1].chunk_start_offset + 17, late + 10);  // message_end_time
  const std::string lying = scratch("lying_range_cut.mcap");
  spit(lying, bytes);
  auto reader = mcap::Reader::open(lying).value();
  const auto read = reader->read_messages([](const auto&, const auto&) { return true; });
  REQUIRE_FALSE(read.ok());
  CHECK(read.error().code == ErrorCode::kMalformed);
  CHECK(read.error().message.find("outside the chunk's range") != std::string::npos);
  CHECK(read.error().message.find("chunk at " + std::to_string(chunks[1].chunk_start_offset)) != std::string::npos);
}

TEST_CASE("a zstd chunk claiming more than it decompresses to is refused with its offset") {
  // Found by tests/fuzz (fuzz_mcap): the claimed size was allocated before decompressing.
  const std::string path = scratch("claimed_size.mcap");
  write_sample(path, mcap::Compression::kZstd, 4096, 100);
  auto whole = mcap::Reader::open(path).value();
  const auto chunk = whole->summary().chunk_indexes.at(0);
  for (const std::uint64_t claim : {chunk.uncompressed_size + 1, chunk.uncompressed_size - 1,
                                    std::uint64_t{700'000'000}}) {
    std::string bytes = slurp(path);
    put_u64_at(bytes, chunk.chunk_start_offset + 25, claim);  // the Chunk record's uncompressed_size
    const std::string bad = scratch("claimed_size_bad.mcap");
    spit(bad, bytes);
    auto reader = mcap::Reader::open(bad).value();
    const auto read = reader->read_messages([](const auto&, const auto&) { return true; });
    REQUIRE_FALSE(read.ok());
    CHECK(read.error().code == ErrorCode::kMalformed);
    CHECK(read.error().message.find("chunk at " + std::to_string(chunk.chunk_start_offset)) != std::string::npos);
  }
}
