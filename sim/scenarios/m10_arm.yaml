name: m10_arm
description: "One M10 screw unfastened by the nut-runner on a KUKA iiwa arm (slower than the stage)."
seed: 1
carrier: kuka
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
