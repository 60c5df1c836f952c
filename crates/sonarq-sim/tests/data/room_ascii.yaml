# P2 image, inverted: negate 1
image: room_ascii.pgm
resolution: 0.1
origin:
  - -0.5
  - -0.5
  - 0.0
negate: 1
occupied_thresh: 0.65
free_thresh: 0.196
mode: trinary
