name: nut_m8_single
description: "One hand-tight M8 nut on a stud, for the gripper (explore, grasp, rotate-release)."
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
    breakaway_torque: 0.15
    running_torque: 0.03
