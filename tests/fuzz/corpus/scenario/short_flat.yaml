# A 2.5 m flat course for quick end-to-end tests.
name: short_flat
width: 0.91
seed: 3
waypoints: [[0.0, 0.0], [1.6, 0.0]]
segments:
  - {name: A, type: flat, length: 1.0, surface: plastic}
  - {name: B, type: rough, length: 1.5, max_height: 0.02, feature_size: 0.05}
