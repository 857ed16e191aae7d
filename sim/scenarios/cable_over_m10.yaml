name: cable_over_m10
description: "One M10 screw with a cable lying across its head; push it aside first."
seed: 1
covers:
  - id: top
    center: [0.0, 0.0, 0.1]
    size: [0.3, 0.2]
fasteners:
  - id: s1
    size: M10
    cover: top
    engaged_length_mm: 12.0
obstacles:
  - id: cable1
    kind: cable
    over: s1
    yaw_deg: 30.0
    size: [0.16, 0.005, 0.0]
    mass: 0.04
