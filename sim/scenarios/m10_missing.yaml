name: m10_missing
description: "The drawing lists one M10 screw that is not in the pack."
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
    fault: missing
