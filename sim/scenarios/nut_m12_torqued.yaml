name: nut_m12_torqued
description: "One torqued M12 nut on a stud (50 N·m breakaway, beyond the fingers): the deep-socket runner's socket path."
seed: 1
covers:
  - id: top
    center: [0.0, 0.0, 0.1]
    size: [0.3, 0.2]
fasteners:
  - id: n1
    kind: nut
    size: M12
    cover: top
    tightening: torqued
    engaged_length_mm: 8.0
