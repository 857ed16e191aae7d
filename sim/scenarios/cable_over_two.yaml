name: cable_over_two
description: "One cable lying across two M10 screw heads 50 mm apart: one push clears both."
seed: 1
covers:
  - id: top
    center: [0.0, 0.0, 0.1]
    size: [0.3, 0.2]
fasteners:
  - id: s1
    size: M10
    cover: top
    at: [-0.025, 0.0]
    engaged_length_mm: 12.0
  - id: s2
    size: M10
    cover: top
    at: [0.025, 0.0]
    engaged_length_mm: 12.0
obstacles:
  - id: cable1
    kind: cable
    over: [s1, s2]
    size: [0.2, 0.005, 0.0]
    mass: 0.04
