// libFuzzer entry: the Pololu Maestro decoder (libs/servo_protocols), the device side that the
// simulator runs on whatever the bridge, or line noise, puts on the serial line. The first byte
// picks the framing (compact or Pololu, CRC-7 or not, device number). Properties: bytes cut into
// arbitrary reads decode exactly as in one read (same commands, error bits and counters); every
// value is a 14-bit quantity; a decoded Set Target encodes back to a packet that decodes the same.
#include "fuzz_support.h"
#include "nadine/servo_protocols/maestro_protocol.h"

namespace {
using namespace nadine::servo;
using nadine::fuzz::violated;

bool same(const maestro::Command& a, const maestro::Command& b) {
  return a.command == b.command && a.channel == b.channel && a.value == b.value && a.values == b.values &&
         a.mini_ssc == b.mini_ssc;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  maestro::Framing framing;
  framing.pololu = data[0] & 1;
  framing.crc = data[0] & 2;
  framing.device = (data[0] & 4) ? maestro::kDefaultDeviceNumber : (data[0] >> 3);
  const auto [sizes, stream] = nadine::fuzz::split_input(data + 1, size - 1);
  const ByteView bytes(reinterpret_cast<const std::uint8_t*>(stream.data()), stream.size());

  maestro::Decoder whole(framing);
  std::vector<maestro::Command> expected;
  whole.feed(bytes, expected);

  maestro::Decoder cut(framing);
  std::vector<maestro::Command> got;
  for (auto piece : nadine::fuzz::pieces(stream, sizes)) {
    cut.feed(ByteView(reinterpret_cast<const std::uint8_t*>(piece.data()), piece.size()), got);
  }
  if (got.size() != expected.size()) violated("Maestro: cut stream decodes a different number of commands");
  for (std::size_t i = 0; i < got.size(); ++i) {
    if (!same(got[i], expected[i])) violated("Maestro: cut stream decodes a different command");
  }
  if (cut.errors() != whole.errors() || cut.packets() != whole.packets() || cut.rejected() != whole.rejected()) {
    violated("Maestro: cut stream gives different error bits or counters");
  }

  for (const auto& c : expected) {
    if (c.value < 0 || c.value > maestro::kMaxValue) violated("Maestro: value outside 14 bits");
    for (int v : c.values) if (v < 0 || v > maestro::kMaxValue) violated("Maestro: multiple-target value outside 14 bits");
    if (c.command == maestro::kSetTarget && !c.mini_ssc && c.channel < maestro::kMaxChannels) {
      Bytes again;
      if (!maestro::append_set_target(again, c.channel, c.value, framing).ok()) violated("Maestro: re-encoding refused");
      maestro::Decoder check(framing);
      std::vector<maestro::Command> back;
      check.feed(again, back);
      if (back.size() != 1 || !same(back[0], c)) violated("Maestro: Set Target does not round-trip");
    }
  }
  return 0;
}
