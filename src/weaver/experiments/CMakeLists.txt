include(${PROJECT_SOURCE_DIR}/web/viewer.cmake)  # viewer page (issue 15)
weaver_add_module(experiments
  SOURCES metrics.cc run_summary.cc fault_summary.cc fault_table.cc aggregate.cc timeseries.cc report.cc slope_report.cc run.cc commands.cc
          estimated_run_log.cc trajectory_error.cc odometry_report.cc leg_velocity_check.cc
          terrain_command.cc bench.cc closed_loop.cc recorder.cc campaign.cc campaign_backends.cc text_file.cc
          recording.cc recording_poses.cc base64.cc report_charts.cc run_recorder.cc view_command.cc live_view.cc ellipsoid_analysis.cc slope_table.cc vio_replay.cc run_odometry.cc
          ${WEAVER_VIEWER_CC}
  PUBLIC_DEPS weaver::stack weaver::sim weaver::common
  PRIVATE_DEPS nlohmann_json::nlohmann_json)

weaver_add_test(experiments_test
  SOURCES metrics_test.cc aggregate_test.cc report_test.cc recorder_test.cc campaign_test.cc recording_test.cc base64_test.cc
          ellipsoid_analysis_test.cc slope_table_test.cc view_command_test.cc trajectory_error_test.cc
          closed_loop_test.cc leg_velocity_check_test.cc
  DEPS weaver::experiments nlohmann_json::nlohmann_json
  LABELS unit)

weaver_add_test(experiments_sim_test
  SOURCES run_test.cc
  DEPS weaver::experiments
  LABELS sim
  TIMEOUT 300)

# weaver --version (issue 15): version and build type, OpenCV's version header.
set_source_files_properties(view_command.cc PROPERTIES COMPILE_DEFINITIONS
  "WEAVER_VERSION=\"${PROJECT_VERSION}\";WEAVER_BUILD_TYPE=\"${CMAKE_BUILD_TYPE}\"")
target_include_directories(weaver_experiments SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
# Live view: Debian's cpp-httplib (its shared library; pkg-config gives the defines that match
# how Debian built it), serving from its own thread.
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
target_link_libraries(weaver_experiments PRIVATE PkgConfig::HTTPLIB Threads::Threads)

# libFuzzer harnesses of the run configuration and of the recording reader (see
# src/weaver/dynamixel/CMakeLists.txt); each reader is compiled into its harness so that the
# fuzzer sees its coverage, the rest comes from the module libraries.
if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang" OR WEAVER_FUZZ)
  add_executable(config_fuzz fuzz_config.cc ${PROJECT_SOURCE_DIR}/src/weaver/common/config.cc)
  target_link_libraries(config_fuzz PRIVATE weaver::stack weaver::model yaml-cpp)
  add_executable(recording_fuzz fuzz_recording.cc recording.cc recording_poses.cc base64.cc timeseries.cc)
  target_link_libraries(recording_fuzz PRIVATE weaver::sim weaver::stack
                                               nlohmann_json::nlohmann_json)
  foreach(_fuzz config_fuzz recording_fuzz)
    target_include_directories(${_fuzz} PRIVATE ${PROJECT_SOURCE_DIR}/src)
    target_compile_options(${_fuzz} PRIVATE ${WEAVER_WARNINGS} -fsanitize=fuzzer,address,undefined)
    target_link_options(${_fuzz} PRIVATE -fsanitize=fuzzer,address,undefined)
  endforeach()
endif()
