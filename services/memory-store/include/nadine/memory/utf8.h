#pragma once
// UTF-8 <-> code points. Lengths in the memory store are Unicode code points (Python's len), so
// text is decoded once, split in code points, and re-encoded.
#include <string>
#include <string_view>

#include "nadine/common/result.h"

namespace nadine::memory {

// Decodes UTF-8; invalid input (bad lead byte, truncated or overlong sequence, surrogate, > U+10FFFF)
// is an error naming the byte offset.
Result<std::u32string> decode_utf8(std::string_view text);
std::string encode_utf8(std::u32string_view text);
void append_utf8(std::string& out, char32_t cp);

}  // namespace nadine::memory
