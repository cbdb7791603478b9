#pragma once
// A demo scenario: the world's side of a conversation (people arriving, speaking, leaving) and
// what the robot's reply to each step must show. Parsed from configs/demo/scenario.yaml.
#include <map>
#include <string>
#include <vector>

#include "nadine/common/result.h"

namespace nadine::demo {

struct Expectation {
  std::vector<std::string> contains;      // every one, case-insensitive
  std::vector<std::string> contains_any;  // at least one
  std::vector<std::string> not_contains;  // none
  std::vector<std::string> tools;         // tool calls that must have been made
  std::vector<std::string> retrieved;     // each must occur in the retrieved knowledge/memories (retrieved_json)
  bool response = false;                  // a reply is required at all
  bool empty() const {
    return contains.empty() && contains_any.empty() && not_contains.empty() && tools.empty() && retrieved.empty() && !response;
  }
};

enum class StepKind { kArrive, kSay, kLeave, kCheckMemory };

struct Step {
  StepKind kind = StepKind::kSay;
  std::string user;         // user id (at most nadine::kMaxUserIdBytes = 64 bytes)
  std::string person;       // display label in the transcript ("Anna")
  std::string text;         // kSay: what the person says; kCheckMemory: text that must be stored
  std::string note;         // printed before the step
  bool absent = false;      // kCheckMemory: the text must NOT be in this user's memory
  // kSay through the senses: spoken this long after the robot began its previous answer, over it
  // (a barge-in: the robot must stop). Negative: after the robot finished, as people do.
  double over_robot_after_s = -1;
  Expectation expect;
};

// How a visitor appears to the robot's sensors when the demo is not typed (--text).
struct Person {
  std::string name;            // display label in the transcript ("Sarah")
  std::string face_image;      // a Debian sample image shown to the camera
  std::vector<int> face_crop;  // x, y, width, height; empty: the whole image
  double face_scale = 1.0;
  std::string voice = "slt";   // flite voice speaking the visitor's lines
};

struct Scenario {
  std::string title;
  std::map<std::string, Person> people;  // by user label
  double timeout_s = 30;    // per step, for the robot's whole reply
  std::vector<Step> steps;
};


// Checks `text` and `tools_used` against `e`; returns the first violated expectation, or "".
std::string check_expectation(const Expectation& e, const std::string& text, const std::vector<std::string>& tools_used,
                              bool responded, const std::string& retrieved_json = "");

Result<Scenario> load_scenario(const std::string& path);

}  // namespace nadine::demo
