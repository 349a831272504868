# Calibration course for the adaptation polynomials (20)-(22): 1 m of flat run-up, then 2.5 m
# of rough terrain (segment T). Used by scripts/calibrate-adaptation only; it is not part of
# the evaluation courses (different seed and relief from the testbed).
name: calib_rough_low
width: 0.91
seed: 71
waypoints: [[0.0, 0.0], [3.8, 0.0]]
segments:
  - {name: R, type: flat, length: 1.0, surface: wood}
  - {name: T, type: rough, length: 2.5, max_height: 0.03, feature_size: 0.06}
