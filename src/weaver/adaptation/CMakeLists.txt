weaver_add_module(adaptation
  SOURCES adaptation.cc calibration.cc
  PUBLIC_DEPS weaver::common)

weaver_add_test(adaptation_test
  SOURCES adaptation_test.cc calibration_test.cc
  DEPS weaver::adaptation
  LABELS unit)
