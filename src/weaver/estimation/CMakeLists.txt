weaver_add_module(estimation
  SOURCES leg_state.cc odometry.cc leg_inertial_odometry.cc odometry_anchor.cc bus_aligned_feet.cc
  PUBLIC_DEPS weaver::model weaver::common
  PRIVATE_DEPS weaver::kinematics)

weaver_add_test(estimation_test
  SOURCES leg_state_test.cc odometry_test.cc leg_inertial_odometry_test.cc
          odometry_anchor_test.cc bus_aligned_feet_test.cc
  DEPS weaver::estimation weaver::kinematics
  LABELS unit)
