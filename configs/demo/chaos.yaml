# The chaos run (nadine-demo --chaos, tests/system/chaos_test.cpp): the demo conversation with a
# service SIGKILLed before each arrival and each utterance. What must hold: every turn is answered,
# names survive, the tools work, Ben is not Anna, and every user turn reaches the memory store.
# (Recalling the words of a session whose agent was killed is not expected: see the report.)
title: "Chaos: the demo conversation while every service is killed in turn"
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
    expect: {contains: ["Anna"]}
  - say: "What's my name?"
    expect: {contains: ["Anna"]}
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
