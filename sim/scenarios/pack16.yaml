name: pack16
description: >-
  Sixteen fasteners on two planes: a horizontal module cover with screws, three hand-tight
  nuts on studs, a cable and a foam block lying over fasteners; a vertical side cover with five
  screws; one each seized, stripped, missing and cross-threaded.
seed: 16
tray:
  size: [0.6, 0.4]
  height: 0.096
covers:
  - id: top
    center: [0.0, 0.0, 0.1]
    size: [0.56, 0.36]
  - id: side
    center: [0.304, 0.0, 0.048]
    normal: "+x"
    size: [0.36, 0.08]
    color: [0.3, 0.45, 0.5, 1.0]
fasteners:
  - {id: t1, size: M10, cover: top, at: [-0.22, -0.14], engaged_length_mm: 10.0}
  - {id: t2, size: M10, cover: top, at: [-0.07, -0.14], engaged_length_mm: 10.0}
  - {id: t3, size: M10, cover: top, at: [0.07, -0.14], engaged_length_mm: 10.0, fault: seized}
  - {id: t4, size: M10, cover: top, at: [0.22, -0.14], engaged_length_mm: 10.0}
  - {id: t5, size: M8, cover: top, at: [-0.22, 0.0], engaged_length_mm: 10.0}
  - {id: t6, size: M8, cover: top, at: [-0.07, 0.0], engaged_length_mm: 10.0, fault: stripped}
  - {id: t7, size: M8, cover: top, at: [0.07, 0.0], engaged_length_mm: 10.0, fault: cross-threaded}
  - {id: t8, size: M12, cover: top, at: [0.22, 0.0], engaged_length_mm: 14.0}
  - {id: n1, kind: nut, size: M8, cover: top, at: [-0.2, 0.13], engaged_length_mm: 6.0, breakaway_torque: 0.15, running_torque: 0.03}
  - {id: n2, kind: nut, size: M8, cover: top, at: [0.0, 0.13], engaged_length_mm: 6.0, breakaway_torque: 0.15, running_torque: 0.03}
  - {id: n3, kind: nut, size: M8, cover: top, at: [0.2, 0.13], engaged_length_mm: 6.0, breakaway_torque: 0.15, running_torque: 0.03}
  - {id: v1, size: M6, cover: side, at: [-0.14, 0.0], engaged_length_mm: 8.0}
  - {id: v2, size: M6, cover: side, at: [-0.07, 0.0], engaged_length_mm: 8.0}
  - {id: v3, size: M6, cover: side, at: [0.0, 0.0], engaged_length_mm: 8.0, fault: missing}
  - {id: v4, size: M6, cover: side, at: [0.07, 0.0], engaged_length_mm: 8.0}
  - {id: v5, size: M6, cover: side, at: [0.14, 0.0], engaged_length_mm: 8.0}
obstacles:
  - {id: cable1, kind: cable, over: t2, yaw_deg: 20.0, size: [0.18, 0.005, 0.0], mass: 0.04}
  - {id: foam1, kind: foam, over: t5, size: [0.05, 0.05, 0.025], mass: 0.02}
