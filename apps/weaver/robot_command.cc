#include "robot_command.h"

#include <cstdio>
#include <exception>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>

#include "weaver/adaptation/adaptation.h"
#include "weaver/common/config.h"
#include "weaver/experiments/closed_loop.h"
#include "weaver/experiments/estimated_run_log.h"
#include "weaver/experiments/fault_summary.h"
#include "weaver/experiments/run_summary.h"
#include "weaver/experiments/text_file.h"
#include "weaver/experiments/vio_replay.h"
#include "weaver/experiments/weaver_config.h"
#include "weaver/hardware/dynamixel_robot.h"
#include "weaver/hardware/hardware_config.h"
#include "weaver/hardware/robot_session.h"
#include "weaver/model/robot_model.h"
#include "weaver/sim/scenario.h"
#include "weaver/sim/terrain.h"
#include "weaver/stack/controller.h"
#include "weaver/vio/odometry_log.h"

namespace weaver::apps {

namespace {

const char* LoopEndName(experiments::LoopEnd end) {
  switch (end) {
    case experiments::LoopEnd::kFinished:
      return "finished";
    case experiments::LoopEnd::kStopped:
      return "stopped";
    case experiments::LoopEnd::kTimeout:
      return "timeout";
    case experiments::LoopEnd::kObserver:
      return "interrupted";
    case experiments::LoopEnd::kSafeStop:
      return "safe stop";
  }
  return "unknown";
}

// The summary's outcome and message of a loop that ended.
void SetOutcome(const experiments::LoopResult& loop, bool interrupted,
                const hardware::RobotDiagnostics& d, const stack::Controller& controller,
                experiments::RunSummary* summary) {
  using experiments::RunOutcome;
  if (interrupted) {
    summary->outcome = RunOutcome::kInterrupted;
    summary->message = "SIGINT or SIGTERM: sat down, torque off";
  } else if (loop.end == experiments::LoopEnd::kFinished) {
    summary->outcome = RunOutcome::kFinished;
    summary->message = "reached the last waypoint";
  } else if (loop.end == experiments::LoopEnd::kSafeStop) {
    summary->outcome = RunOutcome::kStopped;
    summary->message = std::string("safe stop: ") +
                       stack::DetectionName(controller.supervisor().stop_reason()) +
                       "; sat down, torque off";
  } else if (loop.end == experiments::LoopEnd::kStopped) {
    summary->outcome = RunOutcome::kStopped;
    summary->message = std::string("watchdog: ") + hardware::WatchdogReasonName(d.watchdog) +
                       (d.watchdog_detail.empty() ? "" : " (" + d.watchdog_detail + ")") +
                       "; sat down, torque off";
  } else {
    summary->outcome = RunOutcome::kTimeout;
    summary->message = "time limit reached";
  }
}

nlohmann::json FaultsJson(const stack::ControllerFaults& f) {
  nlohmann::json j = nlohmann::json::object();
  auto add = [&j](const char* name, std::uint64_t value) { j[name] = value; };
  f.VisitFields(add);
  return j;
}

// The configuration of a robot run: the file and overrides, the mode of --mode (cameras
// required for the modes that see), and the odometry: the config's vio (the default) when both
// cameras are given, leg-inertial without them; ground truth is refused (a robot has none).
// `vio_without_cameras`: the config asked for vio and no cameras were given.
experiments::WeaverConfig RobotConfigOf(const RobotOptions& o, bool* vio_without_cameras) {
  experiments::WeaverConfig config = experiments::LoadWeaverConfig(o.config_path, o.overrides);
  const std::optional<adaptation::AdaptationMode> mode = adaptation::ParseMode(o.mode);
  if (!mode) {
    throw ConfigError("command line", {"--mode: value '" + o.mode +
                                       "' is not one of {non-adaptive, exteroceptive, "
                                       "proprioceptive, combined}"});
  }
  const bool needs_camera = *mode == adaptation::AdaptationMode::kExteroceptive ||
                            *mode == adaptation::AdaptationMode::kCombined;
  if (needs_camera && (o.left_camera.empty() || o.right_camera.empty())) {
    throw ConfigError("command line",
                      {"--mode: value '" + o.mode + "' needs --left-camera and --right-camera"});
  }
  config.stack.adaptation.mode = *mode;
  estimation::OdometrySource& odometry = config.stack.controller.odometry;
  if (odometry == estimation::OdometrySource::kGroundTruth) {
    throw ConfigError("command line",
                      {"controller.odometry: value 'ground-truth' is not available on a robot "
                       "(one of {vio, leg-inertial})"});
  }
  const bool cameras = !o.left_camera.empty() && !o.right_camera.empty();
  *vio_without_cameras = odometry == estimation::OdometrySource::kVio && !cameras;
  if (*vio_without_cameras) odometry = estimation::OdometrySource::kLegInertial;
  return config;
}

// The course segments along x, for the per-segment metrics of summary.json.
std::vector<experiments::SegmentSpan> CourseSpans(const sim::Scenario& scenario) {
  std::vector<experiments::SegmentSpan> spans;
  for (const sim::SegmentInfo& seg : sim::BuildTerrain(scenario).segments) {
    spans.push_back({seg.name, seg.x_begin, seg.x_end});
  }
  return spans;
}

// The robot stands where a simulated run starts (sim.physics.start_xy, start_yaw): put it there
// on the course.
estimation::PoseEstimate StartPose(const experiments::WeaverConfig& config) {
  estimation::PoseEstimate start;
  start.p_WB = Vec3(config.sim.physics.start_xy[0], config.sim.physics.start_xy[1],
                    config.stack.robot.stance.height);
  start.yaw = config.sim.physics.start_yaw;
  start.valid = true;
  return start;
}

}  // namespace

int RobotCommand(const RobotOptions& o) {
  bool vio_without_cameras = false;
  const experiments::WeaverConfig config = RobotConfigOf(o, &vio_without_cameras);
  const hardware::HardwareConfig hw = hardware::LoadHardwareConfig(o.hardware_config);
  const sim::Scenario scenario = sim::LoadScenario(o.scenario);

  const std::filesystem::path out = o.out_dir;
  std::filesystem::create_directories(out);
  experiments::WriteAtomically(out / "config.yaml", experiments::WeaverConfigYaml(config));

  hardware::RobotDevices devices;
  devices.bus = {o.bus0, o.bus1};
  devices.imu = o.imu;
  devices.left_camera = o.left_camera;
  devices.right_camera = o.right_camera;
  hardware::DynamixelRobot robot(devices, hw, config.stack.robot, o.dry_run);
  const model::RobotModel model(config.stack.robot, config.camera);
  // timeseries.csv and summary.json as `weaver run` writes them, from the robot's own view.
  experiments::EstimatedRunLog log(CourseSpans(scenario), config.runner.log_rate,
                                   model.total_mass());
  experiments::RunSummary summary;
  summary.scenario = scenario.name;
  summary.mode = o.mode;
  summary.message = "did not start";
  stack::Controller controller(config.stack, model);
  controller.SetPath(scenario.waypoints);
  // runner.vio_log: the odometry's inputs for `weaver vio-replay` (no truth on the robot).
  const std::unique_ptr<vio::OdometryLogWriter> vio_log =
      experiments::OpenVioLog(config, o.out_dir, &controller);
  const estimation::PoseEstimate start = StartPose(config);
  controller.SetInitialPose(start);

  nlohmann::json result;
  result["mode"] = o.mode;
  result["scenario"] = scenario.name;
  result["dry_run"] = o.dry_run;
  result["odometry"] = estimation::OdometrySourceName(config.stack.controller.odometry);
  if (vio_without_cameras) {
    const char* why = "leg-inertial: the vio needs --left-camera and --right-camera";
    result["odometry_note"] = why;
    std::fprintf(stderr, "weaver robot: odometry %s\n", why);
  }
  int code = 0;
  {
    hardware::StopOnSignals signals(&robot);
    experiments::LoopOptions options;
    options.max_time_s = o.max_time_s > 0.0 ? o.max_time_s : 1e9;
    double next_status = 0.0;
    auto on_tick = [&](const stack::Measurements& m) {
      log.Tick(m, controller);
      if (m.t >= next_status) {
        next_status = m.t + 1.0;
        std::fprintf(stderr, "%s\n",
                     hardware::StatusLine(robot.diagnostics(), m).c_str());  // once a second
      }
      return true;
    };
    try {
      const experiments::LoopResult loop =
          experiments::RunClosedLoop(robot, controller, options, on_tick);
      const bool interrupted = hardware::StopOnSignals::signalled();
      result["outcome"] = interrupted ? "interrupted" : LoopEndName(loop.end);
      SetOutcome(loop, interrupted, robot.diagnostics(), controller, &summary);
      result["ticks"] = loop.ticks;
      result["rejected_ticks"] = loop.rejected_ticks;
      // A dry run holds torque off and only checks: reaching the time limit is its success.
      const bool ok = loop.end == experiments::LoopEnd::kFinished ||
                      (loop.end == experiments::LoopEnd::kTimeout && !interrupted);
      code = ok ? 0 : 1;
    } catch (const std::exception& e) {
      robot.Stop();
      result["outcome"] = "failed";
      result["message"] = e.what();
      summary.outcome = experiments::RunOutcome::kFailed;
      summary.message = e.what();
      std::fprintf(stderr, "weaver robot: %s\n", e.what());
      code = 1;
    }
  }
  result["robot"] = nlohmann::json::parse(hardware::DiagnosticsJson(robot.diagnostics()));
  result["faults"] = FaultsJson(controller.faults());
  result["distance_estimate_m"] = (controller.data().pose.p_WB - start.p_WB).head<2>().norm();
  experiments::WriteAtomically(out / "robot.json", result.dump(2) + "\n");
  log.Summarise(controller, &summary);
  experiments::AddFaultSummary(controller, nullptr, {}, &summary);
  summary.wall_time_s = summary.time_s;  // a robot runs in real time
  experiments::WriteAtomically(out / "timeseries.csv", log.series().ToCsv());
  experiments::WriteAtomically(out / "summary.json", experiments::ToJson(summary));
  std::fprintf(stderr, "weaver robot: %s; results in %s/{summary.json,timeseries.csv,robot.json}\n",
               result["outcome"].get<std::string>().c_str(), o.out_dir.c_str());
  return code;
}

}  // namespace weaver::apps
