# 10 m of flat ground: top speed and CoT on flat ground (paper sec 6.1: ~0.35 m/s, CoT ~10).
name: flat_long
width: 0.91
seed: 4
waypoints: [[0.0, 0.0], [10.6, 0.0]]
segments:
  - {name: A, type: flat, length: 1.5, surface: plastic}
  - {name: B, type: flat, length: 8.0, surface: plastic}
  - {name: C, type: flat, length: 2.0, surface: plastic}
