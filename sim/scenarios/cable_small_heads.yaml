name: cable_small_heads
description: 'A corner of generated pack gen-0-0003: two cables of 9 mm across M6 heads, one (183 mm long)
  also over an M8, beside taller M10 heads; one M10 seized. The cable''s height is read over the tool
  footprint only, and a cable pushed off a head onto the cover beside it is stroked just over the head
  top.'
seed: 0
tray:
  height: 0.096
covers:
- id: top
  center:
  - 0.0
  - 0.0
  - 0.1
  size:
  - 0.56
  - 0.36
- id: side-x
  center:
  - 0.304
  - 0.0
  - 0.048
  normal: +x
  size:
  - 0.36
  - 0.08
  color:
  - 0.3
  - 0.45
  - 0.5
  - 1.0
fasteners:
- id: s16
  size: M6
  cover: top
  at:
  - 0.0289
  - -0.0858
  tilt_deg:
  - 0.34
  - -0.16
  engaged_length_mm: 6.4
- id: s20
  cover: top
  at:
  - 0.1156
  - -0.0703
  tilt_deg:
  - 1.27
  - 2.5
  engaged_length_mm: 11.8
- id: s23
  size: M6
  cover: top
  at:
  - 0.067
  - -0.0893
  tilt_deg:
  - 1.11
  - 2.83
  engaged_length_mm: 8.4
- id: s37
  size: M6
  cover: top
  at:
  - 0.0191
  - -0.1608
  tilt_deg:
  - -1.89
  - -0.09
  engaged_length_mm: 8.8
- id: s38
  size: M8
  cover: top
  at:
  - 0.0499
  - -0.021
  tilt_deg:
  - 2.93
  - -2.71
  engaged_length_mm: 12.6
- id: s42
  size: M5
  cover: top
  at:
  - 0.04
  - -0.1257
  tilt_deg:
  - 2.57
  - -1.62
  engaged_length_mm: 7.8
  initial_travel_mm: 1.8
- id: s43
  cover: top
  at:
  - -0.047
  - -0.1428
  tilt_deg:
  - -2.65
  - 0.0
  engaged_length_mm: 10.9
  fault: seized
obstacles:
- id: cable2
  kind: cable
  over: s16
  yaw_deg: 54.6
  size:
  - 0.183
  - 0.0045
  - 0.0
  mass: 0.04
- id: cable5
  kind: cable
  over: s37
  yaw_deg: 120.1
  size:
  - 0.089
  - 0.0046
  - 0.0
  mass: 0.04
