# Calibration course for the adaptation polynomials (20)-(22): 1 m of flat run-up, then 2.5 m
# of blocks terrain (segment T). Used by scripts/calibrate-adaptation only; it is not part of
# the evaluation courses (different seed and relief from the testbed).
name: calib_blocks
width: 0.91
seed: 71
waypoints: [[0.0, 0.0], [3.8, 0.0]]
segments:
  - {name: R, type: flat, length: 1.0, surface: wood}
  # As hard as testbed C: up to 113 % of the ground clearance, neighbouring steps within the
  # largest stride height of Table 2; random per terrain seed.
  - {name: T, type: blocks, length: 2.5, max_height: 0.226, block_size: 0.2, max_step: 0.1318}
