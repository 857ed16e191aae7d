name: tilted_cover
description: "A cover tilted 20° from level: an M8 screw, a fine-pitch M10×1.25 screw and a hand-tight M8 nut."
seed: 1
covers:
  - id: slope
    center: [0.0, 0.0, 0.12]
    normal: [0.0, -0.342, 0.94]
    size: [0.3, 0.16]
fasteners:
  - id: s1
    size: M8
    cover: slope
    at: [-0.08, 0.0]
    engaged_length_mm: 10.0
  - id: s2
    size: M10
    pitch_mm: 1.25
    cover: slope
    at: [0.0, 0.02]
    engaged_length_mm: 12.0
  - id: n1
    kind: nut
    size: M8
    cover: slope
    at: [0.08, -0.01]
    engaged_length_mm: 6.0
