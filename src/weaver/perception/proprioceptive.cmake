# Proprioceptive terrain perception (paper sec 4.3.2): plane fit, rolling windows, b_p, r_p,
# Algorithm 1. Appended to the lists of src/weaver/perception/CMakeLists.txt.
list(APPEND PERCEPTION_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/plane_fit.cc
  ${CMAKE_CURRENT_LIST_DIR}/step_height.cc
  ${CMAKE_CURRENT_LIST_DIR}/proprioceptive.cc)
list(APPEND PERCEPTION_TEST_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/plane_fit_test.cc
  ${CMAKE_CURRENT_LIST_DIR}/rolling_window_test.cc
  ${CMAKE_CURRENT_LIST_DIR}/step_height_test.cc
  ${CMAKE_CURRENT_LIST_DIR}/proprioceptive_test.cc)
