weaver_add_module(control
  SOURCES impedance_controller.cc stability_margin.cc inclination_controller.cc alignment_table.cc
  PUBLIC_DEPS weaver::kinematics weaver::model weaver::common)

weaver_add_test(control_test
  SOURCES impedance_controller_test.cc stability_margin_test.cc inclination_controller_test.cc
    alignment_table_test.cc
  DEPS weaver::control
  LABELS unit)
