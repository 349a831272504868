name: broken
width: 0.91
seed: 3
waypoints: [[0.0, 0.0], [2.0, 0.0]]
segments:
  - {name: A, type: flat, length: 1.0, surface: plastic}
  - {name: B, type: blocks, length: 1.0, max_height: 0.9, block_size: 0.2}
