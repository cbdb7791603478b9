#pragma once
// Configuration of the agent (section `agent:` of the robot config).
#include <string>
#include <vector>

#include "nadine/common/config.h"

namespace nadine::agent {

struct AgentConfig {
  // Persona (the system message).
  std::string robot_name = "Nadine";
  std::string role = "a social robot who welcomes visitors, chats with them and answers their questions";
  std::string personality = "warm, curious and a little playful; calm and patient";
  // Who built the robot: in the structured context for "who made you?" (not in the prompt text).
  std::string built_by = "Professor Nadia Magnenat-Thalmann's team at NTU Singapore and MIRALab, University of Geneva";
  std::string speaking_style =
      "Speak in short, natural sentences for speech: no lists, no URLs, no markdown, no emojis.";

  // Services.
  std::string llm_address = "127.0.0.1:50051";
  std::string tools_address = "127.0.0.1:50052";
  std::string memory_address = "127.0.0.1:50053";

  // Budgets and limits (agent-llm.md §4.4).
  int turn_budget_ms = 8000;           // wall clock for a whole turn
  int speculation_timeout_ms = 5000;   // a tentative turn neither confirmed nor cancelled this long is dropped
  int llm_timeout_ms = 6000;           // one LLM call
  int contextualise_timeout_ms = 1500;
  int retrieve_timeout_ms = 1000;
  int tool_timeout_ms = 4000;
  int max_tool_calls = 3;
  int max_llm_calls = 4;
  int knowledge_k = 5;
  int episodic_k = 5;
  int history_token_budget = 1500;     // chat history cut from the old end
  std::string tool_mode = "native";    // native (OpenAI tools) | text (ReAct format in the prompt)
  bool single_system_message = false;  // join persona and instructions for one-system templates

  // Ablations (paper §4): each off removes exactly its block from the prompt.
  bool use_tools = true;
  bool use_memory = true;              // long-term (episodic) memories
  bool use_knowledge = true;
  bool use_affect = true;              // the robot's emotion and mood block
  // Rewrite the question with the history before retrieval (memory.md §4): always (every turn
  // with history), auto (only when the utterance refers back to the conversation; the raw
  // utterance is retrieved in parallel with the rewrite), never. YAML true/false mean always/never.
  std::string contextualise = "auto";

  // Sessions.
  int session_timeout_ms = 30000;      // a user gone this long ends the session
  bool greet_returning_users = true;   // greet a known user by name with something from the last visit
  bool greet_new_users = true;
  std::string greeting_new = "Hello! I'm {robot}. What's your name?";
  std::string greeting_returning = "Welcome back, {name}!";
  std::string greeting_recall = "Last time you told me: \"{memory}\"";

  // Turn journal (<data_dir>/agent_turns.jsonl): the newest turns republished on dialogue/turn at
  // start, so none is lost when the agent dies before memory-store has matched it. 0 = off.
  int journal_turns = 200;
  int journal_max_age_s = 0;           // 0: replay the kept turns whatever their age

  std::vector<std::string> gestures = {"none", "nod", "wave", "bow", "shrug", "head_tilt", "head_shake", "think"};
  std::string apology = "Sorry, I couldn't work that out just now.";
  std::string timeout_apology = "Sorry, I'm a bit slow right now. Could you say that again?";
};

AgentConfig read_agent_config(ConfigNode node);

}  // namespace nadine::agent
