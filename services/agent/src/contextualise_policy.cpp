#include "nadine/agent/contextualise_policy.h"

#include <algorithm>
#include <cctype>
#include <set>

namespace nadine::agent {

namespace {

struct Word {
  std::string base;      // lower case, contraction suffix removed ("it's" -> "it")
  std::string suffix;    // the removed contraction ("'s"), if any
};

// Lower-case words; apostrophes (also the typographic one) stay inside words.
std::vector<Word> words_of(std::string_view text) {
  std::string normalised;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text.compare(i, 3, "\xE2\x80\x99") == 0) {  // U+2019
      normalised += '\'';
      i += 2;
      continue;
    }
    normalised += static_cast<char>(std::tolower(static_cast<unsigned char>(text[i])));
  }
  std::vector<Word> out;
  std::string current;
  auto flush = [&] {
    while (!current.empty() && current.back() == '\'') current.pop_back();
    while (!current.empty() && current.front() == '\'') current.erase(current.begin());
    if (current.empty()) return;
    Word w{current, ""};
    for (const char* suffix : {"'s", "'re", "'ll", "'d", "'ve", "'m"}) {
      const std::string s = suffix;
      if (current.size() > s.size() && current.compare(current.size() - s.size(), s.size(), s) == 0) {
        w.base = current.substr(0, current.size() - s.size());
        w.suffix = s;
        break;
      }
    }
    out.push_back(std::move(w));
    current.clear();
  };
  for (const char c : normalised) {
    if (std::isalnum(static_cast<unsigned char>(c)) || c == '\'' || (c & 0x80)) {
      current += c;
    } else {
      flush();
    }
  }
  flush();
  return out;
}

// Pronouns and deictic words that point into the conversation.
const std::set<std::string>& referring_words() {
  static const std::set<std::string> kWords = {
      "it",    "its",     "itself",  "that",     "this",    "these",  "those",  "they",   "them",   "their",
      "theirs", "he",     "him",     "his",      "she",     "her",    "hers",   "then",   "ones",   "also",
      "too",   "same",    "other",   "another",  "else",    "again",  "such",   "both",   "either", "neither",
      "former", "latter", "previous", "earlier", "mentioned", "above"};
  return kWords;
}

// Words after which "one" is a pronoun ("which one", "the other one"), not a number ("one cat").
const std::set<std::string>& one_determiners() {
  static const std::set<std::string> kWords = {"which", "that",  "this", "the",  "other",  "another", "each", "either",
                                               "any",   "first", "second", "third", "last", "next",  "same", "every"};
  return kWords;
}

// Time words after which "this" means now, not something said ("this evening").
const std::set<std::string>& time_nouns() {
  static const std::set<std::string> kWords = {"morning", "afternoon", "evening", "night",  "week",   "weekend",
                                               "month",   "year",      "summer",  "winter", "spring", "autumn",
                                               "time",    "moment"};
  return kWords;
}

// Words that make "there" existential ("is there a pool?", "there are two"), not a place.
const std::set<std::string>& existential_verbs() {
  static const std::set<std::string> kWords = {"is",     "are",     "was",      "were",    "will",   "would",
                                               "be",     "been",    "isn't",    "aren't",  "wasn't", "weren't",
                                               "might",  "may",     "must",     "should",  "could",  "can",
                                               "any",    "won't",   "wouldn't"};
  return kWords;
}

// Conjunctions that, at the start, continue the previous exchange ("and tomorrow?").
const std::set<std::string>& continuing_openers() {
  static const std::set<std::string> kWords = {"and", "but", "or", "so", "also", "plus", "then"};
  return kWords;
}

// Social formulas that are complete on their own however short they are.
const std::set<std::string>& social_words() {
  static const std::set<std::string> kWords = {"hello", "hi",  "hey",   "thanks", "thank", "you",  "bye",  "goodbye",
                                               "good",  "morning", "afternoon", "evening", "night", "nice", "to",
                                               "meet",  "see",  "later", "nadine", "cheers", "welcome", "much", "very",
                                               "please", "sorry"};
  return kWords;
}

bool starts_with_phrase(const std::vector<Word>& w, std::initializer_list<const char*> phrase, std::size_t at = 0) {
  std::size_t i = at;
  for (const char* p : phrase) {
    if (i >= w.size() || w[i].base + w[i].suffix != p) return false;
    ++i;
  }
  return true;
}

}  // namespace

ReferenceCheck check_reference(std::string_view utterance) {
  const std::vector<Word> w = words_of(utterance);
  if (w.empty()) return {};
  for (std::size_t i = 0; i < w.size(); ++i) {
    const std::string& base = w[i].base;
    const std::string prev = i > 0 ? w[i - 1].base + w[i - 1].suffix : "";
    const std::string next = i + 1 < w.size() ? w[i + 1].base : "";
    const std::string next_full = i + 1 < w.size() ? w[i + 1].base + w[i + 1].suffix : "";
    if (i == 0 && continuing_openers().count(base) && w.size() > 1) return {true, "opens with '" + base + "'"};
    if ((base == "what" || base == "how") && next == "about") return {true, "'" + base + " about'"};
    if (base == "as" && next == "well" && i + 2 == w.size()) return {true, "'as well'"};
    if (base == "there") {
      const bool existential = w[i].suffix == "'s" || existential_verbs().count(next) ||
                               existential_verbs().count(next_full) || existential_verbs().count(prev) ||
                               (prev.size() > 2 && prev.compare(prev.size() - 2, 2, "'s") == 0);
      if (!existential) return {true, "deictic 'there'"};
      continue;
    }
    if (base == "this" && time_nouns().count(next)) continue;
    if (base == "one") {
      if (one_determiners().count(prev) || next == "of" || (i + 1 == w.size() && i > 0)) return {true, "pronoun 'one'"};
      continue;
    }
    if (base == "more" && i + 2 >= w.size() && i > 0) return {true, "'more' (tell me more)"};
    if (referring_words().count(base)) return {true, "refers back with '" + base + "'"};
  }
  // Telling one's name or state is complete however short ("I'm Mei").
  if (starts_with_phrase(w, {"i'm"}) || starts_with_phrase(w, {"i", "am"}) || starts_with_phrase(w, {"my", "name"}) ||
      starts_with_phrase(w, {"my", "name's"}) || starts_with_phrase(w, {"call", "me"}))
    return {};
  if (w.size() <= 3) {
    const bool social = std::all_of(w.begin(), w.end(), [](const Word& x) { return social_words().count(x.base) > 0; });
    if (!social) return {true, "short follow-up (" + std::to_string(w.size()) + " words)"};
  }
  return {};
}

RewritePlan plan_rewrite(const std::string& mode, bool has_history, std::string_view utterance) {
  if (!has_history || mode == "never") return RewritePlan::kNone;
  if (mode == "always") return RewritePlan::kSequential;
  return check_reference(utterance).refers_back ? RewritePlan::kParallel : RewritePlan::kNone;
}

std::vector<Passage> merge_passages(const std::vector<Passage>& first, const std::vector<Passage>& second, int k) {
  std::vector<Passage> merged;
  auto add = [&](const Passage& p) {
    for (auto& m : merged) {
      if (m.id == p.id) {
        if (p.score > m.score) m.score = p.score;
        return;
      }
    }
    merged.push_back(p);
  };
  for (const auto& p : first) add(p);
  for (const auto& p : second) add(p);
  std::stable_sort(merged.begin(), merged.end(), [](const Passage& a, const Passage& b) { return a.score > b.score; });
  if (k >= 0 && merged.size() > static_cast<std::size_t>(k)) merged.resize(static_cast<std::size_t>(k));
  return merged;
}

}  // namespace nadine::agent
