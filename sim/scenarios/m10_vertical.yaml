name: m10_vertical
description: "One M10 screw on a vertical cover facing +x."
seed: 1
tray:
  height: 0.096
covers:
  - id: side
    center: [0.304, 0.0, 0.05]
    normal: "+x"
    size: [0.3, 0.08]
fasteners:
  - id: s1
    size: M10
    cover: side
    engaged_length_mm: 12.0
