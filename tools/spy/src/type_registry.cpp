#include "nadine/spy/type_registry.h"

#include <span>
#include <stdexcept>

#include "nadine/text/base64.h"

namespace nadine::spy {

const TypeEntry* find_type(const std::string& type_name) {
  for (const TypeEntry& e : topic_types()) {
    if (type_name == e.type_name) return &e;
  }
  return nullptr;
}

// libs/text's base64 (RFC 4648): the generated JSON conversions write and read `sequence<octet>`
// fields with it. A sample whose bytes are not base64 is refused (the caller names the topic).
std::string encode_base64(const unsigned char* data, std::size_t size) {
  return text::encode_base64(std::span<const std::uint8_t>(data, size));
}

std::string decode_base64(const std::string& encoded) {
  auto bytes = text::decode_base64(encoded);
  if (!bytes) throw std::invalid_argument("base64: " + bytes.error().message);
  return std::move(*bytes);
}

}  // namespace nadine::spy
