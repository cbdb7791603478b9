# Issue #19: a user id of 64 bytes (the bound on every topic and RPC), here a URN around a UUID and
# a badge number, goes through the whole robot: greeted, answered, remembered under the whole id.
title: "A 64-byte user id"
timeout_s: 45
steps:
  - arrive: "urn:uuid:0f8fad5b-d9cb-469f-a165-70867728950e:badge-000012345678"
    person: Mei
    expect: {response: true, not_contains: ["welcome back"]}
  - say: "Hello! My name is Mei and I keep bees on my roof."
    expect: {contains: ["Mei"]}
  - leave: "urn:uuid:0f8fad5b-d9cb-469f-a165-70867728950e:badge-000012345678"
  - check_memory: "I keep bees on my roof"
