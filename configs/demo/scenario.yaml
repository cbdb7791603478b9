# The demo: nadine-demo plays the world (people arriving, speaking, leaving); each step's `expect`
# is checked against the robot's reply (case-insensitive substrings):
#   contains (all), contains_any (one), not_contains (none), tools (tool calls made),
#   retrieved (in the knowledge/memories the agent retrieved for the prompt), response (any reply).
# `check_memory: TEXT` (with `user:`, optional `absent: true`) asks the memory store
# (nadine-memory list) whether the user's long-term memory holds TEXT.
# `arrive`/`leave` take a user id (at most 11 characters); `say` speaks as whoever arrived last.
title: "Nadine meets Anna, twice, and then Ben"
timeout_s: 45
steps:
  - arrive: u-anna
    person: Anna
    note: "A visitor walks up to the robot. Nadine has never seen her."
    expect: {response: true, not_contains: ["welcome back"]}
  - say: "Hello! My name is Anna and I grow tomatoes in my garden."
    expect: {contains: ["Anna"]}
  - say: "I also love hiking in the mountains."
    expect: {response: true}
  - say: "When is the gallery of the lab open?"
    note: "A question the knowledge base answers (configs/knowledge/nadine_lab_faq.md)."
    expect: {response: true, retrieved: ["Tuesday to Saturday"]}
  - say: "What's the weather in Geneva today?"
    note: "No network: the weather tool cannot reach its service."
    expect: {tools: ["weather"], contains_any: ["not reachable", "cannot reach", "can't reach", "unavailable", "not available", "couldn't", "could not"]}
  - say: "Thank you, goodbye!"
    expect: {response: true}
  - leave: u-anna
    note: "Anna walks away; the camera no longer sees her."
  - arrive: u-anna
    note: "Later that day Anna comes back."
    expect: {contains: ["Anna"], contains_any: ["tomato", "hiking", "garden"]}
  - say: "Do you remember what I told you about my garden?"
    expect: {contains_any: ["tomato", "garden"]}
  - leave: u-anna
  - arrive: u-ben
    person: Ben
    note: "A second visitor. He must not be taken for Anna."
    expect: {response: true, not_contains: ["Anna", "tomato"]}
  - say: "Hi, I'm Ben."
    expect: {contains: ["Ben"], not_contains: ["Anna"]}
  - say: "What's my name?"
    expect: {contains: ["Ben"], not_contains: ["Anna"]}
  - check_memory: "I grow tomatoes in my garden"
    user: u-anna
    note: "Anna's words are in her long-term memory, and not in Ben's."
  - check_memory: "tomatoes"
    user: u-ben
    absent: true
  - leave: u-ben
