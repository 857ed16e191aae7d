name: nut_m8_left_hand
description: "One hand-tight left-hand M8 nut on a stud: it loosens clockwise, seen from above."
seed: 1
tool:
  start: gripper
covers:
  - id: top
    center: [0.0, 0.0, 0.1]
    size: [0.3, 0.2]
fasteners:
  - id: n1
    kind: nut
    size: M8
    cover: top
    engaged_length_mm: 6.0
    hand: left
    breakaway_torque: 0.15
    running_torque: 0.03
