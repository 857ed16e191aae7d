name: m10_cross_threaded
description: "One M10 screw on a horizontal cover that is cross-threaded."
seed: 2
covers:
  - id: top
    center: [0.0, 0.0, 0.1]
    size: [0.3, 0.2]
fasteners:
  - id: s1
    size: M10
    cover: top
    engaged_length_mm: 12.0
    fault: cross-threaded
