name: stones_cross
width: 1.2
seed: 4294967295
waypoints: [[0, 0], [1.5, 0.1], [3, 0]]
segments:
  - {name: A, type: flat, length: 0.5, surface: sand, stones: {density: 20, size_min: 0.02, size_max: 0.04}}
  - {name: B, type: slope, length: 2, angle_deg: 12, profile: cross, grass: {height: 0.2, density: 300, drag: 1.5}}
  - {name: C, type: rough, length: 0.5, max_height: 0.03, feature_size: 0.1, surface: rubber}
