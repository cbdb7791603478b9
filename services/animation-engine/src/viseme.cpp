#include "nadine/animation/viseme.h"

#include <nadine/common/log.h>

#include <algorithm>
#include <cctype>
#include <mutex>
#include <set>
#include <unordered_map>

namespace nadine::animation {
namespace {

constexpr const char* kVisemeNames[kVisemeCount] = {"sil", "PP", "FF", "TH", "DD", "kk", "CH", "SS",
                                                    "nn",  "RR", "aa", "E",  "ih", "oh", "ou"};

using V = Viseme;

PhonemeMapping one(V v, int sapi, bool vowel = false, float weight = 1.0f) {
  PhonemeMapping m;
  m.targets = {VisemeTarget{v, 1.0f, weight, sapi}};
  m.vowel = vowel;
  m.sapi_id = sapi;
  return m;
}

PhonemeMapping two(V a, int sapi_a, V b, int sapi_b, float weight_b = 1.0f) {
  PhonemeMapping m;
  m.targets = {VisemeTarget{a, 0.6f, 1.0f, sapi_a}, VisemeTarget{b, 0.4f, weight_b, sapi_b}};
  m.vowel = true;
  m.sapi_id = sapi_a;
  return m;
}

PhonemeMapping rule(PhonemeRule r, int sapi) {
  PhonemeMapping m;
  m.rule = r;
  m.sapi_id = sapi;
  return m;
}

// The table of expression.md §3, keyed by espeak-ng 1.51 en-us mnemonic.
const std::unordered_map<std::string, PhonemeMapping>& mnemonic_table() {
  static const std::unordered_map<std::string, PhonemeMapping> table = [] {
    std::unordered_map<std::string, PhonemeMapping> t;
    for (const char* n : {"_", "_:", ";", ""}) t[n] = one(V::kSil, 0);
    for (const char* n : {"p", "b", "m"}) t[n] = one(V::kPP, 21);
    for (const char* n : {"f", "v"}) t[n] = one(V::kFF, 18);
    for (const char* n : {"T", "D"}) t[n] = one(V::kTH, 17);
    for (const char* n : {"t", "d", "t2", "t#"}) t[n] = one(V::kDD, 19);
    for (const char* n : {"n", "n-"}) t[n] = one(V::kNN, 19);
    for (const char* n : {"l", "@L"}) t[n] = one(V::kNN, 14);
    for (const char* n : {"k", "g", "N"}) t[n] = one(V::kKK, 20);
    for (const char* n : {"tS", "dZ", "S", "Z"}) t[n] = one(V::kCH, 16);
    for (const char* n : {"s", "z"}) t[n] = one(V::kSS, 15);
    for (const char* n : {"r", "r-"}) t[n] = one(V::kRR, 13);
    t["h"] = rule(PhonemeRule::kNextVowelHalf, 12);
    t["w"] = one(V::kOU, 7);
    t["j"] = one(V::kIH, 6);
    t["?"] = rule(PhonemeRule::kHoldPrevious, 0);
    for (const char* n : {"i:", "i", "I", "I2", "I#"}) t[n] = one(V::kIH, 6, true);
    t["E"] = one(V::kE, 4, true);
    for (const char* n : {"a", "aa", "a#", "V"}) t[n] = one(V::kAA, 1, true);
    for (const char* n : {"@", "@2"}) t[n] = one(V::kAA, 1, true, 0.5f);
    for (const char* n : {"A:", "0"}) t[n] = one(V::kAA, 2, true);
    for (const char* n : {"3", "3:"}) t[n] = one(V::kRR, 5, true);
    for (const char* n : {"O2", "O:"}) t[n] = one(V::kOH, 3, true);
    t["oU"] = two(V::kOH, 8, V::kOU, 8);
    t["U"] = one(V::kOU, 4, true);
    t["u:"] = one(V::kOU, 7, true);
    t["aI"] = two(V::kAA, 11, V::kIH, 11);
    {
      PhonemeMapping m;
      m.targets = {VisemeTarget{V::kAA, 0.4f, 1.0f, 11}, VisemeTarget{V::kIH, 0.3f, 1.0f, 11},
                   VisemeTarget{V::kRR, 0.3f, 1.0f, 13}};
      m.vowel = true;
      m.sapi_id = 11;
      t["aI3"] = m;
    }
    t["aU"] = two(V::kAA, 9, V::kOU, 9);
    t["eI"] = two(V::kE, 4, V::kIH, 4);
    t["OI"] = two(V::kOH, 10, V::kIH, 10);
    t["i@"] = two(V::kIH, 6, V::kAA, 1, 0.5f);
    t["e@"] = two(V::kE, 4, V::kRR, 13);
    t["A@"] = two(V::kAA, 2, V::kRR, 13);
    t["O@"] = two(V::kOH, 3, V::kRR, 13);
    t["o@"] = two(V::kOH, 3, V::kRR, 13);
    t["U@"] = two(V::kOU, 4, V::kRR, 13);
    t["i@3"] = two(V::kIH, 6, V::kRR, 13);
    return t;
  }();
  return table;
}

// The same rows under the IPA names espeakINITIALIZE_PHONEME_IPA produces.
const std::unordered_map<std::string, std::string>& ipa_to_mnemonic() {
  static const std::unordered_map<std::string, std::string> table = {
      {"p", "p"},    {"b", "b"},     {"m", "m"},    {"f", "f"},     {"v", "v"},    {"θ", "T"},
      {"ð", "D"},    {"t", "t"},     {"d", "d"},    {"ɾ", "t#"},    {"n", "n"},    {"n̩", "n-"},
      {"l", "l"},    {"əl", "@L"},   {"k", "k"},    {"ɡ", "g"},     {"g", "g"},    {"ŋ", "N"},
      {"tʃ", "tS"},  {"dʒ", "dZ"},   {"ʃ", "S"},    {"ʒ", "Z"},     {"s", "s"},    {"z", "z"},
      {"ɹ", "r"},    {"h", "h"},     {"w", "w"},    {"j", "j"},     {"ʔ", "?"},    {"iː", "i:"},
      {"i", "i"},    {"ɪ", "I"},     {"ᵻ", "I#"},   {"ɛ", "E"},     {"æ", "a"},    {"ɐ", "a#"},
      {"ʌ", "V"},    {"ə", "@"},     {"ɑː", "A:"},  {"ɑ", "A:"},    {"ɚ", "3"},    {"ɜː", "3:"},
      {"ɔ", "O2"},   {"ɔː", "O:"},   {"oʊ", "oU"},  {"əʊ", "oU"},   {"ʊ", "U"},    {"uː", "u:"},
      {"aɪ", "aI"},  {"aɪɚ", "aI3"}, {"aʊ", "aU"},  {"eɪ", "eI"},   {"ɔɪ", "OI"},  {"iə", "i@"},
      {"ɛɹ", "e@"},  {"ɑːɹ", "A@"},  {"ɔːɹ", "O@"}, {"oːɹ", "o@"},  {"ʊɹ", "U@"},  {"ɪɹ", "i@3"},
      {"ˈ", "_"},    {"ˌ", "_"}};
  return table;
}

bool is_modifier(char c) {
  return c == '#' || c == ':' || c == '-' || c == ';' || std::isdigit(static_cast<unsigned char>(c));
}

void log_unknown_once(const std::string& name) {
  static std::mutex mutex;
  static std::set<std::string> seen;
  std::lock_guard<std::mutex> lock(mutex);
  if (seen.insert(name).second) {
    log::warn("animation: phoneme '{}' is not in the viseme table; holding the previous viseme", name);
  }
}

}  // namespace

const char* viseme_name(Viseme v) { return kVisemeNames[static_cast<int>(v)]; }

std::optional<Viseme> viseme_from_name(std::string_view name) {
  for (int i = 0; i < kVisemeCount; ++i) {
    if (name == kVisemeNames[i]) return static_cast<Viseme>(i);
  }
  return std::nullopt;
}

std::optional<PhonemeMapping> map_phoneme(std::string_view name) {
  const auto& table = mnemonic_table();
  if (auto it = table.find(std::string(name)); it != table.end()) return it->second;
  // Strip trailing modifiers one at a time, so "u:#" finds "u:" before "u".
  std::string stripped(name);
  while (stripped.size() > 1 && is_modifier(stripped.back())) {
    stripped.pop_back();
    if (auto it = table.find(stripped); it != table.end()) return it->second;
  }
  const auto& ipa = ipa_to_mnemonic();
  if (auto it = ipa.find(std::string(name)); it != ipa.end()) return table.at(it->second);
  // IPA names may carry stress or length marks after the vowel.
  std::string no_marks(name);
  for (const char* mark : {"ˈ", "ˌ", "ː"}) {
    for (std::size_t at = no_marks.find(mark); at != std::string::npos; at = no_marks.find(mark)) {
      no_marks.erase(at, std::char_traits<char>::length(mark));
    }
  }
  if (no_marks != name) {
    if (auto it = ipa.find(no_marks); it != ipa.end()) return table.at(it->second);
  }
  return std::nullopt;
}

const VisemeKey* VisemeTimeline::at(double t_ms) const {
  const int i = index_at(t_ms);
  return i < 0 ? nullptr : &keys[static_cast<std::size_t>(i)];
}

int VisemeTimeline::index_at(double t_ms, int hint) const {
  if (keys.empty() || t_ms < keys.front().start_ms || t_ms >= keys.back().end_ms) return -1;
  std::size_t i = static_cast<std::size_t>(std::clamp(hint, 0, static_cast<int>(keys.size()) - 1));
  if (keys[i].start_ms > t_ms) i = 0;
  while (i + 1 < keys.size() && keys[i].end_ms <= t_ms) ++i;
  return static_cast<int>(i);
}

VisemeTimeline build_viseme_timeline(const std::vector<PhonemeEvent>& phonemes, double total_ms) {
  VisemeTimeline timeline;
  timeline.duration_ms = total_ms;
  std::vector<std::optional<PhonemeMapping>> mapped;
  mapped.reserve(phonemes.size());
  for (const auto& p : phonemes) mapped.push_back(map_phoneme(p.name));

  Viseme previous = Viseme::kSil;
  float previous_weight = 1.0f;
  for (std::size_t i = 0; i < phonemes.size(); ++i) {
    const double start = phonemes[i].start_ms;
    double end = i + 1 < phonemes.size() ? phonemes[i + 1].start_ms : total_ms;
    if (end < start) end = start;  // defensive: espeak's positions never go backwards
    if (end <= start) continue;
    const auto& m = mapped[i];
    auto push = [&](double s, double e, Viseme v, float w, int sapi) {
      timeline.keys.push_back(VisemeKey{s, e, v, w, sapi, phonemes[i].name});
      previous = v;
      previous_weight = w;
    };
    if (!m) {
      timeline.unknown_phonemes.push_back(phonemes[i].name);
      log_unknown_once(phonemes[i].name);
      push(start, end, previous, previous_weight, 0);
      continue;
    }
    switch (m->rule) {
      case PhonemeRule::kHoldPrevious:
        push(start, end, previous, previous_weight, m->sapi_id);
        break;
      case PhonemeRule::kNextVowelHalf: {
        Viseme v = Viseme::kSil;
        for (std::size_t j = i + 1; j < phonemes.size(); ++j) {
          if (mapped[j] && mapped[j]->vowel && !mapped[j]->targets.empty()) {
            v = mapped[j]->targets.front().viseme;
            break;
          }
          if (mapped[j] && !mapped[j]->targets.empty() && mapped[j]->targets.front().viseme == Viseme::kSil) break;
        }
        push(start, end, v, 0.5f, m->sapi_id);
        break;
      }
      case PhonemeRule::kTargets: {
        double s = start;
        for (std::size_t k = 0; k < m->targets.size(); ++k) {
          const auto& target = m->targets[k];
          const double e = k + 1 == m->targets.size() ? end : s + (end - start) * target.fraction;
          push(s, e, target.viseme, target.weight, target.sapi_id);
          s = e;
        }
        break;
      }
    }
  }
  if (timeline.keys.empty() && total_ms > 0) {
    timeline.keys.push_back(VisemeKey{0.0, total_ms, Viseme::kSil, 1.0f, 0, ""});
  }
  return timeline;
}

}  // namespace nadine::animation
