# 1 m of walking on flat ground from the start at x = 0.5 m.
name: flat_1m
width: 0.91
seed: 2
waypoints: [[0.0, 0.0], [1.5, 0.0]]
segments:
  - {name: A, type: flat, length: 2.0, surface: wood}
