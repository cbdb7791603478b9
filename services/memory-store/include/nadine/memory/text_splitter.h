#pragma once
// A port of LangChain's RecursiveCharacterTextSplitter (keep_separator="start", strip_whitespace,
// non-regex separators), with every length counted in Unicode code points like Python's len().
// specs/memory.md section 2; the golden cases in shared/data/splitter_golden_cases.json.
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "nadine/common/result.h"

namespace nadine::memory {

struct TextChunk {
  std::string text;          // UTF-8
  std::size_t start_index;   // in code points, as LangChain's add_start_index computes it
  std::size_t length;        // in code points
};

class TextSplitter {
 public:
  struct Options {
    std::size_t chunk_size = 1000;
    std::size_t chunk_overlap = 200;
    std::vector<std::u32string> separators = {U"\n\n", U"\n", U" ", U""};
  };

  // chunk_overlap > chunk_size or chunk_size == 0 is a configuration error.
  static Result<TextSplitter> create(Options options);

  // Invalid UTF-8 is an error naming the byte offset.
  Result<std::vector<TextChunk>> split(std::string_view utf8_text) const;
  std::vector<std::u32string> split_code_points(const std::u32string& text) const;

  const Options& options() const { return options_; }

 private:
  explicit TextSplitter(Options options) : options_(std::move(options)) {}
  void split_recursive(const std::u32string& text, std::size_t first_separator,
                       std::vector<std::u32string>& out) const;
  void merge(const std::vector<std::u32string>& pieces, std::vector<std::u32string>& out) const;

  Options options_;
};

}  // namespace nadine::memory
