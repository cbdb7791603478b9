// libFuzzer entry: the Nadine framed protocol parser (libs/servo_protocols), both directions of a
// custom body controller's line. Properties: a stream cut into arbitrary reads parses exactly as one
// read; a parsed frame encodes back to bytes that parse to the same frame; a Set Targets payload
// either parses to whole {id, target} entries or is refused.
#include "fuzz_support.h"
#include "nadine/servo_protocols/framed_protocol.h"

namespace {
using namespace nadine::servo;
using nadine::fuzz::violated;

bool same(const framed::Frame& a, const framed::Frame& b) {
  return a.type == b.type && a.seq == b.seq && a.payload == b.payload;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto [sizes, stream] = nadine::fuzz::split_input(data, size);
  const ByteView bytes(reinterpret_cast<const std::uint8_t*>(stream.data()), stream.size());

  framed::FrameParser whole;
  std::vector<framed::Frame> expected;
  whole.feed(bytes, expected);

  framed::FrameParser cut;
  std::vector<framed::Frame> got;
  for (auto piece : nadine::fuzz::pieces(stream, sizes)) {
    cut.feed(ByteView(reinterpret_cast<const std::uint8_t*>(piece.data()), piece.size()), got);
  }
  if (got.size() != expected.size()) violated("framed: cut stream parses a different number of frames");
  for (std::size_t i = 0; i < got.size(); ++i) {
    if (!same(got[i], expected[i])) violated("framed: cut stream parses a different frame");
  }
  if (cut.frames() != whole.frames() || cut.crc_errors() != whole.crc_errors() || cut.malformed() != whole.malformed()) {
    violated("framed: cut stream gives different counters");
  }

  for (const auto& f : expected) {
    auto again = framed::encode(f);
    if (!again.ok()) violated("framed: a parsed frame cannot be encoded");
    framed::FrameParser check;
    std::vector<framed::Frame> back;
    check.feed(*again, back);
    if (back.size() != 1 || !same(back[0], f)) violated("framed: frame does not round-trip");
    if (f.type == framed::kSetTargets) {
      if (auto targets = framed::parse_targets(f.payload); targets.ok() && targets->size() * 3 != f.payload.size()) {
        violated("framed: Set Targets parsed from a payload that is not whole entries");
      }
    }
  }
  return 0;
}
