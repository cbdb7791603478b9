#pragma once
// When the question rewrite (memory.md §4) is worth an LLM round trip. On a local 300 ms model
// the contextualiser delays every retrieval by a whole call, yet most utterances ("When is
// breakfast served?") can be understood without the conversation. In `auto` mode the agent
// rewrites only an utterance that refers back to it: a pronoun or deictic word ("is it far?",
// "those ones"), a follow-up that opens with a conjunction ("and tomorrow?"), "what about ...",
// or a very short fragment ("why?", "in Paris?"). Mistakes are cheap one way only: a needless
// rewrite costs latency, a missed one costs recall, so the check leans to rewriting.
#include <string>
#include <string_view>
#include <vector>

#include "nadine/agent/types.h"

namespace nadine::agent {

struct ReferenceCheck {
  bool refers_back = false;
  std::string reason;  // why (the word or pattern found), for logs and tests; "" when self-contained
};

// Whether `utterance` needs the chat history to be understood.
ReferenceCheck check_reference(std::string_view utterance);

enum class RewritePlan {
  kNone,        // retrieve with the raw utterance only
  kSequential,  // rewrite, then retrieve with the rewrite only (mode always)
  kParallel,    // retrieve with the raw utterance while rewriting; merge both (mode auto)
};

// `mode` is always | auto | never. No history: never a rewrite (nothing to resolve against).
RewritePlan plan_rewrite(const std::string& mode, bool has_history, std::string_view utterance);

// Both lists of one kind merged: one entry per id with the better score, best first, at most k
// (ties keep the order of `first`, the raw utterance's list).
std::vector<Passage> merge_passages(const std::vector<Passage>& first, const std::vector<Passage>& second, int k);

}  // namespace nadine::agent
