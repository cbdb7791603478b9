# No steps: nadine-bench-e2e runs `nadine-demo --keep-running` with this to bring the mesh up and
# then drives the conversation itself.
title: "Mesh for nadine-bench-e2e"
steps: []
