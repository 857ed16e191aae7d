name: pack4
description: "A small module cover with four M8 screws, one of them seized."
seed: 4
covers:
  - id: top
    center: [0.0, 0.0, 0.1]
    size: [0.3, 0.2]
fasteners:
  - {id: s1, size: M8, cover: top, at: [-0.1, -0.06], engaged_length_mm: 8.0}
  - {id: s2, size: M8, cover: top, at: [0.1, -0.06], engaged_length_mm: 8.0}
  - {id: s3, size: M8, cover: top, at: [0.1, 0.06], engaged_length_mm: 8.0, fault: seized}
  - {id: s4, size: M8, cover: top, at: [-0.1, 0.06], engaged_length_mm: 8.0}
