# The fault campaign of issue 14: `weaver experiment --faults config/faults.yaml --runs 2
# --jobs 2 --out out/faults`. Every case is the grass course (sec 5.3) with one fault,
# injected at the robot interface (stack/fault_injector.h); the camera faults start where the
# grass does (segment B), the others 11 s into the run (walking on A, 3 s after the 8 s stand
# of vio.stand_time).
# Targets: servo = JointIndex 0-29 (leg-major: leg 1 coxa = 0 ... leg 6 tarsus = 29), bus 0
# (legs 1-3) or 1 (legs 4-6), leg = paper number 1-6. The two lengths of the bus timeout and
# of the NaN reading sit either side of controller.stale_timeout (0.1 s): a glitch the robot
# rides through, and a loss it must stop for.
scenario: grass
mode: combined
cases:
  - name: camera_blackout
    faults: [{kind: camera_blackout, segment: B}]
  - name: camera_frozen
    faults: [{kind: camera_frozen, segment: B, duration: 10}]
  - name: camera_noise
    faults: [{kind: camera_noise, segment: B, duration: 10, magnitude: 40}]
  - name: imu_dropout
    faults: [{kind: imu_dropout, at: 11.0}]
  - name: imu_stale_stamp
    faults: [{kind: imu_stale_stamp, at: 11.0}]
  - name: imu_bias
    faults: [{kind: imu_bias, at: 11.0, magnitude: 0.2}]
  - name: bus_glitch
    faults: [{kind: bus_timeout, at: 11.0, duration: 0.05, target: 0}]
  - name: bus_lost
    faults: [{kind: bus_timeout, at: 11.0, duration: 1.0, target: 1}]
  - name: bus_corrupt
    faults: [{kind: bus_corrupt, at: 11.0, duration: 2.0, target: 7}]
  - name: servo_overload
    faults: [{kind: servo_overload, at: 11.0, target: 8}]
  - name: servo_overheat
    faults: [{kind: servo_overheat, at: 11.0, target: 13}]
  - name: dead_leg
    faults: [{kind: dead_leg, at: 11.0, target: 5}]
  - name: nan_glitch
    faults: [{kind: nan_reading, at: 11.0, duration: 0.03, target: 3}]
  - name: nan_lasting
    faults: [{kind: nan_reading, at: 11.0, duration: 1.0, target: 3}]
  - name: out_of_range
    faults: [{kind: out_of_range, at: 11.0, duration: 0.05, target: 10, magnitude: 6.0}]
  - name: power_loss
    faults: [{kind: power_loss, at: 11.0}]
