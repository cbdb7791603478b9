# Second session, after every service was restarted on the same data directory: Anna is greeted
# by name, the robot recalls what she said, and a newcomer is not taken for her.
title: "Session 2: Anna comes back after a restart of the whole robot"
timeout_s: 45
steps:
  - arrive: u-anna
    person: Anna
    expect: {contains: ["Anna"], contains_any: ["tomato", "hiking", "garden"]}
  - say: "What's my name?"
    expect: {contains: ["Anna"]}
  - check_memory: "I grow tomatoes in my garden"
  - leave: u-anna
  - arrive: u-ben
    person: Ben
    expect: {response: true, not_contains: ["Anna", "tomato"]}
  - leave: u-ben
