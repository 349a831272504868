# Robot half of the sim module: MJCF generation, servos, sensors, power, world stepping.
list(APPEND SIM_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/mjcf.cc
  ${CMAKE_CURRENT_LIST_DIR}/servo.cc
  ${CMAKE_CURRENT_LIST_DIR}/sensors.cc
  ${CMAKE_CURRENT_LIST_DIR}/power.cc
  ${CMAKE_CURRENT_LIST_DIR}/world.cc
  ${CMAKE_CURRENT_LIST_DIR}/stone_sleep.cc
  ${CMAKE_CURRENT_LIST_DIR}/diagnostics.cc)
list(APPEND SIM_TEST_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/robot_test_util.cc
  ${CMAKE_CURRENT_LIST_DIR}/mjcf_test.cc
  ${CMAKE_CURRENT_LIST_DIR}/stone_sleep_test.cc
  ${CMAKE_CURRENT_LIST_DIR}/servo_test.cc
  ${CMAKE_CURRENT_LIST_DIR}/sensors_test.cc
  ${CMAKE_CURRENT_LIST_DIR}/power_test.cc
  ${CMAKE_CURRENT_LIST_DIR}/world_test.cc
  ${CMAKE_CURRENT_LIST_DIR}/diagnostics_test.cc)
