# agent: the SoR-ReAct dialogue manager (services/agent/README.md). Every key is optional.
agent:
  robot_name: Nadine             # the persona's name ("Nadine" takes robot.name)
  role: a social robot who welcomes visitors, chats with them and answers their questions
  personality: warm, curious and a little playful; calm and patient
  built_by: Professor Nadia Magnenat-Thalmann's team at NTU Singapore and MIRALab, University of Geneva  # for "who made you?" (structured context only)
  llm_address: 127.0.0.1:50051   # llm-gateway
  tools_address: 127.0.0.1:50052 # tool-hub
  memory_address: 127.0.0.1:50053  # memory-store
  turn_budget_ms: 8000           # wall clock for a whole turn
  speculation_timeout_ms: 5000   # a tentative utterance's answer waits this long for confirmation, then is dropped
  llm_timeout_ms: 6000           # one LLM call
  contextualise_timeout_ms: 1500 # the question rewrite
  retrieve_timeout_ms: 1000      # Memory.Retrieve
  tool_timeout_ms: 4000          # one Tools.Invoke
  max_tool_calls: 3              # per user turn
  max_llm_calls: 4               # per user turn
  knowledge_k: 5                 # knowledge passages in the prompt
  episodic_k: 5                  # memories of this user in the prompt
  history_token_budget: 1500     # chat history, cut from the old end
  tool_mode: native              # native (OpenAI tools) | text (ReAct format in the prompt)
  single_system_message: false   # join persona and instructions for one-system chat templates
  use_tools: true                # ablations (paper §4): each off removes exactly its prompt block
  use_memory: true
  use_knowledge: true
  use_affect: true
  contextualise: auto            # question rewrite before retrieval: always | auto (only when the utterance refers back) | never
  journal_turns: 200             # turns kept in <data_dir>/agent_turns.jsonl, republished at start (0 = off)
  journal_max_age_s: 0           # republish only turns younger than this (0 = any age)
  session_timeout_ms: 30000      # a user gone this long ends the session
  greet_returning_users: true
  greet_new_users: true
  greeting_new: "Hello! I'm {robot}. What's your name?"
  greeting_returning: "Welcome back, {name}!"
  greeting_recall: "Last time you told me: \"{memory}\""
  gestures: [none, nod, wave, bow, shrug, head_tilt, head_shake, think]
  apology: Sorry, I couldn't work that out just now.
  timeout_apology: Sorry, I'm a bit slow right now. Could you say that again?
