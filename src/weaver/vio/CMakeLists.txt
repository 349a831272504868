# Stereo-visual-inertial-leg odometry: the feature front end (OpenCV), IMU preintegration,
# factors, marginalisation and the sliding-window estimator (Ceres), and the odometry that runs
# them at two rates. synthetic_plane and synthetic_sequence make the synthetic views and walks
# the tests and benchmarks use.
weaver_add_module(vio
  SOURCES affine_patch_refiner.cc feature_tracker.cc feature_tracker_motion.cc imu_preintegration.cc factors.cc marginalization.cc odometry_log.cc
          row_disparity.cc sliding_window_estimator.cc sliding_window_imu.cc visual_inertial_odometry.cc synthetic_plane.cc
          synthetic_sequence.cc
  PUBLIC_DEPS weaver::common ${OpenCV_LIBS} Ceres::ceres)
target_include_directories(weaver_vio SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})

weaver_add_test(vio_test
  SOURCES affine_patch_refiner_test.cc feature_tracker_test.cc imu_preintegration_test.cc factors_test.cc
          row_disparity_test.cc sliding_window_estimator_test.cc odometry_log_test.cc
  DEPS weaver::vio
  LABELS unit)
