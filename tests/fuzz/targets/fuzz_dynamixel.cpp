// libFuzzer entry: the DYNAMIXEL Protocol 2.0 packet parser (libs/servo_protocols), run by the
// bridge on status packets from the bus and by the simulator on instruction packets. Properties:
// a stream cut into arbitrary reads parses exactly as one read (packets and counters); a parsed
// packet encodes back (with stuffing and CRC) to bytes that parse to the same packet.
#include "fuzz_support.h"
#include "nadine/servo_protocols/dynamixel_protocol.h"

namespace {
using namespace nadine::servo;
using nadine::fuzz::violated;

bool same(const dynamixel::Packet& a, const dynamixel::Packet& b) {
  return a.id == b.id && a.instruction == b.instruction && a.error == b.error && a.params == b.params;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto [sizes, stream] = nadine::fuzz::split_input(data, size);
  const ByteView bytes(reinterpret_cast<const std::uint8_t*>(stream.data()), stream.size());

  dynamixel::PacketParser whole;
  std::vector<dynamixel::Packet> expected;
  whole.feed(bytes, expected);

  dynamixel::PacketParser cut;
  std::vector<dynamixel::Packet> got;
  for (auto piece : nadine::fuzz::pieces(stream, sizes)) {
    cut.feed(ByteView(reinterpret_cast<const std::uint8_t*>(piece.data()), piece.size()), got);
  }
  if (got.size() != expected.size()) violated("Dynamixel: cut stream parses a different number of packets");
  for (std::size_t i = 0; i < got.size(); ++i) {
    if (!same(got[i], expected[i])) violated("Dynamixel: cut stream parses a different packet");
  }
  if (cut.packets() != whole.packets() || cut.crc_errors() != whole.crc_errors() || cut.malformed() != whole.malformed()) {
    violated("Dynamixel: cut stream gives different counters");
  }

  for (const auto& p : expected) {
    const Bytes again = p.is_status() ? dynamixel::status_packet(p.id, p.error, p.params)
                                      : dynamixel::instruction_packet(p.id, p.instruction, p.params);
    dynamixel::PacketParser check;
    std::vector<dynamixel::Packet> back;
    check.feed(again, back);
    // A packet whose stuffed form would exceed the length field cannot be re-sent; it must then
    // not parse as something else.
    if (back.size() > 1 || (back.size() == 1 && !same(back[0], p))) violated("Dynamixel: packet does not round-trip");
  }
  return 0;
}
