#pragma once
// SHA-256 (FIPS 180-4) for index snapshot checksums and document content hashes.
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

#include "nadine/common/result.h"

namespace nadine::memory {

class Sha256 {
 public:
  Sha256();
  void update(const void* data, std::size_t size);
  std::string hex_digest();  // finishes the hash

 private:
  void block(const unsigned char* p);
  std::uint32_t state_[8];
  unsigned char buffer_[64];
  std::size_t buffered_ = 0;
  std::uint64_t total_bytes_ = 0;
};

std::string sha256_hex(std::string_view data);
Result<std::string> sha256_file(const std::filesystem::path& file);

}  // namespace nadine::memory
