#pragma once
// EngineState as JSON, so the service can continue where it stopped (spec §10: mood, default
// mood, every entry with its decay counter and the next tick time, together). Doubles are written
// in shortest round-trip form, so a reloaded engine continues bit-identically.
#include <filesystem>
#include <string>

#include "nadine/affect/affect_engine.h"
#include "nadine/common/result.h"

namespace nadine::affect {

// `settings_hash` names the model that produced the state; loading checks it.
std::string serialize_state(const EngineState& state, const std::string& settings_hash);
// Rejects malformed text and a state written under other model settings (kRejected).
Result<EngineState> parse_state(const std::string& text, const std::string& expected_settings_hash);

// Writes atomically (a temporary file, then rename), so a crash never leaves half a state.
Status save_state_file(const std::filesystem::path& file, const EngineState& state,
                       const std::string& settings_hash);
Result<EngineState> load_state_file(const std::filesystem::path& file,
                                    const std::string& expected_settings_hash);

}  // namespace nadine::affect
