name: odd
width: 0.91
seed: 1.5
extra: {a: [1, 2]}
waypoints: [[0, 0]]
segments:
  - {name: A, type: hill, length: 1}
  - {name: A, type: blocks, length: 1e3, max_height: .nan, block_size: -1, max_step: 0.01}
  - [1, 2]
