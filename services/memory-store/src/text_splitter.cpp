#include "nadine/memory/text_splitter.h"

#include <deque>

#include "nadine/memory/utf8.h"

namespace nadine::memory {
namespace {

// Python's str.isspace() for the code points that occur in practice.
bool is_python_space(char32_t c) {
  return (c >= 0x09 && c <= 0x0D) || (c >= 0x1C && c <= 0x20) || c == 0x85 || c == 0xA0 || c == 0x1680 ||
         (c >= 0x2000 && c <= 0x200A) || c == 0x2028 || c == 0x2029 || c == 0x202F || c == 0x205F ||
         c == 0x3000;
}

std::u32string strip(const std::u32string& s) {
  std::size_t b = 0;
  std::size_t e = s.size();
  while (b < e && is_python_space(s[b])) ++b;
  while (e > b && is_python_space(s[e - 1])) --e;
  return s.substr(b, e - b);
}

// re.split with a captured literal separator and keep_separator="start": the text before the first
// separator, then separator + text for every later piece; empty pieces dropped.
std::vector<std::u32string> split_keep_start(const std::u32string& text, const std::u32string& sep) {
  std::vector<std::u32string> pieces;
  if (sep.empty()) {
    for (char32_t c : text) pieces.emplace_back(1, c);
    return pieces;
  }
  std::size_t pos = text.find(sep);
  pieces.push_back(text.substr(0, pos));
  while (pos != std::u32string::npos) {
    const std::size_t next = text.find(sep, pos + sep.size());
    pieces.push_back(text.substr(pos, next == std::u32string::npos ? std::u32string::npos : next - pos));
    pos = next;
  }
  std::vector<std::u32string> kept;
  for (auto& p : pieces)
    if (!p.empty()) kept.push_back(std::move(p));
  return kept;
}

}  // namespace

Result<TextSplitter> TextSplitter::create(Options options) {
  if (options.chunk_size == 0) return make_error(ErrorCode::kInvalidArgument, "chunk_size must be positive");
  if (options.chunk_overlap > options.chunk_size) {
    return make_error(ErrorCode::kInvalidArgument,
                      "chunk_overlap (" + std::to_string(options.chunk_overlap) + ") is larger than chunk_size (" +
                          std::to_string(options.chunk_size) + ")");
  }
  if (options.separators.empty()) options.separators = {U""};
  return TextSplitter(std::move(options));
}

void TextSplitter::merge(const std::vector<std::u32string>& pieces, std::vector<std::u32string>& out) const {
  const std::size_t size = options_.chunk_size;
  const std::size_t overlap = options_.chunk_overlap;
  std::deque<const std::u32string*> current;
  std::size_t total = 0;
  auto emit = [&] {
    std::u32string joined;
    for (const auto* p : current) joined += *p;
    std::u32string trimmed = strip(joined);
    if (!trimmed.empty()) out.push_back(std::move(trimmed));
  };
  for (const auto& piece : pieces) {
    const std::size_t len = piece.size();
    if (total + len > size) {
      if (!current.empty()) {
        emit();
        while (total > overlap || (total + len > size && total > 0)) {
          total -= current.front()->size();
          current.pop_front();
        }
      }
    }
    current.push_back(&piece);
    total += len;
  }
  if (!current.empty()) emit();
}

void TextSplitter::split_recursive(const std::u32string& text, std::size_t first_separator,
                                   std::vector<std::u32string>& out) const {
  const auto& seps = options_.separators;
  std::size_t chosen = seps.size() - 1;
  std::size_t next_first = seps.size();  // no separators left for recursion
  for (std::size_t i = first_separator; i < seps.size(); ++i) {
    if (seps[i].empty()) {
      chosen = i;
      break;
    }
    if (text.find(seps[i]) != std::u32string::npos) {
      chosen = i;
      next_first = i + 1;
      break;
    }
  }
  const std::vector<std::u32string> pieces = split_keep_start(text, seps[chosen]);
  std::vector<std::u32string> good;
  for (const auto& piece : pieces) {
    if (piece.size() < options_.chunk_size) {
      good.push_back(piece);
      continue;
    }
    if (!good.empty()) {
      merge(good, out);
      good.clear();
    }
    if (next_first >= seps.size()) {
      out.push_back(piece);
    } else {
      split_recursive(piece, next_first, out);
    }
  }
  if (!good.empty()) merge(good, out);
}

std::vector<std::u32string> TextSplitter::split_code_points(const std::u32string& text) const {
  std::vector<std::u32string> out;
  split_recursive(text, 0, out);
  return out;
}

Result<std::vector<TextChunk>> TextSplitter::split(std::string_view utf8_text) const {
  auto decoded = decode_utf8(utf8_text);
  if (!decoded) return decoded.error();
  const std::u32string& text = *decoded;
  std::vector<TextChunk> chunks;
  std::size_t index = 0;
  std::size_t previous_len = 0;
  for (auto& piece : split_code_points(text)) {
    const long long offset = static_cast<long long>(index) + static_cast<long long>(previous_len) -
                             static_cast<long long>(options_.chunk_overlap);
    const std::size_t found = text.find(piece, static_cast<std::size_t>(std::max(0LL, offset)));
    index = found == std::u32string::npos ? 0 : found;
    previous_len = piece.size();
    chunks.push_back(TextChunk{encode_utf8(piece), index, piece.size()});
  }
  return chunks;
}

}  // namespace nadine::memory
