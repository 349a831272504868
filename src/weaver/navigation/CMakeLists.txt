weaver_add_module(navigation
  SOURCES path_follower.cc odometry.cc leg_inertial_odometry.cc
  PUBLIC_DEPS weaver::common)

weaver_add_test(navigation_test
  SOURCES path_follower_test.cc odometry_test.cc leg_inertial_odometry_test.cc
  DEPS weaver::navigation
  LABELS unit)
