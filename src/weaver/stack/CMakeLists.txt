weaver_add_module(stack
  SOURCES controller.cc
  PUBLIC_DEPS weaver::control weaver::navigation weaver::adaptation weaver::perception)

weaver_add_test(stack_test
  SOURCES controller_test.cc
  DEPS weaver::stack
  LABELS unit)
