name: &n anchors
width: 0.91
seed: 7
waypoints: &w [[0, 0], [2, 0]]
segments:
  - &a {name: A, type: flat, length: 1.0, surface: wood}
  - {<<: *a, name: B}
  - {name: C, type: slope, length: 1.0, angle_deg: 10, profile: up, stones: *w}
