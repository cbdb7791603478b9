#include <catch2/catch.hpp>
#include <fstream>
#include <nlohmann/json.hpp>

#include "nadine/memory/text_splitter.h"
#include "nadine/memory/utf8.h"

using namespace nadine::memory;

namespace {
nlohmann::json golden() {
  std::ifstream in(std::string(NADINE_SHARED_DIR) + "/data/splitter_golden_cases.json");
  REQUIRE(in.good());
  return nlohmann::json::parse(in);
}

std::vector<std::string> split_texts(std::size_t size, std::size_t overlap, const std::string& text) {
  auto splitter = TextSplitter::create({size, overlap});
  REQUIRE(splitter.ok());
  auto chunks = splitter->split(text);
  REQUIRE(chunks.ok());
  std::vector<std::string> out;
  for (auto& c : *chunks) out.push_back(c.text);
  return out;
}
}  // namespace

TEST_CASE("splitter reproduces every golden case: chunks, start indices and code-point lengths", "[splitter]") {
  const auto doc = golden();
  REQUIRE(doc["cases"].size() == 6);
  for (const auto& c : doc["cases"]) {
    DYNAMIC_SECTION(c["name"].get<std::string>()) {
      auto splitter = TextSplitter::create({c["chunk_size"].get<std::size_t>(), c["chunk_overlap"].get<std::size_t>()});
      REQUIRE(splitter.ok());
      auto chunks = splitter->split(c["text"].get<std::string>());
      REQUIRE(chunks.ok());
      REQUIRE(chunks->size() == c["chunks"].size());
      for (std::size_t i = 0; i < chunks->size(); ++i) {
        CHECK((*chunks)[i].text == c["chunks"][i].get<std::string>());
        CHECK((*chunks)[i].start_index == c["start_index"][i].get<std::size_t>());
        CHECK((*chunks)[i].length == c["lengths_codepoints"][i].get<std::size_t>());
      }
    }
  }
}

TEST_CASE("splitter: pieces longer than the overlap leave no overlap", "[splitter]") {
  CHECK(split_texts(10, 3, "one two three four five six seven eight nine ten") ==
        std::vector<std::string>{"one two", "three", "four five", "six seven", "eight", "nine ten"});
}

TEST_CASE("splitter: a long token falls back to single characters with overlap", "[splitter]") {
  CHECK(split_texts(8, 2, "abcdefghijklmnopqrstuvwxyz") ==
        std::vector<std::string>{"abcdefgh", "ghijklmn", "mnopqrst", "stuvwxyz"});
}

TEST_CASE("splitter counts code points, not bytes", "[splitter]") {
  const auto chunks = split_texts(12, 4, "héllo wörld ñandú café 東京 タワー robot");
  CHECK(chunks == std::vector<std::string>{"héllo wörld", "ñandú café", "東京 タワー", "タワー robot"});
  // "東京 タワー" is 6 code points but 16 bytes: a byte-counting port would have split it.
  CHECK(decode_utf8(chunks[2])->size() == 6);
}

TEST_CASE("splitter: paper section gives 7 chunks of the documented sizes", "[splitter]") {
  const auto doc = golden();
  const auto& c = doc["cases"][0];
  auto splitter = TextSplitter::create({1000, 200});
  auto chunks = splitter->split(c["text"].get<std::string>());
  REQUIRE(chunks.ok());
  std::vector<std::size_t> lengths;
  for (auto& ch : *chunks) lengths.push_back(ch.length);
  CHECK(lengths == std::vector<std::size_t>{932, 626, 896, 185, 830, 989, 673});
  for (auto& ch : *chunks) CHECK(ch.length <= 1000);
}

TEST_CASE("splitter refuses an overlap larger than the chunk size", "[splitter]") {
  auto bad = TextSplitter::create({100, 200});
  REQUIRE_FALSE(bad.ok());
  CHECK(bad.error().message.find("chunk_overlap") != std::string::npos);
}

TEST_CASE("splitter rejects invalid UTF-8 naming the byte offset", "[splitter]") {
  auto splitter = TextSplitter::create({100, 10});
  auto r = splitter->split(std::string("abc\xff" "def"));
  REQUIRE_FALSE(r.ok());
  CHECK(r.error().message.find("byte offset 3") != std::string::npos);
  auto truncated = splitter->split(std::string("ok \xe6\x9d"));
  REQUIRE_FALSE(truncated.ok());
  CHECK(truncated.error().message.find("byte offset 3") != std::string::npos);
}

TEST_CASE("splitter drops whitespace-only chunks", "[splitter]") {
  CHECK(split_texts(10, 2, "   \n\n  \n ").empty());
  CHECK(split_texts(10, 2, "").empty());
}
