name: m16_m20_row
description: "Torqued M10, M16 and M20 screws in a row: the nut-runner for the M10, the high-torque runner (300 N·m) for the M16 (110 N·m) and M20 (200 N·m)."
seed: 3
covers:
  - id: top
    center: [0.0, 0.0, 0.1]
    size: [0.5, 0.2]
fasteners:
  - id: s1
    size: M16
    cover: top
    at: [-0.07, 0.0]
    engaged_length_mm: 10.0
  - id: s2
    size: M10
    cover: top
    at: [0.0, 0.0]
    engaged_length_mm: 8.0
  - id: s3
    size: M20
    cover: top
    at: [0.07, 0.0]
    engaged_length_mm: 10.0
