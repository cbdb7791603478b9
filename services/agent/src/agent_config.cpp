#include "nadine/agent/agent_config.h"

#include <algorithm>

namespace nadine::agent {

AgentConfig read_agent_config(ConfigNode node) {
  AgentConfig c;
  node.get("robot_name", c.robot_name);
  node.get("role", c.role);
  node.get("personality", c.personality);
  node.get("built_by", c.built_by);
  node.get("speaking_style", c.speaking_style);
  node.get("llm_address", c.llm_address);
  node.get("tools_address", c.tools_address);
  node.get("memory_address", c.memory_address);
  node.get("turn_budget_ms", c.turn_budget_ms, 500, 120000);
  node.get("speculation_timeout_ms", c.speculation_timeout_ms, 100, 60000);
  node.get("llm_timeout_ms", c.llm_timeout_ms, 100, 120000);
  node.get("contextualise_timeout_ms", c.contextualise_timeout_ms, 50, 30000);
  node.get("retrieve_timeout_ms", c.retrieve_timeout_ms, 50, 30000);
  node.get("tool_timeout_ms", c.tool_timeout_ms, 100, 60000);
  node.get("max_tool_calls", c.max_tool_calls, 0, 10);
  node.get("max_llm_calls", c.max_llm_calls, 1, 10);
  node.get("knowledge_k", c.knowledge_k, 0, 50);
  node.get("episodic_k", c.episodic_k, 0, 50);
  node.get("history_token_budget", c.history_token_budget, 0, 100000);
  node.get_choice("tool_mode", c.tool_mode, {"native", "text"});
  node.get("single_system_message", c.single_system_message);
  node.get("use_tools", c.use_tools);
  node.get("use_memory", c.use_memory);
  node.get("use_knowledge", c.use_knowledge);
  node.get("use_affect", c.use_affect);
  {
    // A choice; the boolean this key used to be still means what it meant (true = every turn).
    std::string mode = c.contextualise;
    node.get("contextualise", mode);
    if (mode == "true") mode = "always";
    if (mode == "false") mode = "never";
    if (mode != "always" && mode != "auto" && mode != "never")
      node.fail("contextualise", "'" + mode + "' is not one of always, auto, never");
    c.contextualise = mode;
  }
  node.get("session_timeout_ms", c.session_timeout_ms, 1000, 3600000);
  node.get("greet_returning_users", c.greet_returning_users);
  node.get("greet_new_users", c.greet_new_users);
  node.get("greeting_new", c.greeting_new);
  node.get("greeting_returning", c.greeting_returning);
  node.get("greeting_recall", c.greeting_recall);
  node.get("journal_turns", c.journal_turns, 0, 100000);
  node.get("journal_max_age_s", c.journal_max_age_s, 0, 365 * 86400);
  node.get("gestures", c.gestures);
  node.get("apology", c.apology);
  node.get("timeout_apology", c.timeout_apology);
  node.finish();
  if (c.gestures.empty() || c.gestures.front() != "none") {
    if (std::find(c.gestures.begin(), c.gestures.end(), "none") == c.gestures.end()) c.gestures.insert(c.gestures.begin(), "none");
  }
  return c;
}

}  // namespace nadine::agent
