weaver_add_module(common
  SOURCES config.cc
  PUBLIC_DEPS Eigen3::Eigen
  PRIVATE_DEPS yaml-cpp)

weaver_add_test(common_test
  SOURCES config_test.cc angles_test.cc
  DEPS weaver::common
  LABELS unit)
