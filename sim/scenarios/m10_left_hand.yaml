name: m10_left_hand
description: "One left-hand M10 screw: it loosens clockwise."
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
    hand: left
