name: m10_tilted
description: "One M10 screw tilted 4° off the cover normal."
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
    tilt_deg: [4.0, -2.0]
