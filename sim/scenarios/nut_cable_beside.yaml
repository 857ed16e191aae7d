name: nut_cable_beside
description: 'Two nuts with a cable lying on the cover against a flank (what a push leaves beside a nut
  in generated packs gen-0-0003 and gen-0-0012). The open fingers of every pair of flats come down on
  the cable: the grasp names it, a push moves it, and the push forgets where the fingers met it, so that
  explore and grasp do not keep out of a place the cable has left.'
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
    at: [-0.06, 0.0]
    engaged_length_mm: 6.0
    breakaway_torque: 0.15
    running_torque: 0.03
  - id: n2
    kind: nut
    size: M10
    cover: top
    at: [0.06, 0.0]
    engaged_length_mm: 7.0
    breakaway_torque: 0.2
    running_torque: 0.04
obstacles:
  - id: cable1
    kind: cable
    over: n1
    offset: [0.0, 0.0117]
    yaw_deg: 0.0
    size: [0.08, 0.0045, 0.0]
    mass: 0.04
  - id: cable2
    kind: cable
    over: n2
    offset: [-0.0067, 0.0116]
    yaw_deg: 30.0
    size: [0.08, 0.0041, 0.0]
    mass: 0.04
