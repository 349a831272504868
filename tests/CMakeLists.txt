# End-to-end tests of the `weaver` program, run as a user would (label cli).
if(TARGET weaver)
  set(_cli_cases
    config_roundtrip shipped_config_is_current bad_config_unknown_key bad_config_missing_key
    bad_config_wrong_type bad_config_out_of_range bad_mode malformed_scenario run_short_course
    experiment_survives_crash experiment_resume_after_kill bad_set_override
    bad_calibration_data
    calibrate_fits_shipped_tuples run_leg_inertial_odometry experiment_variants
    vio_replay_of_a_run
    run_interrupted_by_signal run_with_faults experiment_faults_campaign run_disk_full)
  foreach(case ${_cli_cases})
    add_test(NAME cli.${case}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/cli_test.sh ${case}
                     $<TARGET_FILE:weaver> ${PROJECT_SOURCE_DIR})
    set_tests_properties(cli.${case} PROPERTIES LABELS cli TIMEOUT 600 SKIP_RETURN_CODE 77)
  endforeach()
  # A real single-node Slurm cluster on this machine; skipped (exit 77) where it cannot start.
  add_test(NAME cli.slurm_campaign
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/slurm_test.sh
                   $<TARGET_FILE:weaver> ${PROJECT_SOURCE_DIR})
  set_tests_properties(cli.slurm_campaign PROPERTIES LABELS "cli;slurm" TIMEOUT 600
                       SKIP_RETURN_CODE 77)
endif()

# `weaver servo` against `weaver emulate` on pseudo-terminals (label cli; no hardware).
if(TARGET weaver)
  foreach(case scan_finds_emulated_servos_on_both_protocols read_write_set_id_reboot
               faults_are_reported bad_input_names_option_and_value
               hardware_config_roundtrip_and_errors robot_on_the_emulator
               robot_walks_the_simulator_behind_the_emulator)
    add_test(NAME cli.hardware.${case}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/hardware_cli_test.sh ${case}
                     $<TARGET_FILE:weaver>)
    set_tests_properties(cli.hardware.${case} PROPERTIES LABELS cli TIMEOUT 300)
  endforeach()
endif()

# scripts/make-results-doc: sections carried over from the previous docs/results.md (--carry).
find_package(Python3 COMPONENTS Interpreter QUIET)
if(Python3_Interpreter_FOUND)
  add_test(NAME scripts.results_doc
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/integration/results_doc_test.py)
  set_tests_properties(scripts.results_doc PROPERTIES LABELS unit TIMEOUT 60)
endif()

# The browser viewer (issue 15): the JS recording reader (node's test runner) and the page in
# headless chromium after a short run. The browser test reports "skipped" when chromium is absent.
find_program(WEAVER_NODE_FOR_TESTS node)
if(WEAVER_NODE_FOR_TESTS)
  add_test(NAME web.recording_reader COMMAND ${WEAVER_NODE_FOR_TESTS} --test test/recording.test.mjs
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/web)
  set_tests_properties(web.recording_reader PROPERTIES LABELS unit TIMEOUT 60)
endif()
if(TARGET weaver)
  add_test(NAME browser.viewer
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/browser_test.sh
                   $<TARGET_FILE:weaver> ${PROJECT_SOURCE_DIR})
  set_tests_properties(browser.viewer PROPERTIES LABELS browser TIMEOUT 600 SKIP_RETURN_CODE 77)
endif()
if(TARGET weaver)
  foreach(case version scenarios view_writes_page view_bad_input mjcf_opens_in_mujoco
               mjcf_bad_scenario run_video live_port_taken)
    add_test(NAME cli.viewer.${case}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration/viewer_cli_test.sh ${case}
                     $<TARGET_FILE:weaver> ${PROJECT_SOURCE_DIR})
    set_tests_properties(cli.viewer.${case} PROPERTIES LABELS cli TIMEOUT 600 SKIP_RETURN_CODE 77)
  endforeach()
endif()
