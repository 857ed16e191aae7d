name: foam_over_m10
description: "One M10 screw under a foam block; push it aside first."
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
  - id: foam1
    kind: foam
    over: s1
    size: [0.05, 0.05, 0.025]
    mass: 0.02
