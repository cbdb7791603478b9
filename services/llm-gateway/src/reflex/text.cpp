#include "nadine/llm/reflex/text.h"

#include <algorithm>
#include <cctype>
#include <regex>
#include <set>
#include <sstream>

#include "nadine/text/case.h"

namespace nadine::llm::reflex {

// libs/text's ASCII fold (bytes of UTF-8 sequences kept): what std::tolower did in the C locale,
// without depending on the process's locale.
std::string lower(std::string text) {
  return text::ascii_lower(text);
}

std::string trim(const std::string& text) {
  std::size_t b = 0, e = text.size();
  while (b < e && std::isspace(static_cast<unsigned char>(text[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(text[e - 1]))) --e;
  return text.substr(b, e - b);
}

std::string capitalised(std::string word) {
  if (!word.empty()) word[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(word[0])));
  return word;
}

std::string normalise(const std::string& text) {
  std::string out = " ";
  for (std::size_t i = 0; i < text.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c == 0xE2 && i + 2 < text.size() && static_cast<unsigned char>(text[i + 1]) == 0x80 &&
        static_cast<unsigned char>(text[i + 2]) == 0x99) {  // U+2019 right single quote
      out.push_back('\'');
      i += 2;
    } else if (std::isalnum(c) || c == '\'' || c >= 0x80) {
      out.push_back(static_cast<char>(c));  // folded below, all at once
    } else if (out.back() != ' ') {
      out.push_back(' ');
    }
  }
  if (out.back() != ' ') out.push_back(' ');
  return text::ascii_lower(out);
}

bool has_any(const std::string& normalised, const std::vector<std::string>& phrases) {
  for (const auto& p : phrases) {
    if (normalised.find(" " + p + " ") != std::string::npos) return true;
  }
  return false;
}

std::vector<std::string> split_words(const std::string& normalised) {
  std::vector<std::string> words;
  std::istringstream in(normalised);
  std::string w;
  while (in >> w) words.push_back(w);
  return words;
}

bool is_stop_word(const std::string& word) {
  static const std::set<std::string> stop = {
      "a",      "an",      "the",      "and",    "or",      "but",      "of",        "to",         "in",
      "on",     "at",      "for",      "from",   "by",      "with",     "about",     "as",         "into",
      "is",     "are",     "was",      "were",   "be",      "been",     "being",     "am",         "do",
      "does",   "did",     "doing",    "have",   "has",     "had",      "i",         "me",         "my",
      "mine",   "you",     "your",     "yours",  "we",      "our",      "us",        "he",         "she",
      "it",     "its",     "they",     "them",   "their",   "his",      "her",       "this",       "that",
      "these",  "those",   "there",    "here",   "what",    "which",    "who",       "whom",       "whose",
      "when",   "where",   "why",      "how",    "can",     "could",    "would",     "should",     "will",
      "shall",  "may",     "might",    "must",   "if",      "so",       "than",      "then",       "too",
      "very",   "just",    "also",     "any",    "some",    "much",     "many",      "please",     "tell",
      "know",   "i'm",     "it's",     "what's", "where's", "when's",   "who's",     "how's",      "there's",
      "you're", "let",     "not",      "no",     "yes",     "s",        "t",         "one",        "get",
      "got",    "need",    "want",     "like",   "go",      "much",     "long",      "goes",       "going",
      "gets",   "getting", "bring",    "take",   "come",    "comes",    "find",      "use",        "see",
      "say",    "said",    "ok",       "okay",   "hi",      "hello",    "hey",       "nadine",     "thanks",
      "thank",  "really",  "actually", "ever",   "still",   "anything", "something", "everything", "way",
      "doe",    "able"};
  return stop.count(word) > 0;
}

std::string light_stem(const std::string& word) {
  std::string w = word;
  if (w.size() > 2 && w.compare(w.size() - 2, 2, "'s") == 0) w.resize(w.size() - 2);
  auto ends = [&](const char* suffix) {
    const std::size_t n = std::char_traits<char>::length(suffix);
    return w.size() > n + 2 && w.compare(w.size() - n, n, suffix) == 0;
  };
  if (ends("ies")) return w.substr(0, w.size() - 3) + "y";
  if (ends("sses")) return w.substr(0, w.size() - 2);
  if (ends("ing")) return w.substr(0, w.size() - 3);
  if (ends("ed")) return w.substr(0, w.size() - 2);
  if (ends("es") && (w[w.size() - 3] == 's' || w[w.size() - 3] == 'x' || w[w.size() - 3] == 'h'))
    return w.substr(0, w.size() - 2);
  if (w.size() > 3 && w.back() == 's' && w[w.size() - 2] != 's' && w[w.size() - 2] != 'u')
    return w.substr(0, w.size() - 1);
  return w;
}

// Words a visitor and a guide use for the same thing ("photos" / "photography", "eat" / "food"),
// folded onto one term so that lexical matching meets them. Stems as light_stem makes them.
std::string canonical_term(const std::string& stem) {
  static const std::vector<std::vector<std::string>> groups = {
      {"photograph", "photo", "photography", "picture", "camera", "film", "selfie"},
      {"food", "eat", "meal", "snack", "sandwich", "picnic", "lunchbox"},
      {"drink", "beverage", "coffee", "tea", "water"},
      {"toilet", "restroom", "bathroom", "wc", "loo", "lavatory"},
      {"allow", "allowed", "permit", "permitted", "welcome", "may", "forbidden", "prohibit", "prohibited",
       "ban", "banned"},
      {"book", "booking", "reserve", "reservation", "advance", "ahead"},
      {"park", "parking", "car"},
      {"wifi", "wi-fi", "internet", "wireles"},
      {"bag", "backpack", "luggage", "suitcase", "rucksack"},
      {"lift", "elevator", "wheelchair", "accessible", "accessibility", "step-free"},
      {"child", "children", "kid", "kids"},
      {"open", "opening", "close", "closed", "closing", "hour"},
      {"price", "cost", "fee", "charge", "pay", "paid", "expensive", "cheap"},
      {"dog", "pet", "animal"},
      {"shop", "store", "souvenir", "gift"},
  };
  for (const auto& g : groups) {
    for (const auto& w : g) {
      if (stem == w) return g.front();
    }
  }
  return stem;
}

std::vector<std::string> content_terms(const std::string& text) {
  std::vector<std::string> out;
  for (const auto& w : split_words(normalise(text))) {
    std::string word = w;
    while (!word.empty() && word.back() == '\'') word.pop_back();
    while (!word.empty() && word.front() == '\'') word.erase(word.begin());
    if (word.empty() || is_stop_word(word)) continue;
    out.push_back(canonical_term(light_stem(word)));
  }
  return out;
}

std::vector<std::string> sentences_of(const std::string& text) {
  std::vector<std::string> out;
  std::string current;
  auto flush = [&] {
    std::string s = trim(current);
    if (!s.empty()) out.push_back(s);
    current.clear();
  };
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n' || c == '\r') {
      flush();
      continue;
    }
    current.push_back(c);
    if ((c == '.' || c == '!' || c == '?') &&
        (i + 1 == text.size() || text[i + 1] == ' ' || text[i + 1] == '\n')) {
      // "5 p.m. on" or "Dr. Smith": a one-letter or title abbreviation does not end a sentence.
      const std::string tail = lower(trim(current));
      static const std::regex abbreviation(
          R"((^|\s)([a-z]|dr|mr|mrs|ms|st|no|approx|e\.g|i\.e|a\.m|p\.m)\.$)");
      if (c == '.' && std::regex_search(tail, abbreviation)) continue;
      flush();
    }
  }
  flush();
  return out;
}

std::string regex_escape(const std::string& text) {
  static const std::regex special(R"([.^$|()\[\]{}*+?\\])");
  return std::regex_replace(text, special, R"(\$&)");
}

std::string in_second_person(const std::string& statement) {
  static const std::vector<std::pair<std::string, std::string>> swaps = {
      {"i", "you"},      {"me", "you"},      {"my", "your"},     {"mine", "yours"},   {"myself", "yourself"},
      {"i'm", "you're"}, {"i've", "you've"}, {"i'll", "you'll"}, {"i'd", "you'd"},    {"am", "are"},
      {"we", "you"},     {"our", "your"},    {"us", "you"},      {"we're", "you're"}, {"we've", "you've"}};
  std::istringstream words(statement);
  std::string word, out, previous;
  while (words >> word) {
    std::size_t end = word.size();
    while (end > 0 && !std::isalnum(static_cast<unsigned char>(word[end - 1])) && word[end - 1] != '\'')
      --end;
    // U+2019 (a typographic apostrophe) counts as "'": "I’m" is "i'm".
    std::string core;
    const std::string head = lower(word.substr(0, end));
    for (std::size_t i = 0; i < head.size(); ++i) {
      if (i + 2 < head.size() && head.compare(i, 3, "\xE2\x80\x99") == 0) {
        core.push_back('\'');
        i += 2;
      } else {
        core.push_back(head[i]);
      }
    }
    const std::string tail = word.substr(end);
    std::string replaced = word;
    for (const auto& [from, to] : swaps) {
      if (core != from) continue;
      if (from == "am" && previous != "i") break;  // "I am" only
      replaced = to + tail;
      break;
    }
    if (core == "was" && previous == "i") replaced = "were" + tail;
    out += (out.empty() ? "" : " ") + replaced;
    previous = core;
  }
  return out;
}

std::string as_clause(std::string s) {
  if (s.empty()) return s;
  const std::string first = lower(s.substr(0, s.find(' ')));
  static const std::set<std::string> lower_starts = {
      "you",  "your", "you're", "you've", "you'll", "you'd", "yours", "the",  "a",
      "an",   "it",   "there",  "this",   "that",   "we",    "they",  "she",  "he",
      "also", "and",  "but",    "so",     "my",     "our",   "last",  "next", "every"};
  if (lower_starts.count(first)) s[0] = static_cast<char>(std::tolower(static_cast<unsigned char>(s[0])));
  return s;
}

}  // namespace nadine::llm::reflex
