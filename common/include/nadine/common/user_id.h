#pragma once
// The bound on user ids, the same on every topic and RPC that carries one (idl/dds/nadine.idl:
// `string<64>`; the gRPC contracts check it at the handlers). 64 bytes hold a UUID (36), a badge
// number, an account name or a URN; a longer id is refused with an error, never cut, because two
// ids cut to one prefix would share one person's memories.
#include <cstddef>
#include <string_view>

namespace nadine {

constexpr std::size_t kMaxUserIdBytes = 64;

// True for an id that fits every contract: at most kMaxUserIdBytes bytes (empty = unknown).
constexpr bool fits_user_id(std::string_view id) { return id.size() <= kMaxUserIdBytes; }

}  // namespace nadine
