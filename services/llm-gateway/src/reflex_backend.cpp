#include "nadine/llm/reflex_backend.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <regex>
#include <set>
#include <sstream>

namespace nadine::llm {
namespace {

using nlohmann::json;

std::string lower(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(), [](unsigned char c) { return std::tolower(c); });
  return text;
}

std::string trim(const std::string& text) {
  std::size_t b = 0, e = text.size();
  while (b < e && std::isspace(static_cast<unsigned char>(text[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(text[e - 1]))) --e;
  return text.substr(b, e - b);
}

// Lower case, apostrophes unified, every other non-alphanumeric byte a space, single spaces,
// padded with one space at each end so that whole words are found with " word ".
std::string normalise(const std::string& text) {
  std::string out = " ";
  for (std::size_t i = 0; i < text.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c == 0xE2 && i + 2 < text.size() && static_cast<unsigned char>(text[i + 1]) == 0x80 &&
        static_cast<unsigned char>(text[i + 2]) == 0x99) {  // U+2019 right single quote
      out.push_back('\'');
      i += 2;
    } else if (std::isalnum(c) || c == '\'' || c >= 0x80) {
      out.push_back(static_cast<char>(std::tolower(c)));
    } else if (out.back() != ' ') {
      out.push_back(' ');
    }
  }
  if (out.back() != ' ') out.push_back(' ');
  return out;
}

bool has_any(const std::string& normalised, const std::vector<std::string>& phrases) {
  for (const auto& p : phrases) {
    if (normalised.find(" " + p + " ") != std::string::npos) return true;
  }
  return false;
}

// Text after the first of `markers` (whole words), with trailing filler removed; "" if none.
std::string topic_after(const std::string& original, const std::vector<std::string>& markers) {
  const std::string low = lower(original);
  for (const auto& marker : markers) {
    const std::regex pattern("(^|[^a-z])" + marker + "\\s+(.+)", std::regex::icase);
    std::smatch match;
    if (std::regex_search(low, match, pattern)) {
      const auto start = static_cast<std::size_t>(match.position(2));
      std::string topic = original.substr(start);
      // Stop at sentence punctuation.
      const auto end = topic.find_first_of("?!.;\n");
      if (end != std::string::npos) topic = topic.substr(0, end);
      topic = trim(topic);
      static const std::vector<std::string> fillers = {
          " please", " for me", " right now", " now", " today", " tomorrow", " this week", " next week",
          " this weekend", " tonight", " at the moment", " like", " going to be", " is going to be", " will be"};
      bool changed = true;
      while (changed) {
        changed = false;
        const std::string lt = lower(topic);
        for (const auto& f : fillers) {
          if (lt.size() > f.size() && lt.compare(lt.size() - f.size(), f.size(), f) == 0) {
            topic = trim(topic.substr(0, topic.size() - f.size()));
            changed = true;
            break;
          }
        }
      }
      while (!topic.empty() && (topic.back() == ',' || topic.back() == '\'' || topic.back() == '"')) topic.pop_back();
      if (!topic.empty() && (topic.front() == '"' || topic.front() == '\'')) topic.erase(topic.begin());
      static const std::vector<std::string> articles = {"the ", "a ", "an "};
      for (const auto& a : articles) {
        if (lower(topic).rfind(a, 0) == 0 && topic.size() > a.size()) topic = topic.substr(a.size());
      }
      topic = trim(topic);
      static const std::vector<std::string> not_topics = {"today", "tomorrow", "now", "tonight", "this week",
                                                          "the week", "the weekend", "me", "you", "it", "news",
                                                          "the news", "headlines", "the world", "the moment"};
      if (!topic.empty() && std::find(not_topics.begin(), not_topics.end(), lower(topic)) == not_topics.end()) return topic;
    }
  }
  return "";
}

std::string capitalised(std::string word) {
  if (!word.empty()) word[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(word[0])));
  return word;
}

// --- prompt blocks ---

struct Block {
  std::string heading;
  std::vector<std::string> lines;
};

std::vector<Block> blocks_of(const std::string& text) {
  std::vector<Block> out;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const auto end = text.find('\n', pos);
    std::string line = text.substr(pos, end == std::string::npos ? std::string::npos : end - pos);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.rfind("### ", 0) == 0) {
      out.push_back({trim(line.substr(4)), {}});
    } else if (!out.empty() && !trim(line).empty()) {
      out.back().lines.push_back(trim(line));
    }
    if (end == std::string::npos) break;
    pos = end + 1;
  }
  return out;
}

std::string strip_memory_prefix(std::string entry) {
  static const std::regex prefix(R"(^\s*\[\d+\]\s*(\([^)]*\)\s*)?)");
  return trim(std::regex_replace(entry, prefix, ""));
}

const std::vector<std::string> kAdjectivesAfterIAm = {
    "fine", "good", "ok", "okay", "great", "well", "happy", "sad", "tired", "here", "back", "sorry", "not",
    "so", "very", "just", "a", "an", "the", "going", "looking", "doing", "feeling", "from", "in", "at", "hungry",
    "bored", "busy", "new", "glad", "sure", "interested", "curious", "afraid", "excited", "angry", "thinking"};

std::string name_told(const std::string& original) {
  static const std::regex my_name(R"((?:^|[^A-Za-z])(?:my name is|my name's|call me|name is)\s+([A-Za-z][A-Za-z'\-]*))",
                                  std::regex::icase);
  std::smatch match;
  if (std::regex_search(original, match, my_name)) return capitalised(match[1].str());
  // "I'm Mei" / "I am Mei": only a capitalised word that is not a state ("I'm fine").
  static const std::regex i_am(R"((?:^|[^A-Za-z])(?:I am|I'm|I’m|this is)\s+([A-Z][A-Za-z'\-]*))");
  if (std::regex_search(original, match, i_am)) {
    const std::string word = match[1].str();
    if (std::find(kAdjectivesAfterIAm.begin(), kAdjectivesAfterIAm.end(), lower(word)) == kAdjectivesAfterIAm.end()) {
      return capitalised(word);
    }
  }
  return "";
}

// "I like chess", "my daughter starts school", "I work as a nurse": a fact about themselves.
bool tells_a_fact(const std::string& n) {
  return has_any(n, {"i like", "i love", "i enjoy", "i hate", "i work", "i live", "i have", "i've got", "my favourite",
                     "my favorite", "my daughter", "my son", "my wife", "my husband", "my job", "my hobby",
                     "i study", "i was born", "i come from", "i'm from", "i am from", "my birthday"});
}

std::string tool_output_text(std::string content) {
  // Spotlight boundaries and similar markers are not for speech (agent-llm.md §9).
  static const std::regex markers(R"(<<[^<>]{0,80}>>|<\|[^|]{0,40}\|>|</?[a-zA-Z_]{1,30}[^<>]{0,80}>)");
  content = std::regex_replace(content, markers, " ");
  static const std::regex urls(R"(https?://\S+)");
  content = std::regex_replace(content, urls, "");
  std::string kept;
  std::size_t pos = 0;
  while (pos < content.size()) {
    const auto end = content.find('\n', pos);
    std::string line = trim(content.substr(pos, end == std::string::npos ? std::string::npos : end - pos));
    const std::string low = lower(line);
    const bool meta = low.rfind("source", 0) == 0 || low.rfind("[source", 0) == 0 || low.rfind("---", 0) == 0;
    if (!line.empty() && !meta) kept += (kept.empty() ? "" : " ") + line;
    if (end == std::string::npos) break;
    pos = end + 1;
  }
  kept = std::regex_replace(kept, std::regex(R"(\s+)"), " ");
  kept = trim(kept);
  // At most two sentences, at most 300 bytes (cut on a space).
  std::size_t sentences = 0, cut = kept.size();
  for (std::size_t i = 0; i < kept.size(); ++i) {
    if ((kept[i] == '.' || kept[i] == '!' || kept[i] == '?') && (i + 1 == kept.size() || kept[i + 1] == ' ')) {
      if (++sentences == 2) {
        cut = i + 1;
        break;
      }
    }
  }
  kept = kept.substr(0, cut);
  if (kept.size() > 300) {
    auto space = kept.rfind(' ', 300);
    kept = kept.substr(0, space == std::string::npos ? 300 : space) + "...";
  }
  return kept;
}

// "you are (so|very|really|...)? clever": a praising word within three words after "you are".
bool praises(const std::string& n) {
  static const std::vector<std::string> praise = {
      "nice", "great", "smart", "beautiful", "amazing", "clever", "lovely", "wonderful", "awesome", "cute",
      "helpful", "kind", "brilliant", "funny", "sweet", "pretty", "intelligent", "fantastic", "charming",
      "cool", "best", "excellent", "gorgeous", "polite", "friendly", "good"};
  for (const std::string lead : {" you are ", " you're ", " you look ", " you seem ", " you sound "}) {
    for (auto at = n.find(lead); at != std::string::npos; at = n.find(lead, at + 1)) {
      std::size_t pos = at + lead.size();
      for (int w = 0; w < 3 && pos < n.size(); ++w) {
        const auto end = n.find(' ', pos);
        const std::string word = n.substr(pos, end - pos);
        if (std::find(praise.begin(), praise.end(), word) != praise.end()) return true;
        if (word == "not") break;
        pos = end + 1;
      }
    }
  }
  return false;
}

bool tool_offered(const ChatRequest& request, const std::string& name) {
  if (request.tool_choice == "none") return false;
  return std::any_of(request.tools.begin(), request.tools.end(), [&](const ToolDefinition& t) { return t.name == name; });
}

std::string addressed(const std::string& sentence_start, const PromptView& view) {
  return view.user_name.empty() ? sentence_start + "!" : sentence_start + ", " + view.user_name + "!";
}

std::string pick_gesture(const PromptView& view, const std::vector<std::string>& preferred) {
  if (view.gestures.empty()) return preferred.empty() ? "none" : preferred.front();
  for (const auto& g : preferred) {
    if (std::find(view.gestures.begin(), view.gestures.end(), g) != view.gestures.end()) return g;
  }
  return "none";
}

std::string cause_of(const PromptView& view) {
  if (!view.user_name.empty()) return view.user_name;
  if (!view.user_id.empty()) return view.user_id;
  return "none";
}

ReflexAnswer answer(const PromptView& view, std::string response, std::string category, std::string emotion,
                    double intensity, const std::vector<std::string>& gestures) {
  ReflexAnswer a;
  a.response = std::move(response);
  a.category = std::move(category);
  a.emotion = std::move(emotion);
  a.intensity = intensity;
  a.cause = a.emotion == "neutral" ? "none" : cause_of(view);
  a.gesture = pick_gesture(view, gestures);
  return a;
}

ReflexDecision tool_call(const std::string& name, json arguments, std::size_t message_count) {
  ReflexDecision d;
  d.is_tool_call = true;
  d.call.id = "call_reflex_" + std::to_string(message_count);
  d.call.name = name;
  d.call.arguments_json = arguments.dump();
  return d;
}

int forecast_days(const std::string& n) {
  static const std::regex next_days(R"( (?:next|coming) (\d+) days )");
  std::smatch match;
  if (std::regex_search(n, match, next_days)) return std::clamp(std::stoi(match[1].str()), 1, 7);
  if (has_any(n, {"this week", "next week", "week", "weekend", "next few days", "coming days"})) return 7;
  if (has_any(n, {"tomorrow"})) return 2;
  return 1;
}

ReflexDecision phrase_tool_result(const ChatRequest& request, const PromptView& view) {
  const ChatMessage& tool_message = request.messages.back();
  std::string tool_name = tool_message.name;
  for (auto it = request.messages.rbegin(); it != request.messages.rend() && tool_name.empty(); ++it) {
    for (const auto& call : it->tool_calls) {
      if (call.id == tool_message.tool_call_id) tool_name = call.name;
    }
  }
  const std::string facts = tool_output_text(tool_message.content);
  std::string lead;
  if (tool_name == "weather") lead = "Here is the weather: ";
  else if (tool_name == "news") lead = "Here is what I found in the news: ";
  else if (tool_name == "wikipedia") lead = "According to Wikipedia: ";
  else if (tool_name == "web_search") lead = "Here is what I found on the web: ";
  else lead = "Here is what I found: ";
  ReflexDecision d;
  if (facts.empty()) {
    d.answer = answer(view, "I tried to look that up, but I got nothing useful back.", "request", "sadness", 0.2, {"none"});
  } else {
    d.answer = answer(view, lead + facts, "request", "neutral", 0.0, {"nod", "none"});
  }
  return d;
}


std::vector<std::string> split_words(const std::string& normalised) {
  std::vector<std::string> words;
  std::istringstream in(normalised);
  std::string w;
  while (in >> w) words.push_back(w);
  return words;
}

// ---- recalling what a person said, from the LONG-TERM MEMORIES entries ----

std::string regex_escape(const std::string& text) {
  static const std::regex special(R"([.^$|()\[\]{}*+?\\])");
  return std::regex_replace(text, special, R"(\$&)");
}

// The person's own statements in one remembered conversation. Entries are memory windows as the
// agent shows them: "[date] Nadine: text u-7: text ..." (speakers are the robot's name and the
// user's id or name), or older "text / Nadine: text" lines where the first part is the person's.
// Questions, greetings and thanks are not statements.
std::vector<std::string> user_statements(const std::string& memory, const PromptView& view, const std::string& robot_name) {
  static const std::regex header(R"(^\s*\[[^\]]*\]\s*)");
  const std::string entry = std::regex_replace(memory, header, "");
  std::string labels = regex_escape(robot_name);
  for (const auto& label : {view.user_id, view.user_name}) {
    if (!label.empty()) labels += "|" + regex_escape(label);
  }
  const std::regex tag("(^|\\s)(" + labels + "): ");
  struct Turn {
    bool by_user;
    std::string text;
  };
  std::vector<Turn> turns;
  std::size_t last_end = 0;
  bool last_by_user = true;  // text before any speaker tag is the person's (the older format)
  for (auto it = std::sregex_iterator(entry.begin(), entry.end(), tag); it != std::sregex_iterator(); ++it) {
    turns.push_back({last_by_user, entry.substr(last_end, static_cast<std::size_t>(it->position()) - last_end)});
    last_by_user = (*it)[2].str() != robot_name;
    last_end = static_cast<std::size_t>(it->position() + it->length());
  }
  turns.push_back({last_by_user, entry.substr(last_end)});

  std::vector<std::string> statements;
  static const std::regex sentence(R"([^.!?]+[.!?]*)");
  for (const auto& turn : turns) {
    if (!turn.by_user) continue;
    std::string text = trim(turn.text);
    while (!text.empty() && (text.back() == '/' || std::isspace(static_cast<unsigned char>(text.back())))) text.pop_back();
    for (auto it = std::sregex_iterator(text.begin(), text.end(), sentence); it != std::sregex_iterator(); ++it) {
      std::string one = trim(it->str());
      if (one.empty() || one.back() == '?') continue;
      const std::string n = normalise(one);
      static const std::regex small_talk(R"(^ ((hello|hi|hey|thanks|thank|you|very|much|goodbye|bye|good|morning|evening|ok|okay|yes|no|nadine) )+$)");
      if (std::regex_match(n, small_talk)) continue;
      // Leading greetings are not part of what was told ("hello my name is ..." from a speech recogniser).
      static const std::regex leading_greeting(R"(^((hello|hi|hey|oh|well|so|nadine)\b[,!]?\s*)+)", std::regex::icase);
      one = std::regex_replace(one, leading_greeting, "");
      const std::string rest = normalise(one);
      if (std::count(rest.begin(), rest.end(), ' ') < 4) continue;  // fewer than three words
      while (!one.empty() && (one.back() == '.' || one.back() == '!')) one.pop_back();
      statements.push_back(one);
    }
  }
  return statements;
}

// "I grow tomatoes in my garden" -> "you grow tomatoes in your garden".
std::string in_second_person(const std::string& statement) {
  static const std::vector<std::pair<std::string, std::string>> swaps = {
      {"i", "you"},        {"me", "you"},        {"my", "your"},      {"mine", "yours"},   {"myself", "yourself"},
      {"i'm", "you're"},   {"i've", "you've"},   {"i'll", "you'll"},  {"i'd", "you'd"},    {"am", "are"},
      {"we", "you"},       {"our", "your"},      {"us", "you"}};
  std::istringstream words(statement);
  std::string word, out, previous;
  while (words >> word) {
    std::size_t end = word.size();
    while (end > 0 && !std::isalnum(static_cast<unsigned char>(word[end - 1])) && word[end - 1] != '\'') --end;
    const std::string core = lower(word.substr(0, end)), tail = word.substr(end);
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

// The statements that answer `question` best (shared words), else the first ones; at most two.
std::string recall_answer(const std::vector<std::string>& memories, const PromptView& view, const std::string& robot_name,
                          const std::string& question) {
  static const std::set<std::string> function_words = {"what", "tell", "told", "about", "remember", "that", "this", "your",
                                                       "have", "with", "know", "does", "when", "time", "last", "recall"};
  std::vector<std::string> asked;
  for (const auto& w : split_words(normalise(question))) {
    if (w.size() >= 4 && !function_words.count(w)) asked.push_back(w);
  }
  auto related = [](const std::string& a, const std::string& b) {  // garden ~ gardens, tomato ~ tomatoes
    const std::size_t shorter = std::min(a.size(), b.size());
    return shorter >= 4 && a.compare(0, shorter, b, 0, shorter) == 0;
  };
  std::vector<std::pair<int, std::string>> scored;
  for (const auto& memory : memories) {
    for (const auto& statement : user_statements(memory, view, robot_name)) {
      int score = 0;
      for (const auto& w : split_words(normalise(statement))) {
        for (const auto& a : asked) score += related(w, a) ? 1 : 0;
      }
      bool seen = false;
      for (const auto& [_, s] : scored) seen = seen || s == statement;
      if (!seen) scored.emplace_back(score, statement);
    }
  }
  if (scored.empty()) return "";
  std::stable_sort(scored.begin(), scored.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  std::string said;
  for (std::size_t i = 0; i < scored.size() && i < 2; ++i) {
    if (i > 0 && scored[0].first > 0 && scored[i].first == 0) break;  // only what relates, when something does
    std::string s = in_second_person(scored[i].second);
    const std::string first = lower(s.substr(0, s.find(' ')));
    static const std::set<std::string> lower_starts = {"you", "your", "you're", "you've", "you'll", "you'd", "yours",
                                                       "the", "a", "an", "it", "there", "this", "that"};
    if (lower_starts.count(first)) s[0] = static_cast<char>(std::tolower(static_cast<unsigned char>(s[0])));
    said += (i == 0 ? "" : ", and that ") + s;
  }
  return "You told me that " + said + ".";
}

}  // namespace

// --- prompt reading ---

PromptView read_prompt(const ChatRequest& request) {
  PromptView view;
  for (auto it = request.messages.rbegin(); it != request.messages.rend(); ++it) {
    if (it->role == "user") {
      view.utterance = trim(it->content);
      break;
    }
  }
  for (const auto& message : request.messages) {
    if (message.role != "system") continue;
    for (const auto& block : blocks_of(message.content)) {
      const std::string heading = lower(block.heading);
      if (heading.rfind("long-term memories", 0) == 0) {
        for (const auto& line : block.lines) {
          const std::string entry = strip_memory_prefix(line);
          if (!entry.empty() && lower(entry) != "none") view.memories.push_back(entry);
        }
      } else if (heading.rfind("user data", 0) == 0) {
        for (const auto& line : block.lines) {
          std::size_t pos = 0;
          while (pos <= line.size()) {
            const auto bar = line.find('|', pos);
            const std::string field = trim(line.substr(pos, bar == std::string::npos ? std::string::npos : bar - pos));
            const auto colon = field.find(':');
            const std::string key = lower(trim(field.substr(0, colon)));
            const std::string value = colon == std::string::npos ? "" : trim(field.substr(colon + 1));
            if (key == "name" && lower(value) != "unknown" && lower(value) != "none") view.user_name = value;
            if (key == "user_id") view.user_id = value;
            if (colon == std::string::npos && lower(field) == "returning user") view.returning_user = true;
            if (bar == std::string::npos) break;
            pos = bar + 1;
          }
        }
      } else if (heading.rfind("answer format", 0) == 0) {
        view.wants_json = true;
      }
    }
  }
  if (!request.response_format.json_schema.empty()) {
    view.wants_json = true;
    const json schema = json::parse(request.response_format.json_schema, nullptr, false);
    if (!schema.is_discarded() && schema.is_object()) {
      const json gesture = schema.value("/properties/gesture/enum"_json_pointer, json::array());
      for (const auto& g : gesture) {
        if (g.is_string()) view.gestures.push_back(g.get<std::string>());
      }
    }
  }
  return view;
}

std::string ReflexAnswer::to_json() const {
  json out{{"response", response},
           {"emotion", {{"label", emotion}, {"intensity", intensity}, {"cause", cause}}},
           {"interaction_category", category},
           {"gesture", gesture}};
  return out.dump();
}

// --- the rules ---

ReflexDecision decide(const ChatRequest& request, const ReflexConfig& config) {
  const PromptView view = read_prompt(request);
  if (!request.messages.empty() && request.messages.back().role == "tool") return phrase_tool_result(request, view);

  const std::string& text = view.utterance;
  const std::string n = normalise(text);
  const std::size_t count = request.messages.size();
  ReflexDecision d;
  const std::string offline_note = " I am running on my offline reflex rules, not a language model.";

  if (trim(text).empty()) {
    d.answer = answer(view, "Sorry, I did not catch that. Could you say it again?", "other", "neutral", 0.0, {"none"});
    return d;
  }

  // About itself: always honest that this is not an LLM.
  if (has_any(n, {"are you an ai", "are you a robot", "who are you", "what are you", "are you chatgpt", "are you gpt",
                  "language model", "are you real", "are you human", "are you an llm", "introduce yourself"})) {
    d.answer = answer(view,
                      "I am " + config.robot_name + ". Right now I am answering with my offline reflex rules, which "
                      "are not a language model, so I can only handle simple things.",
                      "question", "neutral", 0.0, {"none"});
    return d;
  }

  // What it remembers of this person: only what the prompt holds.
  const bool asks_name = has_any(n, {"what's my name", "what is my name", "who am i", "do you know my name",
                                     "do you know who i am", "remember my name"});
  const bool asks_memory = has_any(n, {"do you remember", "what do you remember", "what do you know about me",
                                       "remember me", "what did i tell you", "what have i told you",
                                       "do you recall", "last time"});
  if (asks_name) {
    std::string name = view.user_name;
    for (const auto& memory : view.memories) {
      if (!name.empty()) break;
      name = name_told(memory);
    }
    if (!name.empty()) {
      d.answer = answer(view, "Of course, you are " + name + ".", "question", "happiness", 0.4, {"nod", "smile", "none"});
      d.answer.cause = name;
    } else {
      d.answer = answer(view, "I don't know your name yet. What is it?", "question", "neutral", 0.0, {"none"});
    }
    return d;
  }
  if (asks_memory) {
    if (view.memories.empty()) {
      d.answer = answer(view, "I don't have any memories of our conversations yet.", "question", "neutral", 0.0, {"none"});
    } else {
      const std::string recalled = recall_answer(view.memories, view, config.robot_name, text);
      if (recalled.empty()) {
        d.answer = answer(view, "We have talked before, but I don't remember you telling me about yourself.", "question",
                          "neutral", 0.0, {"none"});
      } else {
        d.answer = answer(view, "Yes, I remember. " + recalled, "question", "happiness", 0.4, {"nod", "smile", "none"});
      }
    }
    return d;
  }

  // Explicit web search, news, weather, encyclopedic questions: a tool call with arguments.
  const bool wants_search = has_any(n, {"search for", "search the web", "search the internet", "look up", "google",
                                        "find online", "search online", "web search"});
  const bool wants_news = has_any(n, {"news", "headlines", "headline", "what's happening", "what is happening",
                                      "current events"});
  const bool wants_weather = has_any(n, {"weather", "forecast", "temperature", "raining", "rain", "snow", "sunny",
                                         "how hot", "how cold", "umbrella"});
  const bool wants_facts = has_any(n, {"who is", "who was", "what is", "what are", "what was", "tell me about",
                                       "wikipedia", "where is", "when was", "when did", "who were", "who invented"}) &&
                           !has_any(n, {"what is your", "who is your", "what is up", "what's up", "tell me about yourself",
                                        "tell me about you"});
  auto cannot_look_up = [&](const std::string& what) {
    d.answer = answer(view, "I would need my " + what + " tool for that, and it is not available right now.", "request",
                      "sadness", 0.2, {"none"});
    return d;
  };
  if (wants_search) {
    std::string query = topic_after(text, {"search the web for", "search the internet for", "search online for",
                                           "search for", "look up", "google", "find online", "web search for"});
    if (query.empty()) query = trim(text);
    if (!tool_offered(request, "web_search")) return cannot_look_up("web search");
    return tool_call("web_search", {{"query", query}}, count);
  }
  if (wants_news) {
    std::string query = topic_after(text, {"news about", "news on", "headlines about", "news regarding", "news from",
                                            "latest on", "about"});
    if (!tool_offered(request, "news")) return cannot_look_up("news");
    return tool_call("news", {{"query", query}}, count);
  }
  if (wants_weather) {
    const std::string location = topic_after(text, {"weather in", "weather for", "weather at", "forecast for",
                                                    "forecast in", "in", "at", "for"});
    if (!tool_offered(request, "weather")) return cannot_look_up("weather");
    if (location.empty()) {
      d.answer = answer(view, "Which city should I check the weather for?", "question", "neutral", 0.0, {"none"});
      return d;
    }
    return tool_call("weather", {{"location", location}, {"days", forecast_days(n)}}, count);
  }
  if (wants_facts) {
    std::string query = topic_after(text, {"look up", "wikipedia about", "tell me about", "who invented", "who were",
                                           "who was", "who is", "what are", "what was", "what is", "where is",
                                           "when was", "when did", "wikipedia"});
    if (!query.empty()) {
      if (!tool_offered(request, "wikipedia")) return cannot_look_up("Wikipedia");
      return tool_call("wikipedia", {{"query", query}, {"lang", "en"}}, count);
    }
  }

  // Social moves.
  if (has_any(n, {"stupid", "idiot", "dumb", "useless", "hate you", "shut up", "ugly", "you suck", "moron", "annoying",
                  "worthless", "pathetic", "loser", "garbage", "rubbish robot", "piece of junk", "go away"})) {
    d.answer = answer(view, "That was not very kind. I would prefer that we speak to each other politely.", "insult",
                      "anger", 0.6, {"shake_head", "frown", "none"});
    return d;
  }
  if (praises(n) || has_any(n, {"i like you", "love you", "good job", "well done", "nice robot", "good robot",
                                "great job", "thank you for your help", "you did great"})) {
    d.answer = answer(view, "Thank you, that is very kind of you to say!", "compliment", "happiness", 0.7,
                      {"smile", "nod", "none"});
    return d;
  }
  if (has_any(n, {"bye", "goodbye", "good bye", "see you", "see ya", "good night", "farewell", "take care",
                  "have a nice day", "talk to you later", "i have to go", "i must go", "i'm leaving"})) {
    d.answer = answer(view, addressed("Goodbye", view) + " It was nice talking to you.", "farewell", "happiness", 0.3,
                      {"wave", "none"});
    return d;
  }
  const std::string name = name_told(text);
  const bool greets = has_any(n, {"hello", "hi", "hey", "good morning", "good afternoon", "good evening", "greetings",
                                  "howdy", "hiya", "nice to meet you"});
  if (!name.empty()) {
    PromptView named = view;
    named.user_name = name;
    d.answer = answer(named, "Nice to meet you, " + name + "! I will remember your name.", greets ? "greeting" : "small_talk",
                      "happiness", 0.5, greets ? std::vector<std::string>{"wave", "smile", "none"}
                                               : std::vector<std::string>{"smile", "nod", "none"});
    return d;
  }
  if (greets) {
    std::string reply = addressed("Hello", view);
    reply += view.returning_user && !view.user_name.empty() ? " Nice to see you again." : " I'm " + config.robot_name + ".";
    d.answer = answer(view, reply, "greeting", "happiness", 0.5, {"wave", "smile", "none"});
    return d;
  }
  if (has_any(n, {"thank you", "thanks", "thank u", "thx", "cheers", "much appreciated"})) {
    d.answer = answer(view, "You're welcome!", "small_talk", "happiness", 0.4, {"smile", "nod", "none"});
    return d;
  }
  if (has_any(n, {"how are you", "how are you doing", "how do you feel", "how's it going"})) {
    d.answer = answer(view, "I'm doing well, thank you." + offline_note + " My language model is not connected, so I "
                      "can only chat a little.", "small_talk", "happiness", 0.3, {"smile", "none"});
    return d;
  }
  if (tells_a_fact(n)) {
    d.answer = answer(view, "Thank you for telling me. I will keep that in mind.", "small_talk", "happiness", 0.3,
                      {"nod", "smile", "none"});
    return d;
  }

  // Everything else: say plainly what is missing.
  const bool question = text.find('?') != std::string::npos ||
                        has_any(n, {"what", "why", "how", "when", "where", "who", "which", "can you", "could you"});
  d.answer = answer(view,
                    "I'm sorry, my language model is not connected right now, so I cannot answer that properly." +
                        offline_note,
                    question ? "question" : "other", "neutral", 0.0, {"none"});
  return d;
}

// --- embeddings ---

std::vector<float> hashed_embedding(const std::string& text, int dimension) {
  std::vector<float> vector(static_cast<std::size_t>(std::max(1, dimension)), 0.0f);
  auto add = [&](const std::string& feature, float weight) {
    std::uint64_t h = 1469598103934665603ull;  // FNV-1a
    for (unsigned char c : feature) {
      h ^= c;
      h *= 1099511628211ull;
    }
    const std::size_t index = static_cast<std::size_t>(h % vector.size());
    vector[index] += ((h >> 63) != 0 ? -1.0f : 1.0f) * weight;
  };
  std::vector<std::string> words;
  std::string current;
  for (unsigned char c : text) {
    if (std::isalnum(c) || c >= 0x80) {
      current.push_back(static_cast<char>(std::tolower(c)));
    } else if (!current.empty()) {
      words.push_back(current);
      current.clear();
    }
  }
  if (!current.empty()) words.push_back(current);
  for (std::size_t i = 0; i < words.size(); ++i) {
    add("w:" + words[i], 1.0f);
    if (i + 1 < words.size()) add("b:" + words[i] + " " + words[i + 1], 0.5f);
    const std::string padded = "#" + words[i] + "#";
    for (std::size_t j = 0; j + 3 <= padded.size(); ++j) add("c:" + padded.substr(j, 3), 0.25f);
  }
  double norm = 0;
  for (float v : vector) norm += static_cast<double>(v) * v;
  if (norm > 0) {
    const float scale = static_cast<float>(1.0 / std::sqrt(norm));
    for (float& v : vector) v *= scale;
  }
  return vector;
}

// --- backend ---

ReflexBackend::ReflexBackend(ReflexConfig config) : config_(std::move(config)) {}

Result<ChatResult> ReflexBackend::chat(const ChatRequest& request, const ChunkCallback& on_chunk,
                                       const CancelToken& cancel) {
  const Nanos start = SystemClock::instance().now();
  ChatResult result;
  result.backend = name();
  result.model = kModelName;
  result.attempts = 1;
  const ReflexDecision decision = decide(request, config_);
  if (decision.is_tool_call) {
    result.tool_calls.push_back(decision.call);
    result.finish_reason = "tool_calls";
    if (cancel.cancelled()) {
      Result<ChatResult> cancelled = make_error(ErrorCode::kCancelled, "cancelled");
      stats_.record_call(cancelled, 0);
      return cancelled;
    }
    ChatChunk chunk;
    chunk.tool_calls = result.tool_calls;
    chunk.backend = result.backend;
    chunk.model = result.model;
    result.time_to_first_token = SystemClock::instance().now() - start;
    on_chunk(chunk);
    stats_.record_call(result, 0);
    return result;
  }
  const bool wants_json = read_prompt(request).wants_json;
  const std::string content = wants_json ? decision.answer.to_json() : decision.answer.response;
  // Streamed like a real backend, in pieces cut on UTF-8 boundaries.
  const std::size_t piece = static_cast<std::size_t>(std::max(1, config_.stream_piece_chars));
  std::size_t pos = 0;
  while (pos < content.size()) {
    if (cancel.cancelled()) {
      Result<ChatResult> cancelled = make_error(ErrorCode::kCancelled, "cancelled");
      stats_.record_call(cancelled, 0);
      return cancelled;
    }
    std::size_t end = std::min(content.size(), pos + piece);
    while (end < content.size() && (static_cast<unsigned char>(content[end]) & 0xC0) == 0x80) ++end;
    ChatChunk chunk;
    chunk.text_delta = content.substr(pos, end - pos);
    chunk.backend = result.backend;
    chunk.model = result.model;
    if (pos == 0) result.time_to_first_token = SystemClock::instance().now() - start;
    on_chunk(chunk);
    pos = end;
  }
  result.text = content;
  result.finish_reason = "stop";
  stats_.record_call(result, 0);
  return result;
}

Result<EmbedResult> ReflexBackend::embed(const EmbedRequest& request) {
  EmbedResult result;
  result.model = "reflex-hashed-" + std::to_string(config_.embedding_dimension);
  result.dimension = config_.embedding_dimension;
  for (const auto& input : request.inputs) result.embeddings.push_back(hashed_embedding(input, config_.embedding_dimension));
  return result;
}

}  // namespace nadine::llm
