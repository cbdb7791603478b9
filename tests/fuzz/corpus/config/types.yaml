robot: {name: "N\xe9", domain: 0x10, log_level: warn}
list: [1, 2.5, -3, .inf, .nan, ~, "x"]
nested: {a: {b: {c: [1, {d: 2}]}}}
