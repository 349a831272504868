# Two parts, each owning its own .cmake fragment that appends to these lists:
#   robot.cmake   (MJCF generation, servos, sensors, power, world stepping)
#   terrain.cmake (scenario files, terrain heightfields, grass, camera rendering)
# plus the simulated robot behind the robot interface (stack/robot_interface.h).
set(SIM_SOURCES)
set(SIM_TEST_SOURCES)
set(SIM_PRIVATE_DEPS)
include(${CMAKE_CURRENT_SOURCE_DIR}/robot.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/terrain.cmake OPTIONAL)
list(APPEND SIM_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/simulated_robot.cc)
list(APPEND SIM_TEST_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/simulated_robot_test.cc)
if(SIM_SOURCES)
  weaver_add_module(sim
    SOURCES ${SIM_SOURCES}
    PUBLIC_DEPS weaver::stack weaver::model weaver::common
    PRIVATE_DEPS weaver::kinematics mujoco::mujoco yaml-cpp ${SIM_PRIVATE_DEPS})
  weaver_add_test(sim_test
    SOURCES ${SIM_TEST_SOURCES}
    DEPS weaver::sim weaver::kinematics mujoco::mujoco
    LABELS sim)
endif()

# libFuzzer harness of the scenario reader (see src/weaver/dynamixel/CMakeLists.txt); the reader
# and the config helpers it uses are compiled into it so that the fuzzer sees their coverage.
if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang" OR WEAVER_FUZZ)
  add_executable(scenario_fuzz fuzz_scenario.cc scenario.cc
                               ${PROJECT_SOURCE_DIR}/src/weaver/common/config.cc
                               ${CMAKE_CURRENT_BINARY_DIR}/builtin_scenarios.cc)
  target_include_directories(scenario_fuzz PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(scenario_fuzz PRIVATE weaver::stack yaml-cpp)  # stack: fault kinds
  target_compile_options(scenario_fuzz PRIVATE ${WEAVER_WARNINGS} -fsanitize=fuzzer,address,undefined)
  target_link_options(scenario_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
endif()
