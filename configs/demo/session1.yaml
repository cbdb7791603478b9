# First of two sessions played by separate nadine-demo runs on one data directory (every service
# is stopped in between): Anna introduces herself and leaves.
title: "Session 1: Anna introduces herself"
timeout_s: 45
steps:
  - arrive: u-anna
    person: Anna
    expect: {response: true, not_contains: ["welcome back"]}
  - say: "Hello! My name is Anna and I grow tomatoes in my garden."
    expect: {contains: ["Anna"]}
  - say: "I also love hiking in the mountains."
    expect: {response: true}
  - say: "Goodbye!"
    expect: {response: true}
  - leave: u-anna
