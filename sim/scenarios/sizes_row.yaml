name: sizes_row
description: "One screw of every ISO size M5–M20 in a row."
seed: 3
covers:
  - id: top
    center: [0.0, 0.0, 0.1]
    size: [0.5, 0.2]
fasteners:
  - id: m5
    size: M5
    cover: top
    at: [-0.18, 0.0]
    engaged_length_mm: 8.0
  - id: m6
    size: M6
    cover: top
    at: [-0.12, 0.0]
    engaged_length_mm: 8.0
  - id: m8
    size: M8
    cover: top
    at: [-0.06, 0.0]
    engaged_length_mm: 8.0
  - id: m10
    size: M10
    cover: top
    at: [0.00, 0.0]
    engaged_length_mm: 8.0
  - id: m12
    size: M12
    cover: top
    at: [0.06, 0.0]
    engaged_length_mm: 8.0
  - id: m16
    size: M16
    cover: top
    at: [0.12, 0.0]
    engaged_length_mm: 8.0
  - id: m20
    size: M20
    cover: top
    at: [0.18, 0.0]
    engaged_length_mm: 8.0
