image: 'room.png'
resolution: 0.1
origin: [2.0, 1.0, 1.5707963267948966]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
