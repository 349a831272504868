#include "weaver/experiments/vio_replay.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "weaver/common/angles.h"
#include "weaver/experiments/text_file.h"
#include "weaver/experiments/trajectory_error.h"
#include "weaver/stack/controller.h"
#include "weaver/vio/odometry_log.h"

namespace weaver::experiments {
namespace {

double YawOf(const Eigen::Quaterniond& q) { return ToRollPitchYaw(q.toRotationMatrix()).yaw; }

TrajectoryPose PoseOf(double t, const Vec3& p, const Eigen::Quaterniond& q) {
  return TrajectoryPose{t, p, YawOf(q)};
}

// The replayed window, the run's window and the truth at every frame that has a truth.
struct FrameTrajectories {
  Trajectory replay;
  Trajectory online;
  Trajectory truth;
  std::vector<const vio::ReplayedFrame*> frames;  ///< the frames they come from
};

FrameTrajectories TrajectoriesOf(const std::vector<vio::ReplayedFrame>& frames) {
  FrameTrajectories t;
  for (const vio::ReplayedFrame& f : frames) {
    if (!f.has_truth || !f.has_online) continue;
    t.replay.push_back(PoseOf(f.stamp, f.state.p_WB, f.state.q_WB));
    t.online.push_back(PoseOf(f.stamp, f.online.p_WB, f.online.q_WB));
    t.truth.push_back(PoseOf(f.stamp, f.p_truth, f.q_truth));
    t.frames.push_back(&f);
  }
  return t;
}

double HorizontalError(const TrajectoryPose& a, const TrajectoryPose& b) {
  return (a.p - b.p).head<2>().norm();
}

nlohmann::json ErrorsJson(const Trajectory& estimate, const Trajectory& truth) {
  const TrajectoryErrors e = EvaluateTrajectory(estimate, truth);
  double max_error = 0.0;
  for (std::size_t i = 0; i < estimate.size(); ++i)
    max_error = std::max(max_error, HorizontalError(estimate[i], truth[i]));
  return {{"drift_pct", e.drift_pct},         {"final_error_m", e.final_error_m},
          {"max_error_m", max_error},         {"ate_m", e.ate_m},
          {"yaw_drift_deg", e.yaw_drift_deg}, {"distance_m", e.distance_m}};
}

// Counts of the replay's statuses and how far it strayed from the run's own window.
nlohmann::json AgreementJson(const std::vector<vio::ReplayedFrame>& frames) {
  int same_status = 0;
  int identical = 0;
  int compared = 0;
  double max_difference = 0.0;
  for (const vio::ReplayedFrame& f : frames) {
    if (!f.has_online) continue;
    ++compared;
    same_status += f.status == f.online_status;
    const bool same = f.state.p_WB == f.online.p_WB &&
                      f.state.q_WB.coeffs() == f.online.q_WB.coeffs() &&
                      f.state.v_WB == f.online.v_WB;
    identical += same;
    max_difference = std::max(max_difference, (f.state.p_WB - f.online.p_WB).norm());
  }
  return {{"frames_compared", compared},
          {"same_status", same_status},
          {"identical_states", identical},
          {"max_position_difference_m", max_difference}};
}

std::string FramesCsv(const FrameTrajectories& t) {
  std::ostringstream csv;
  csv.precision(9);
  csv << "frame,stamp,status,online_status,truth_x,truth_y,truth_yaw,x,y,yaw,online_x,online_y,"
         "online_yaw,error_m,online_error_m,features,matched,tracked,rejected,gyro_bias_x,"
         "gyro_bias_y,gyro_bias_z,accel_bias_x,accel_bias_y,accel_bias_z\n";
  for (std::size_t i = 0; i < t.frames.size(); ++i) {
    const vio::ReplayedFrame& f = *t.frames[i];
    csv << f.frame << ',' << f.stamp << ',' << vio::EstimatorStatusName(f.status) << ','
        << vio::EstimatorStatusName(f.online_status) << ',' << t.truth[i].p.x() << ','
        << t.truth[i].p.y() << ',' << t.truth[i].yaw << ',' << t.replay[i].p.x() << ','
        << t.replay[i].p.y() << ',' << t.replay[i].yaw << ',' << t.online[i].p.x() << ','
        << t.online[i].p.y() << ',' << t.online[i].yaw << ','
        << HorizontalError(t.replay[i], t.truth[i]) << ','
        << HorizontalError(t.online[i], t.truth[i]) << ',' << f.features << ',' << f.matched << ','
        << f.tracked << ',' << f.rejected;
    for (int k = 0; k < 3; ++k) csv << ',' << f.state.gyro_bias[k];
    for (int k = 0; k < 3; ++k) csv << ',' << f.state.accel_bias[k];
    csv << '\n';
  }
  return csv.str();
}

// Every feature of every frame: its track id, pixel and disparity (-1: no left-right match).
std::string FeaturesCsv(const std::vector<vio::ReplayedFrame>& frames) {
  std::ostringstream csv;
  csv.precision(9);
  csv << "frame,stamp,id,u,v,disparity\n";
  for (const vio::ReplayedFrame& f : frames) {
    for (const vio::FeatureObservation& o : f.observations) {
      csv << f.frame << ',' << f.stamp << ',' << o.id << ',' << o.uv_left.x() << ','
          << o.uv_left.y() << ',' << o.disparity << '\n';
    }
  }
  return csv.str();
}

// The run's configuration beside the log, unless one was named.
std::string ConfigPathFor(const VioReplayOptions& o) {
  if (!o.config_path.empty()) return o.config_path;
  const std::filesystem::path beside =
      std::filesystem::path(o.log_dir).parent_path() / "config.yaml";
  return std::filesystem::exists(beside) ? beside.string() : std::string();
}

void PrintTable(const nlohmann::json& j) {
  std::printf("vio-replay %s (config %s)\n", j["log"].get<std::string>().c_str(),
              j["config"].get<std::string>().c_str());
  if (j["frames_with_truth"].get<int>() == 0) {
    std::printf("frames %d, none with the truth (a robot's log): nothing judged\n",
                j["frames"].get<int>());
    return;
  }
  std::printf("frames %d (with truth %d), distance %.2f m\n", j["frames"].get<int>(),
              j["frames_with_truth"].get<int>(), j["replay"]["distance_m"].get<double>());
  std::printf("%-8s %10s %14s %12s %8s %14s\n", "", "drift_pct", "final_error_m", "max_error_m",
              "ate_m", "yaw_drift_deg");
  for (const char* key : {"replay", "online"}) {
    const nlohmann::json& e = j[key];
    std::printf("%-8s %10.3f %14.3f %12.3f %8.3f %14.2f\n", key, e["drift_pct"].get<double>(),
                e["final_error_m"].get<double>(), e["max_error_m"].get<double>(),
                e["ate_m"].get<double>(), e["yaw_drift_deg"].get<double>());
  }
  const nlohmann::json& a = j["agreement"];
  std::printf("replay vs run: %d of %d states identical, same status in %d, max |dp| %.3g m\n",
              a["identical_states"].get<int>(), a["frames_compared"].get<int>(),
              a["same_status"].get<int>(), a["max_position_difference_m"].get<double>());
  std::printf("(%s)\n", j["note"].get<std::string>().c_str());
}

}  // namespace

std::unique_ptr<vio::OdometryLogWriter> OpenVioLog(const WeaverConfig& config,
                                                   const std::string& out_dir,
                                                   stack::Controller* controller) {
  if (!config.runner.vio_log) return nullptr;
  if (!config.stack.controller.runs_vio()) {
    throw ConfigError("configuration", {"runner.vio_log: true needs the visual-inertial "
                                        "odometry (controller.odometry: vio, or "
                                        "controller.vio_beside_truth: true)"});
  }
  if (out_dir.empty()) {
    throw ConfigError("configuration", {"runner.vio_log: true needs an output directory"});
  }
  auto log = std::make_unique<vio::OdometryLogWriter>(
      (std::filesystem::path(out_dir) / "vio_log").string());
  controller->set_vio_log(log.get());
  return log;
}

int VioReplayCommand(const VioReplayOptions& o) {
  const std::string config_path = ConfigPathFor(o);
  const WeaverConfig config = LoadWeaverConfig(config_path, o.overrides);
  const vio::OdometryLog log = vio::ReadOdometryLog(o.log_dir);
  const std::vector<vio::ReplayedFrame> frames = vio::ReplayOdometryLog(log, config.stack.vio);
  const FrameTrajectories t = TrajectoriesOf(frames);
  nlohmann::json j = {
      {"log", o.log_dir},
      {"config", config_path.empty() ? std::string("defaults") : config_path},
      {"overrides", o.overrides},
      {"frames", static_cast<int>(frames.size())},
      {"frames_with_truth", static_cast<int>(t.frames.size())},
      {"agreement", AgreementJson(frames)},
      {"note",
       "the window's state at each frame against the truth at that frame (camera rate), "
       "start-anchored; a run's summary.json judges the navigation pose at the log rate "
       "instead, so its figures differ a little"}};
  // A robot's log has no truth: only the agreement with the run is reported.
  if (!t.frames.empty()) {
    j["replay"] = ErrorsJson(t.replay, t.truth);
    j["online"] = ErrorsJson(t.online, t.truth);
  }
  if (!o.out_dir.empty()) {
    std::filesystem::create_directories(o.out_dir);
    WriteAtomically(std::filesystem::path(o.out_dir) / "frames.csv", FramesCsv(t));
    WriteAtomically(std::filesystem::path(o.out_dir) / "features.csv", FeaturesCsv(frames));
    WriteAtomically(std::filesystem::path(o.out_dir) / "replay.json", j.dump(2) + "\n");
  }
  if (o.json) {
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    PrintTable(j);
  }
  return 0;
}

}  // namespace weaver::experiments
