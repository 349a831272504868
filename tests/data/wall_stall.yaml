# A flat run-up into blocks up to 0.3 m, which the non-adaptive gait's 0.0989 m swing cannot
# climb: the robot stalls, stepping and turning in place, for as long as it is allowed to. For
# reproducing the VIO's yaw drift while a robot stalls (docs/vio.md, "What is left").
name: wall_stall
width: 0.91
seed: 3
waypoints: [[0.0, 0.0], [2.5, 0.0]]
segments:
  - {name: A, type: flat, length: 1.0, surface: wood}
  - {name: B, type: blocks, length: 1.5, max_height: 0.3, block_size: 0.5, max_step: 0.3}
