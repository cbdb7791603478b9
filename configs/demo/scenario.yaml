# The demo: nadine-demo plays the world (people arriving, speaking, leaving); each step's `expect`
# is checked against the robot's reply (case-insensitive substrings):
#   contains (all), contains_any (one), not_contains (none), tools (tool calls made),
#   retrieved (in the knowledge/memories the agent retrieved for the prompt), response (any reply).
# `check_memory: TEXT` (with `user:`, optional `absent: true`) asks the memory store
# (nadine-memory list) whether the user's long-term memory holds TEXT.
# `arrive`/`leave` take a user label (at most 64 bytes); `say` speaks as whoever arrived last.
# `over_robot_after_s: S` on a `say`: through the senses the line is said S seconds after the robot
# began its previous answer, over it (a barge-in: the robot must stop); typed, it comes after.
# `people:` says how each visitor reaches the robot's senses (without --text): a face from Debian's
# sample images shown to the camera (crop [x, y, width, height], then scale), and the flite voice
# that speaks their lines into the microphone. Vision gives them their user ids; the labels below
# are what typed mode (--text) uses as ids. The lines are ones pocketsphinx's generic en-US model
# hears right in these voices ("Sarah" it hears as "Anne", so the visitor is Sarah).
title: "Nadine meets Sarah, twice, and then Ben"
timeout_s: 45
people:
  u-sarah:
    name: Sarah
    face: {image: /usr/lib/python3/dist-packages/skimage/data/astronaut.png, crop: [128, 20, 190, 210], scale: 1.0}  # python3-skimage
    voice: slt
  u-ben:
    name: Ben
    face: {image: /usr/share/doc/libdlib19.1/examples/faces/Tom_Cruise_avp_2014_4.jpg, crop: [0, 120, 565, 620], scale: 0.24}  # libdlib19.1
    voice: rms
steps:
  - arrive: u-sarah
    note: "A visitor walks up to the robot. Nadine has never seen her."
    expect: {response: true, not_contains: ["welcome back"]}
  - say: "Hello! My name is Sarah and I grow tomatoes in my garden."
    expect: {contains: ["Sarah"]}
  - say: "I also love hiking in the mountains."
    expect: {response: true}
  - say: "Are you a robot?"
    note: "A long answer. Sarah does not wait for the end of it."
    expect: {response: true}
  - say: "Thank you very much."
    over_robot_after_s: 2.5   # through the senses: said 2.5 s into the robot's answer (typed: after it)
    note: "Sarah talks over the robot: the echo canceller lets her voice through, and the robot stops to listen."
    expect: {response: true}
  - say: "When is the gallery of the lab open?"
    note: "A question the knowledge base answers (configs/knowledge/nadine_lab_faq.md): the answer must give the opening hours."
    expect: {contains: ["Tuesday to Saturday", "10 am to 5 pm"], retrieved: ["Tuesday to Saturday"]}
  - say: "What is the weather in Geneva today?"
    note: "No network: the weather tool cannot reach its service."
    expect: {tools: ["weather"], contains_any: ["not reachable", "cannot reach", "can't reach", "unavailable", "not available", "couldn't", "could not"]}
  - say: "Thank you, goodbye!"
    expect: {response: true}
  - leave: u-sarah
    note: "Sarah walks away; the camera no longer sees her."
  - arrive: u-sarah
    note: "Later that day Sarah comes back."
    expect: {contains: ["Sarah"], contains_any: ["tomato", "hiking", "garden"]}
  - say: "What did I tell you about my garden?"
    expect: {contains_any: ["tomato", "garden"]}
  - leave: u-sarah
  - arrive: u-ben
    note: "A second visitor. He must not be taken for Sarah."
    expect: {response: true, not_contains: ["Sarah", "tomato"]}
  - say: "Hi, my name is Ben."
    expect: {contains: ["Ben"], not_contains: ["Sarah"]}
  - say: "What's my name?"
    expect: {contains: ["Ben"], not_contains: ["Sarah"]}
  - check_memory: "tomatoes in my garden"
    user: u-sarah
    note: "Sarah's words are in her long-term memory, and not in Ben's."
  - check_memory: "tomatoes"
    user: u-ben
    absent: true
  - leave: u-ben
