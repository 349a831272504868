#include "weaver/vio/odometry_log.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "weaver/common/config.h"
#include "weaver/vio/synthetic_plane.h"
#include "weaver/vio/visual_inertial_odometry.h"

namespace weaver::vio {
namespace {

constexpr double kGravity = 9.81;
constexpr double kSpeed = 0.2;       // forward [m/s]
constexpr double kHeight = 0.25;     // body above the ground plane [m]
constexpr double kImuPeriod = 0.01;  // [s]
constexpr double kFramePeriod = 0.2;
constexpr int kFrames = 10;

// A body walking straight over a textured plane at constant speed, seen by a camera pitched
// down as on the robot; the odometry is run on it with a log.
struct Walk {
  StereoRig rig;
  PlaneTexture texture;

  Walk() : texture(MakePlaneTexture(7, Vec2(-1.0, -1.5), Vec2(3.5, 1.5), 0.002)) {
    rig.X_BC = GroundCameraPose(Vec3(0.19, 0.0, 0.06), 0.0, 0.7);
  }

  Pose3 X_WB(double t) const {
    Pose3 X = Pose3::Identity();
    X.translation() = Vec3(kSpeed * t, 0.0, kHeight);
    return X;
  }

  NavState Start() const {
    NavState s;
    s.p_WB = X_WB(0.0).translation();
    s.v_WB = Vec3(kSpeed, 0.0, 0.0);
    return s;
  }

  // Runs the odometry over the walk, with `log` (may be null); returns the state per frame.
  std::vector<NavState> Run(const VioConfig& config, OdometryLogWriter* log) const {
    VisualInertialOdometry odometry(rig, config);
    odometry.set_log(log);
    odometry.Initialize(Start());
    std::vector<NavState> states;
    cv::Mat left;
    cv::Mat right;
    double t_imu = 0.0;
    for (int k = 1; k <= kFrames; ++k) {
      const double t = k * kFramePeriod;
      for (; t_imu < t - 1e-9; t_imu += kImuPeriod) {
        odometry.QueueImu(ImuMeasurement{t_imu, Vec3::Zero(), Vec3(0.0, 0.0, kGravity)});
      }
      LegVelocity v;
      v.stamp = t - 0.05;
      v.span = 0.1;
      v.v_WB_B = Vec3(kSpeed, 0.0, 0.0);
      v.sigma = config.leg_velocity_sigma;
      odometry.QueueLegVelocity(v);
      RenderPlaneStereo(texture, rig, X_WB(t) * rig.X_BC, 2, &left, &right);
      // Frame 5 is blind (empty images), as a frozen camera's period is.
      if (k == 5) {
        odometry.ProcessFrame(cv::Mat(), cv::Mat(), t);
      } else {
        odometry.ProcessFrame(left, right, t);
      }
      states.push_back(odometry.state());
      if (log != nullptr) log->Truth(t, X_WB(t).translation(), Eigen::Quaterniond::Identity());
    }
    return states;
  }
};

// The directories this process made, removed when it ends.
struct TempDirs {
  std::vector<std::filesystem::path> dirs;
  ~TempDirs() {
    std::error_code ignored;
    for (const auto& d : dirs) std::filesystem::remove_all(d, ignored);
  }
};

// A directory of this process's own: ctest runs the tests of this file in parallel processes.
std::string TempLogDir(const std::string& name) {
  static TempDirs made;
  const std::filesystem::path dir =
      std::filesystem::path(testing::TempDir()) / (name + "_" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  made.dirs.push_back(dir);
  return dir.string();
}

const Walk& GetWalk() {
  static const Walk walk;
  return walk;
}

// The recorded walk (written once for the tests below).
const std::string& RecordedLog() {
  static const std::string dir = [] {
    const std::string d = TempLogDir("odometry_log_walk");
    OdometryLogWriter writer(d);
    GetWalk().Run(VioConfig{}, &writer);
    return d;
  }();
  return dir;
}

bool SameState(const NavState& a, const NavState& b) {
  return a.stamp == b.stamp && a.p_WB == b.p_WB && a.q_WB.coeffs() == b.q_WB.coeffs() &&
         a.v_WB == b.v_WB && a.gyro_bias == b.gyro_bias && a.accel_bias == b.accel_bias;
}

TEST(OdometryLog, ReplayWithTheSameConfigIsTheRunToTheLastBit) {
  const std::vector<NavState> online = GetWalk().Run(VioConfig{}, nullptr);
  const OdometryLog log = ReadOdometryLog(RecordedLog());
  ASSERT_EQ(log.rig.width, GetWalk().rig.width);
  EXPECT_TRUE(log.rig.X_BC.matrix() == GetWalk().rig.X_BC.matrix());
  const std::vector<ReplayedFrame> replay = ReplayOdometryLog(log, VioConfig{});
  ASSERT_EQ(replay.size(), online.size());
  for (std::size_t k = 0; k < replay.size(); ++k) {
    SCOPED_TRACE(k);
    EXPECT_TRUE(SameState(replay[k].state, online[k]));
    ASSERT_TRUE(replay[k].has_online);
    EXPECT_TRUE(SameState(replay[k].online, online[k]));  // what the log recorded
    EXPECT_EQ(replay[k].status, replay[k].online_status);
    ASSERT_TRUE(replay[k].has_truth);
    EXPECT_EQ(replay[k].p_truth, GetWalk().X_WB(replay[k].stamp).translation());
  }
  EXPECT_EQ(replay[4].status, EstimatorStatus::kVisionLost);  // the blind frame
  EXPECT_EQ(replay[4].features, 0);
  // The odometry followed the walk (the replay is a real one, not a copy of the log).
  EXPECT_GT(replay.back().features, 50);
  EXPECT_NEAR(replay.back().state.p_WB.x(), kSpeed * kFrames * kFramePeriod, 0.03);
}

TEST(OdometryLog, AVariantConfigGivesItsOwnEstimate) {
  const OdometryLog log = ReadOdometryLog(RecordedLog());
  VioConfig variant;
  variant.estimator.pixel_sigma = 2.0;
  variant.leg_velocity_sigma = 1.0;  // the replay applies it to every leg velocity
  const std::vector<ReplayedFrame> replay = ReplayOdometryLog(log, variant);
  int differing = 0;
  for (const ReplayedFrame& f : replay) differing += !SameState(f.state, f.online);
  EXPECT_GT(differing, kFrames / 2);
}

// A log copied with its line `number` (1-based) replaced by `text`.
std::string LogWithLine(const std::string& name, int number, const std::string& text) {
  const std::string dir = TempLogDir(name);
  std::filesystem::create_directories(dir);
  std::ifstream in(std::filesystem::path(RecordedLog()) / "log.csv");
  std::ofstream out(std::filesystem::path(dir) / "log.csv");
  std::string line;
  for (int k = 1; std::getline(in, line); ++k) out << (k == number ? text : line) << '\n';
  return dir;
}

std::string ErrorOf(const std::string& dir) {
  try {
    ReadOdometryLog(dir);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

TEST(OdometryLog, AMalformedLogNamesTheFileTheLineAndTheValue) {
  EXPECT_NE(ErrorOf(TempLogDir("odometry_log_missing")).find("log.csv"), std::string::npos);
  const std::string bad_number =
      ErrorOf(LogWithLine("odometry_log_bad", 5, "imu,1.0,x,0,0,0,0,9.81"));
  EXPECT_NE(bad_number.find("line 5"), std::string::npos) << bad_number;
  EXPECT_NE(bad_number.find("'x'"), std::string::npos) << bad_number;
  const std::string short_line = ErrorOf(LogWithLine("odometry_log_short", 6, "imu,1.0,0"));
  EXPECT_NE(short_line.find("line 6"), std::string::npos) << short_line;
  const std::string unknown = ErrorOf(LogWithLine("odometry_log_unknown", 7, "gps,1,2"));
  EXPECT_NE(unknown.find("unknown event 'gps'"), std::string::npos) << unknown;
  const std::string header = ErrorOf(LogWithLine("odometry_log_header", 1, "# something"));
  EXPECT_NE(header.find("line 1"), std::string::npos) << header;
  const std::string quaternion =
      ErrorOf(LogWithLine("odometry_log_quat", 4, "start,0,0,0,0.25,2,0,0,0,0.2,0,0,0,0,0,0,0,0"));
  EXPECT_NE(quaternion.find("unit length"), std::string::npos) << quaternion;
}

TEST(OdometryLog, AMissingFrameImageIsAnErrorNamingIt) {
  const std::string dir = TempLogDir("odometry_log_no_image");
  std::filesystem::copy(RecordedLog(), dir, std::filesystem::copy_options::recursive);
  std::filesystem::remove(std::filesystem::path(dir) / "frames" / "000002_r.png");
  const OdometryLog log = ReadOdometryLog(dir);
  try {
    ReplayOdometryLog(log, VioConfig{});
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("000002_r.png"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace weaver::vio
