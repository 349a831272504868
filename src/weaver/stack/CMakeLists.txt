weaver_add_module(stack
  SOURCES controller.cc faults.cc supervisor.cc fault_injector.cc vio_feed.cc
  PUBLIC_DEPS weaver::estimation weaver::control weaver::navigation weaver::adaptation
              weaver::perception weaver::gait weaver::kinematics weaver::model weaver::common
              weaver::vio)

weaver_add_test(stack_test
  SOURCES controller_test.cc supervisor_test.cc fault_injector_test.cc vio_feed_test.cc
  DEPS weaver::stack
  LABELS unit)
