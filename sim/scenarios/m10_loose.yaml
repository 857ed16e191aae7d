name: m10_loose
description: "One M10 screw, hand tight and already backed out 3 mm."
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
    initial_travel_mm: 3.0
    breakaway_torque: 2.0
    running_torque: 0.3
