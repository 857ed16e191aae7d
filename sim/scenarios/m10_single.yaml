name: m10_single
description: "One tightened M10 screw on a horizontal cover, nothing in the way."
seed: 1
covers:
  - id: top
    center: [0.0, 0.0, 0.1]
    size: [0.3, 0.2]
fasteners:
  - id: s1
    size: M10
    cover: top
    at: [0.0, 0.0]
    engaged_length_mm: 12.0
