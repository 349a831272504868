weaver_add_module(kinematics
  SOURCES leg_kinematics.cc leg_ik.cc
  PUBLIC_DEPS weaver::model)

weaver_add_test(kinematics_test
  SOURCES leg_kinematics_test.cc leg_ik_test.cc
  DEPS weaver::kinematics
  LABELS unit)
