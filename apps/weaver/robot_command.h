#pragma once
/// `weaver robot`: the controller of Figure 4 on the real Weaver (issue 13). The same
/// experiments::RunClosedLoop that drives the simulator drives a hardware::DynamixelRobot:
/// two servo buses, the IMU, optional stereo cameras. The path is the waypoint list of a
/// scenario (the ground itself is the real one). Navigation runs on leg-inertial odometry, the
/// only pose a robot without VIO has. SIGINT/SIGTERM sit the robot down and turn torque off.
///
/// Writes DIR/summary.json and DIR/timeseries.csv with the keys and columns of `weaver run`
/// (experiments/estimated_run_log.h: the robot's own estimate in place of ground truth,
/// labelled), DIR/robot.json (outcome, robot diagnostics, controller faults) and
/// DIR/config.yaml. The robot starts where a simulated run does (sim.physics.start_xy). Exit codes: 0 the path was walked (or a dry run checked every device),
/// 1 the robot stopped (watchdog, signal, start-up refusal) or a device failed, 2 bad input.

#include <string>
#include <vector>

namespace weaver::apps {

/// Options of `weaver robot`.
struct RobotOptions {
  std::string bus0, bus1;               ///< serial devices of the two servo buses
  std::string imu;                      ///< IMU serial device
  std::string left_camera;              ///< OpenCV VideoCapture source ("" = no cameras)
  std::string right_camera;             ///< right camera
  std::string scenario = "testbed";     ///< built-in course name or file: its waypoints
  std::string mode = "proprioceptive";  ///< adaptation mode (exteroceptive needs cameras)
  std::string config_path;              ///< weaver configuration ("" = defaults)
  std::string hardware_config;          ///< wiring and buses ("" = defaults)
  std::vector<std::string> overrides;   ///< `--set key.path=value`
  std::string out_dir = "out/robot";    ///< summary.json, timeseries.csv, robot.json, config.yaml
  double max_time_s = 0.0;              ///< stop after this robot time [s]; 0: no limit
  bool dry_run = false;                 ///< open and check everything, torque stays off
};

/// Runs `weaver robot`; returns the exit code (bad input throws ConfigError: exit 2).
int RobotCommand(const RobotOptions& options);

}  // namespace weaver::apps
