#pragma once
// Reads the recorded API fixtures of ../shared/data/fixtures.
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace nadine::llm::testing {

inline std::string fixture(const std::string& name) {
  const std::string path = std::string(NADINE_SHARED_DIR) + "/data/fixtures/" + name;
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("missing fixture " + path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// Cuts `text` into random pieces of 1..max_piece bytes (seeded), to split lines anywhere.
inline std::vector<std::string> random_pieces(const std::string& text, unsigned seed, std::size_t max_piece = 17) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<std::size_t> size(1, max_piece);
  std::vector<std::string> out;
  for (std::size_t at = 0; at < text.size();) {
    const std::size_t n = std::min(size(rng), text.size() - at);
    out.push_back(text.substr(at, n));
    at += n;
  }
  return out;
}

}  // namespace nadine::llm::testing
