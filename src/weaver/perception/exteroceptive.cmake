# Exteroceptive terrain perception (paper sec 4.3.1): stereo -> DEM -> features -> r_e, h_e,
# world-frame terrain map. Included by CMakeLists.txt of this directory.
list(APPEND PERCEPTION_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/stereo.cc
  ${CMAKE_CURRENT_LIST_DIR}/dem.cc
  ${CMAKE_CURRENT_LIST_DIR}/terrain_features.cc
  ${CMAKE_CURRENT_LIST_DIR}/exteroceptive.cc
  ${CMAKE_CURRENT_LIST_DIR}/terrain_map.cc
  ${CMAKE_CURRENT_LIST_DIR}/image_io.cc)
list(APPEND PERCEPTION_TEST_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/stereo_test.cc
  ${CMAKE_CURRENT_LIST_DIR}/dem_test.cc
  ${CMAKE_CURRENT_LIST_DIR}/terrain_features_test.cc
  ${CMAKE_CURRENT_LIST_DIR}/exteroceptive_test.cc
  ${CMAKE_CURRENT_LIST_DIR}/terrain_map_test.cc)
