name: dense_pushed_foam
description: "A corner of a generated pack: foam blocks over an M6 and an M8 screw 36-50 mm from their neighbours; a first stroke can leave a foam corner over the M6 and the pushed foam lies beside an M8 nut."
seed: 0
tray:
  height: 0.096
covers:
  - id: top
    center: [0.0, 0.0, 0.1]
    size: [0.56, 0.36]
fasteners:
  - id: s10
    size: M6
    cover: top
    at: [-0.2503, 0.1291]
    tilt_deg: [1.51, 1.93]
    engaged_length_mm: 7.6
  - id: s21
    size: M6
    cover: top
    at: [-0.2365, 0.0828]
    tilt_deg: [-2.81, 0.67]
    engaged_length_mm: 8.9
    initial_travel_mm: 2.6
  - id: n39
    kind: nut
    size: M8
    cover: top
    at: [-0.209, 0.1505]
    tilt_deg: [-1.05, -1.49]
    engaged_length_mm: 5.2
    breakaway_torque: 0.229
    running_torque: 0.046
  - id: s46
    size: M8
    cover: top
    at: [-0.1757, 0.109]
    tilt_deg: [-0.9, 1.81]
    engaged_length_mm: 9.8
obstacles:
  - id: foam1
    kind: foam
    over: s10
    size: [0.046, 0.046, 0.022]
    mass: 0.02
  - id: foam6
    kind: foam
    over: s46
    size: [0.04, 0.04, 0.016]
    mass: 0.02
