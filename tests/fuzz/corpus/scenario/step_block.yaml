# One row of 6 cm blocks after a flat run-up: the robot must step onto them and walk on.
name: step_block
width: 0.91
seed: 5
waypoints: [[0.0, 0.0], [2.3, 0.0]]
segments:
  - {name: A, type: flat, length: 1.2, surface: wood}
  - {name: B, type: blocks, length: 1.4, max_height: 0.06, block_size: 0.35}
